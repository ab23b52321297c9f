// SPDX-License-Identifier: BSD-2-Clause
// bench_cloud.cpp — figures for `lmscal cloud` (printed against targets, no
// pass/fail on timing):
//   1. points/s from decoded scans to PLY records, one core (target >= 20
//      million/s): the LMS511 recording's 174 scans decoded once, then
//      converted over and over into a memory buffer, and through the
//      PlyWriter into a file;
//   2. decode + convert + write for the whole command (scans/s);
//   3. peak memory (ru_maxrss of a child running cmd_cloud) for the
//      recording and for a 10x longer one: the streaming design promises the
//      same figure.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <vector>

#include "commands.hpp"
#include "ply.hpp"
#include "recording.hpp"

using namespace lmscal;

static double now_s()
{
	timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

static std::string captures(const char *file)
{
	const char *d = getenv("LMSCAL_CAPTURES");
	std::string dir = d && *d ? d : "tests/data/captures";
	return dir + "/" + file;
}

static std::vector<uint8_t> slurp(const std::string &path)
{
	std::vector<uint8_t> v;
	FILE *f = fopen(path.c_str(), "rb");
	if (!f)
		return v;
	uint8_t b[65536];
	size_t n;
	while ((n = fread(b, 1, sizeof b, f)) > 0)
		v.insert(v.end(), b, b + n);
	fclose(f);
	return v;
}

// Runs cmd_cloud in a child; returns its peak RSS in KiB (-1 on failure)
// and its wall time in *secs.
static long child_cloud(const std::vector<std::string> &words, double *secs)
{
	double t0 = now_s();
	pid_t pid = fork();
	if (pid < 0)
		return -1;
	if (pid == 0) {
		int null = open("/dev/null", O_WRONLY);
		dup2(null, STDOUT_FILENO);
		std::vector<std::string> w = words;
		std::vector<char *> argv;
		for (auto &s : w)
			argv.push_back(&s[0]);
		_exit(cmd_cloud(int(argv.size()), argv.data()));
	}
	int status = 0;
	struct rusage ru;
	if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
		return -1;
	*secs = now_s() - t0;
	return ru.ru_maxrss;
}

int main()
{
	const std::string rec = captures("lms511-20210302-device.bin");
	char dir_tmpl[] = "/tmp/bench_cloud.XXXXXX";
	if (!mkdtemp(dir_tmpl)) {
		perror("mkdtemp");
		return 1;
	}
	const std::string dir = dir_tmpl;

	// 2 and 3 first, while this process is still small (the child inherits
	// its pages): the whole command in a child, short and 10x long recording.
	std::vector<uint8_t> one = slurp(rec);
	const std::string longrec = dir + "/long.bin";
	{
		FILE *f = fopen(longrec.c_str(), "wb");
		if (!f) {
			perror(longrec.c_str());
			return 1;
		}
		for (int i = 0; i < 10; ++i)
			fwrite(one.data(), 1, one.size(), f);
		fclose(f);
	}
	const std::string pose_arg = "--pose";
	const std::string pose_val = "rear=2.4884,0,-0.6819,358.4226,0.5101,268.7934";
	double s_short = 0, s_long = 0;
	long rss_short = child_cloud({"--out", dir + "/a.ply", pose_arg, pose_val, "rear=" + rec},
	                             &s_short);
	long rss_long = child_cloud({"--out", dir + "/b.ply", pose_arg, pose_val, "rear=" + longrec},
	                            &s_long);
	if (rss_short < 0 || rss_long < 0) {
		fprintf(stderr, "bench_cloud: cmd_cloud failed in the child\n");
		return 1;
	}
	printf("cloud: whole command (read, deframe, decode, convert, write): %.0f scans/s "
	       "(%.2f s for 1740 scans)\n",
	       1740.0 / s_long, s_long);
	printf("cloud: peak RSS %ld KiB for 174 scans, %ld KiB for 1740 scans "
	       "(target: the same; streaming, fixed buffers)\n",
	       rss_short, rss_long);
	unlink((dir + "/a.ply").c_str());
	unlink((dir + "/b.ply").c_str());
	unlink(longrec.c_str());

	// Decode once: the figure is about the conversion, not the decoder.
	std::vector<lmd_scan> scans;
	{
		RecordingReader rd;
		std::string err;
		if (rd.open(rec, &err) != 0) {
			fprintf(stderr, "bench_cloud: %s\n", err.c_str());
			return 1;
		}
		scans.reserve(174);
		while (rd.next(&err) == 1)
			scans.push_back(rd.scan());
	}
	if (scans.empty()) {
		fprintf(stderr, "bench_cloud: no scans in %s\n", rec.c_str());
		return 1;
	}
	Pose pose;   // the worked example's rear scanner: a real rotation
	pose.x_m = 2.4884;
	pose.z_m = -0.6819;
	pose.alpha_deg = 358.4226;
	pose.beta_deg = 0.5101;
	pose.gamma_deg = 268.7934;
	BeamTable beams(pose);

	// 1a. Into memory.
	std::vector<uint8_t> buf(LMD_MAX_POINTS * 5 * kPlyRecordBytes);
	uint64_t points = 0, checksum = 0;
	int rounds = 0;
	double t0 = now_s(), t1 = t0;
	while (t1 - t0 < 1.0) {
		for (const auto &s : scans) {
			size_t n = cloud_scan_records(s, beams, kEchoAll, 0, 1, buf.data());
			points += n;
			checksum += buf[(n / 2) * kPlyRecordBytes];
		}
		++rounds;
		t1 = now_s();
	}
	double mem_rate = double(points) / (t1 - t0);
	printf("cloud: decoded scans -> PLY records in memory: %.1f million points/s "
	       "(target >= 20 million/s; %d passes over 174 scans, check %llu)\n",
	       mem_rate * 1e-6, rounds, (unsigned long long)(checksum & 0xff));

	// 1b. Through the PlyWriter into a file.
	{
		PlyWriter w;
		std::string err;
		const std::string path = dir + "/bench.ply";
		if (w.open(path, {"bench"}, &err) != 0) {
			fprintf(stderr, "bench_cloud: %s\n", err.c_str());
			return 1;
		}
		points = 0;
		t0 = now_s();
		for (int r = 0; r < 20; ++r) {
			for (const auto &s : scans) {
				uint8_t *dst = w.reserve(cloud_max_records(s), &err);
				if (!dst) {
					fprintf(stderr, "bench_cloud: %s\n", err.c_str());
					return 1;
				}
				size_t n = cloud_scan_records(s, beams, kEchoAll, 0, 1, dst);
				w.commit(n);
				points += n;
			}
		}
		if (w.finish(&err) != 0) {
			fprintf(stderr, "bench_cloud: %s\n", err.c_str());
			return 1;
		}
		t1 = now_s();
		printf("cloud: decoded scans -> PLY file (%s): %.1f million points/s, %.0f MB/s\n",
		       dir.c_str(), double(points) / (t1 - t0) * 1e-6,
		       double(points) * kPlyRecordBytes / (t1 - t0) * 1e-6);
		unlink(path.c_str());
	}

	rmdir(dir.c_str());
	return 0;
}
