/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * main.c — lms511-sim: a simulated SICK LMS511 for tests and the demo.
 * Three modes: a CoLa-B TCP device (default), --capture (the byte stream
 * a subscriber would receive, to a file) and --survey / --truth (what the
 * total station measures, as coordinates or with --survey-raw as raw
 * readings, and the true extrinsics).
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lms5xx.h"
#include "sim_device.h"
#include "sim_fault.h"
#include "sim_scene.h"
#include "sim_server.h"
#include "sim_survey.h"
#include "sim_survey_raw.h"

#ifndef LMSCAL_VERSION
#define LMSCAL_VERSION "0.0.0"
#endif

/* Exit codes: 0 ok, 1 runtime failure (I/O), 2 bad command line or scene. */
enum { EXIT_RUNTIME = 1, EXIT_USAGE = 2 };

static void usage(FILE *f)
{
	fprintf(f,
	        "usage: lms511-sim --scene FILE [--bind 127.0.0.1] [--port N] [--faults SPEC]\n"
	        "                  [--duration S] [--speed K] [--seed N]\n"
	        "       lms511-sim --scene FILE --capture OUT.bin --scans N [--faults SPEC] [--seed N]\n"
	        "       lms511-sim --scene FILE --survey OUT.csv [--seed N] [--truth]\n"
	        "       lms511-sim --scene FILE --survey OUT.gsi --survey-raw [--seed N] [--truth]\n"
	        "       lms511-sim --scene FILE --truth\n"
	        "\n"
	        "A simulated SICK LMS511 speaking CoLa-B over TCP (default 127.0.0.1:%u).\n"
	        "  --scene FILE     scene YAML (scanner, spheres, planes, poles, roof, total station)\n"
	        "  --bind ADDR      IPv4 address to listen on (default 127.0.0.1)\n"
	        "  --port N         TCP port (default %u; 0 = ephemeral); prints 'port N' on stdout\n"
	        "  --duration S     exit after S s of wall time (default 0 = until SIGTERM/SIGINT)\n"
	        "  --speed K        scene time runs K times faster than wall time (default 1)\n"
	        "  --seed N         seed of range noise, faults and survey noise (default 1)\n"
	        "  --capture OUT    write the device->host bytes of N subscribed scans to OUT\n"
	        "  --scans N        number of scans for --capture\n"
	        "  --survey OUT     write the total station's points as CSV id,x,y,z (TS frame)\n"
	        "  --survey-raw     --survey writes raw readings instead: GSI-16, free set-ups,\n"
	        "                   Hz, V, SD per target and face (the scene's total_station keys)\n"
	        "  --truth          print the true extrinsics (scanner->vehicle) as JSON on stdout\n"
	        "  --faults SPEC    inject faults, see below\n"
	        "Scene time 0 is the first scan streamed to a subscriber; it then runs on,\n"
	        "across reconnections (the scene schema: sim/sim_scene.c, etc/demo/scene.yaml).\n"
	        "One client at a time; another is served after a disconnect.\n"
	        "Exit status: 0 ok, 1 I/O failure, 2 bad command line or scene (FILE:LINE:COL).\n"
	        "\n%s", (unsigned)lms5xx.port_cola_b, (unsigned)lms5xx.port_cola_b, sim_fault_help);
}

static int parse_double(const char *opt, const char *s, double lo, double hi, double *out)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (end == s || *end || errno || !isfinite(v) || v < lo || v > hi) {
		fprintf(stderr, "lms511-sim: %s: '%s' must be a number in [%g, %g]\n", opt, s, lo, hi);
		return -1;
	}
	*out = v;
	return 0;
}

static int parse_u64(const char *opt, const char *s, unsigned long long max,
                     unsigned long long *out)
{
	char *end;
	errno = 0;
	if (*s == '-' || *s == '\0') {
		fprintf(stderr, "lms511-sim: %s: '%s' is not an unsigned integer\n", opt, s);
		return -1;
	}
	unsigned long long v = strtoull(s, &end, 10);
	if (*end || errno || v > max) {
		fprintf(stderr, "lms511-sim: %s: '%s' must be an integer in [0, %llu]\n", opt, s, max);
		return -1;
	}
	*out = v;
	return 0;
}

static int file_sink(void *ctx, const uint8_t *p, size_t n)
{
	return fwrite(p, 1, n, (FILE *)ctx) == n ? 0 : -1;
}

static struct sim_scene scene;
static struct sim_device dev;     /* --capture */
static uint8_t frame[COLA_MAX_FRAME];

static int run_capture(const char *path, unsigned long long scans, uint64_t seed,
                       const struct sim_faults *faults)
{
	FILE *f = fopen(path, "wb");
	if (!f) {
		fprintf(stderr, "lms511-sim: %s: %s\n", path, strerror(errno));
		return EXIT_RUNTIME;
	}
	sim_dev_init(&dev, &scene, seed, 0);
	dev.subscribed = 1;               /* what follows "sEA LMDscandata 01" */
	struct sim_rng frng;
	struct sim_fault_counts fc;
	memset(&fc, 0, sizeof fc);
	sim_rng_seed(&frng, seed, 2);
	for (unsigned long long i = 0; i < scans; i++) {
		ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
		if (n < 0) {
			fprintf(stderr, "lms511-sim: %s: scan %llu cannot be encoded: %s\n", path, i,
			        dev.error);
			fclose(f);
			return EXIT_RUNTIME;
		}
		if (n > 0 && sim_fault_emit_scan(faults, &frng, frame, (size_t)n, file_sink, f, &fc) < 0) {
			fprintf(stderr, "lms511-sim: %s: write failed\n", path);
			fclose(f);
			return EXIT_RUNTIME;
		}
	}
	if (fclose(f) != 0) {
		fprintf(stderr, "lms511-sim: %s: %s\n", path, strerror(errno));
		return EXIT_RUNTIME;
	}
	fprintf(stderr,
	        "lms511-sim: captured scans=%llu garbage=%llu garbage_bytes=%llu badcrc=%llu "
	        "truncated=%llu duplicated=%llu skipped=%llu\n",
	        scans, (unsigned long long)fc.garbage_frames, (unsigned long long)fc.garbage_bytes,
	        (unsigned long long)fc.badcrc, (unsigned long long)fc.truncated,
	        (unsigned long long)fc.duplicated, (unsigned long long)fc.skipped);
	return 0;
}

/* The survey's outputs: what sim_survey computed, written to path by one
 * of its writers; a file that cannot be written is a runtime error. */
struct survey_out {
	const struct sim_raw_survey *raw;       /* the readings, or */
	const struct sim_survey_point *pts;     /* the points */
	int n;
};

static int write_survey(const char *path, const struct survey_out *o)
{
	FILE *f = fopen(path, "w");
	if (!f) {
		fprintf(stderr, "lms511-sim: %s: %s\n", path, strerror(errno));
		return EXIT_RUNTIME;
	}
	int bad = o->raw ? sim_survey_raw_write_gsi(f, o->raw) : sim_survey_write_csv(f, o->pts, o->n);
	if (fclose(f) != 0 || bad) {
		fprintf(stderr, "lms511-sim: %s: write failed\n", path);
		return EXIT_RUNTIME;
	}
	return 0;
}

/* The raw survey is large (every reading of up to 8 set-ups): static. */
static struct sim_raw_survey raw_survey;

static int run_survey_raw(const char *path, uint64_t seed)
{
	char err[512];
	if (sim_survey_raw(&scene, seed, &raw_survey, err, sizeof err) < 0) {
		fprintf(stderr, "lms511-sim: %s\n", err);
		return EXIT_USAGE;
	}
	const struct survey_out o = {&raw_survey, NULL, 0};
	return write_survey(path, &o);
}

static int run_survey(const char *path, uint64_t seed)
{
	static struct sim_survey_point pts[SIM_SURVEY_MAX];
	char err[512];
	int n = sim_survey_points(&scene, seed, pts, err, sizeof err);
	if (n < 0) {
		fprintf(stderr, "lms511-sim: %s\n", err);
		return EXIT_USAGE;
	}
	const struct survey_out o = {NULL, pts, n};
	return write_survey(path, &o);
}

int main(int argc, char **argv)
{
	enum { O_SCENE = 256, O_BIND, O_PORT, O_FAULTS, O_DURATION, O_SPEED, O_SEED, O_CAPTURE,
	       O_SCANS, O_SURVEY, O_SURVEY_RAW, O_TRUTH, O_HELP, O_VERSION };
	static const struct option opts[] = {
		{ "scene", required_argument, NULL, O_SCENE },
		{ "bind", required_argument, NULL, O_BIND },
		{ "port", required_argument, NULL, O_PORT },
		{ "faults", required_argument, NULL, O_FAULTS },
		{ "duration", required_argument, NULL, O_DURATION },
		{ "speed", required_argument, NULL, O_SPEED },
		{ "seed", required_argument, NULL, O_SEED },
		{ "capture", required_argument, NULL, O_CAPTURE },
		{ "scans", required_argument, NULL, O_SCANS },
		{ "survey", required_argument, NULL, O_SURVEY },
		{ "survey-raw", no_argument, NULL, O_SURVEY_RAW },
		{ "truth", no_argument, NULL, O_TRUTH },
		{ "help", no_argument, NULL, O_HELP },
		{ "version", no_argument, NULL, O_VERSION },
		{ NULL, 0, NULL, 0 },
	};
	const char *scene_path = NULL, *capture = NULL, *survey = NULL, *fault_spec = "";
	struct sim_server_opts so = { .bind_addr = "127.0.0.1", .port = lms5xx.port_cola_b, .duration_s = 0.0,
	                              .speed = 1.0, .seed = 1 };
	unsigned long long scans = 0, u;
	int have_scans = 0, truth = 0, survey_raw = 0, c;
	char err[512];

	while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		switch (c) {
		case O_SCENE: scene_path = optarg; break;
		case O_BIND: so.bind_addr = optarg; break;
		case O_PORT:
			if (parse_u64("--port", optarg, 65535, &u) < 0)
				return EXIT_USAGE;
			so.port = (int)u;
			break;
		case O_FAULTS: fault_spec = optarg; break;
		case O_DURATION:
			if (parse_double("--duration", optarg, 0.0, 1e7, &so.duration_s) < 0)
				return EXIT_USAGE;
			break;
		case O_SPEED:
			if (parse_double("--speed", optarg, 1e-3, 1000.0, &so.speed) < 0)
				return EXIT_USAGE;
			break;
		case O_SEED:
			if (parse_u64("--seed", optarg, UINT64_MAX, &u) < 0)
				return EXIT_USAGE;
			so.seed = u;
			break;
		case O_CAPTURE: capture = optarg; break;
		case O_SCANS:
			if (parse_u64("--scans", optarg, 100000000ull, &scans) < 0)
				return EXIT_USAGE;
			have_scans = 1;
			break;
		case O_SURVEY: survey = optarg; break;
		case O_SURVEY_RAW: survey_raw = 1; break;
		case O_TRUTH: truth = 1; break;
		case O_HELP: usage(stdout); return 0;
		case O_VERSION: printf("lms511-sim %s\n", LMSCAL_VERSION); return 0;
		default: usage(stderr); return EXIT_USAGE;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "lms511-sim: unexpected argument '%s'\n", argv[optind]);
		return EXIT_USAGE;
	}
	if (!scene_path) {
		fprintf(stderr, "lms511-sim: --scene FILE is required (see --help)\n");
		return EXIT_USAGE;
	}
	if (capture && (survey || truth)) {
		fprintf(stderr, "lms511-sim: --capture cannot be combined with --survey/--truth\n");
		return EXIT_USAGE;
	}
	if (capture && !have_scans) {
		fprintf(stderr, "lms511-sim: --capture needs --scans N\n");
		return EXIT_USAGE;
	}
	if (survey_raw && !survey) {
		fprintf(stderr, "lms511-sim: --survey-raw needs --survey OUT\n");
		return EXIT_USAGE;
	}
	if (have_scans && !capture) {
		fprintf(stderr, "lms511-sim: --scans is only meaningful with --capture\n");
		return EXIT_USAGE;
	}
	if (sim_fault_parse(fault_spec, &so.faults, err, sizeof err) < 0) {
		fprintf(stderr, "lms511-sim: %s\n", err);
		return EXIT_USAGE;
	}
	if (sim_scene_load(scene_path, &scene, err, sizeof err) < 0) {
		fprintf(stderr, "%s\n", err);
		return EXIT_USAGE;
	}

	if (capture) {
		const struct sim_faults *f = &so.faults;
		if (f->split || f->drop_s > 0 || f->stall_s > 0 || f->slowstart_s > 0 ||
		    f->refuse_login || f->sfa_p > 0) {
			fprintf(stderr, "lms511-sim: --capture: only the frame faults garbage, badcrc, "
			                "truncate, dup and skip apply to a capture\n");
			return EXIT_USAGE;
		}
		return run_capture(capture, scans, so.seed, &so.faults);
	}
	if (survey || truth) {
		int rc = !survey ? 0 : survey_raw ? run_survey_raw(survey, so.seed)
		                                  : run_survey(survey, so.seed);
		if (rc == 0 && truth && sim_truth_write_json(stdout, &scene) < 0)
			rc = EXIT_RUNTIME;
		return rc;
	}
	return sim_server_run(&scene, &so);
}
