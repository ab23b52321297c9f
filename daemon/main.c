/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * main.c — lmscald: command line, start-up, the poll loop, signals.
 *
 *   lmscald [-c FILE] [-n] [-o FILE] [--replay FILE [--scanner NAME]] [-v]
 *
 * One thread, one poll() over a signalfd and the scanners' sockets, with
 * deadlines on CLOCK_MONOTONIC (sessions, beeper, watchdog, status).
 * Signal handling is synchronous through the signalfd: SIGTERM/SIGINT
 * stop in order, SIGHUP reloads.  Everything big is static: nothing is
 * allocated per scan.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <inttypes.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/signalfd.h>
#include <time.h>
#include <unistd.h>

#include "beep.h"
#include "cue.h"
#include "config.h"
#include "log.h"
#include "notify.h"
#include "pipe.h"
#include "results.h"
#include "session.h"

#ifndef LMSCAL_VERSION
#define LMSCAL_VERSION "0.0.0"
#endif

#define TAG "lmscald"
#define DEFAULT_CONFIG "/etc/lmscald/lmscald.yaml"

/* Big state lives here, not on the stack (peak RSS target 4 MiB). */
static struct cfg cfg_live, cfg_new;
static struct session sessions[CFG_MAX_SCANNERS];
static int slot_used[CFG_MAX_SCANNERS];
static struct results results;
static struct beep beeper;
static int beep_ok;
static struct pipe_ctx ctx;

struct opts {
	const char *config;
	const char *out;
	const char *replay;
	const char *scanner;
	int check;
	int verbose;
};

static double mono_now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static void rt_now(struct timespec *t)
{
	clock_gettime(CLOCK_REALTIME, t);
}

static void usage(FILE *f)
{
	fprintf(f, "usage: lmscald [-c FILE] [-n] [-o FILE] [--replay FILE [--scanner NAME]] [-v]\n"
	           "  -c FILE          configuration (default " DEFAULT_CONFIG ")\n"
	           "  -n               check the configuration and exit\n"
	           "  -o FILE          write the results log to FILE\n"
	           "  --replay FILE    process a recorded device->host stream, print a summary\n"
	           "  --scanner NAME   the scanner whose settings the replay uses (default: first)\n"
	           "  -v               debug diagnostics\n");
}

static int parse_args(int argc, char **argv, struct opts *o)
{
	static const struct option longopts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "check", no_argument, NULL, 'n' },
		{ "output", required_argument, NULL, 'o' },
		{ "replay", required_argument, NULL, 'R' },
		{ "scanner", required_argument, NULL, 'S' },
		{ "verbose", no_argument, NULL, 'v' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 },
	};
	memset(o, 0, sizeof *o);
	o->config = DEFAULT_CONFIG;
	int c;
	while ((c = getopt_long(argc, argv, "c:no:vh", longopts, NULL)) != -1) {
		switch (c) {
		case 'c': o->config = optarg; break;
		case 'n': o->check = 1; break;
		case 'o': o->out = optarg; break;
		case 'R': o->replay = optarg; break;
		case 'S': o->scanner = optarg; break;
		case 'v': o->verbose = 1; break;
		case 'h': usage(stdout); exit(0);
		case 'V': printf("lmscald %s\n", LMSCAL_VERSION); exit(0);
		default: usage(stderr); return -1;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "lmscald: unexpected argument '%s'\n", argv[optind]);
		usage(stderr);
		return -1;
	}
	if (o->scanner && !o->replay) {
		fprintf(stderr, "lmscald: --scanner needs --replay\n");
		return -1;
	}
	return 0;
}

/* Prints each collected config error as a diagnostic line. */
static void log_cfg_errors(int prio, const struct cfg_errors *e)
{
	const char *p = e->text;
	while (*p) {
		const char *nl = strchr(p, '\n');
		int n = nl ? (int)(nl - p) : (int)strlen(p);
		log_msg(prio, "config", "%.*s", n, p);
		p += n + (nl ? 1 : 0);
	}
	if (e->n > 0 && (size_t)strlen(e->text) + 2 >= sizeof e->text)
		log_msg(prio, "config", "(%d errors in all, some not shown)", e->n);
}

static int open_results(const struct cfg *c, const char *out)
{
	const char *dir = NULL, *file = NULL;
	if (out)
		file = out;
	else if (c->results_file[0])
		file = c->results_file;
	else
		dir = c->results_dir;
	if (results_init(&results, dir, file) < 0) {
		log_msg(LOG_ERR, TAG, "results log %s: %s", file ? file : dir, strerror(errno));
		return -1;
	}
	return 0;
}

static void start_event(const char *mode, const struct cfg *c)
{
	struct timespec rt;
	rt_now(&rt);
	results_start(&results, &rt, LMSCAL_VERSION, mode, c->path, c->n_scanners);
}

/* lmscald -n: what the start would refuse, without starting.  The
 * beeper is not checked: the daemon runs without tones when it fails. */
static int check_start(const struct cfg *c, const char *out)
{
	char err[2 * CFG_PATH_MAX + 128];
	const char *file = out ? out : c->results_file[0] ? c->results_file : NULL;
	if (results_check(file ? NULL : c->results_dir, file, err, sizeof err) != 0) {
		fprintf(stderr, "lmscald: results log: %s\n", err);
		return 1;
	}
	return 0;
}

/* ---- replay ---------------------------------------------------------- */

static int run_replay(const struct opts *o)
{
	const struct cfg_scanner *sc = cfg_find_scanner(&cfg_live, o->scanner);
	if (!sc) {
		fprintf(stderr, "lmscald: no scanner '%s' in %s\n", o->scanner, o->config);
		return 1;
	}
	int fd = open(o->replay, O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		fprintf(stderr, "lmscald: %s: %s\n", o->replay, strerror(errno));
		return 1;
	}
	if (open_results(&cfg_live, o->out) < 0) {
		close(fd);
		return 1;
	}
	start_event("replay", &cfg_live);
	ctx.results = &results;
	cue_set_beep(NULL);    /* a replay runs at full speed: no tones */
	ctx.next_id = results_max_id(&results) + 1;

	struct detect_params dp;
	struct track_params tp;
	cfg_detect_params(&cfg_live, sc, &dp);
	cfg_track_params(&cfg_live, sc, &tp);
	struct pipe *p = pipe_slot(0);
	pipe_init(p, sc->name, &dp, &tp, &ctx, NULL, NULL);
	struct timespec rt0;
	rt_now(&rt0);
	pipe_use_device_time(p, 0.0, &rt0);
	int rc = pipe_replay_fd(p, fd);
	int err = errno;
	close(fd);
	results_retry(&results);
	results_fini(&results);
	if (rc < 0) {
		fprintf(stderr, "lmscald: %s: read error: %s\n", o->replay, strerror(err));
		return 1;
	}
	const struct pipe_stats *st = pipe_stats(p);
	printf("{\"frames\":%" PRIu64 ",\"bad_frames\":%" PRIu64 ",\"scans\":%" PRIu64
	       ",\"gaps\":%" PRIu64 ",\"fixes\":%" PRIu64 "}\n",
	       st->frames, st->bad_frames, st->scans, st->gaps, st->fixes);
	fflush(stdout);
	log_msg(LOG_INFO, TAG, "replay %s as %s: %" PRIu64 " lost scans, %" PRIu64 " duplicates, %" PRIu64
	        " other events, %" PRIu64 " fits, %" PRIu64 " locks",
	        o->replay, sc->name, st->lost_scans, st->duplicates, st->other_ssn, st->fits, st->locks);
	return 0;
}

/* ---- live ------------------------------------------------------------ */

static void start_beeper(const struct cfg *c)
{
	char err[256];
	beep_ok = 0;
	cue_set_beep(NULL);
	if (beep_init(&beeper, c->beep_device, 0, err, sizeof err) < 0) {
		/* Tones are for the operator; acquisition goes on without them. */
		log_msg(LOG_ERR, TAG, "beeper %s: %s; running without tones", c->beep_device, err);
		return;
	}
	cfg_apply_beep_patterns(c, &beeper);
	beep_ok = 1;
	cue_set_beep(&beeper);
}

static void stop_beeper(void)
{
	if (beep_ok)
		beep_fini(&beeper);
	beep_ok = 0;
	cue_set_beep(NULL);
}

static int start_slot(const struct cfg *c, const struct cfg_scanner *sc, double now_s)
{
	for (int k = 0; k < CFG_MAX_SCANNERS; k++) {
		if (slot_used[k])
			continue;
		struct detect_params dp;
		struct track_params tp;
		cfg_detect_params(c, sc, &dp);
		cfg_track_params(c, sc, &tp);
		pipe_init(pipe_slot(k), sc->name, &dp, &tp, &ctx, NULL, NULL);
		session_init(&sessions[k], sc, pipe_slot(k), &results, now_s);
		slot_used[k] = 1;
		return k;
	}
	return -1;
}

static void stop_slot(int k, double now_s)
{
	struct timespec rt;
	rt_now(&rt);
	session_stop(&sessions[k], now_s, &rt);
	session_fini(&sessions[k]);
	slot_used[k] = 0;
}

/* Same settings for scanner sc in configs a and b? */
static int same_scanner(const struct cfg *a, const struct cfg_scanner *sa,
                        const struct cfg *b, const struct cfg_scanner *sb)
{
	struct detect_params da, db;
	struct track_params ta, tb;
	cfg_detect_params(a, sa, &da);
	cfg_detect_params(b, sb, &db);
	cfg_track_params(a, sa, &ta);
	cfg_track_params(b, sb, &tb);
	return !memcmp(sa, sb, sizeof *sa) && !memcmp(&da, &db, sizeof da) && !memcmp(&ta, &tb, sizeof ta);
}

static void reload(const struct opts *o, double now_s)
{
	static struct cfg_errors e;
	log_msg(LOG_NOTICE, TAG, "SIGHUP: reloading %s", o->config);
	if (cfg_load(o->config, &cfg_new, &e) < 0) {
		log_cfg_errors(LOG_ERR, &e);
		log_msg(LOG_ERR, TAG, "%s is invalid (%d error%s): keeping the running configuration",
		        o->config, e.n, e.n == 1 ? "" : "s");
		struct timespec rt;
		rt_now(&rt);
		results_reopen(&results);
		results_error(&results, &rt, NULL, "reload refused: invalid configuration", NULL, 0);
		return;
	}
	notify_reloading();
	/* Results: a new place needs a new log; otherwise reopen (rotation). */
	int moved = !o->out && (strcmp(cfg_new.results_dir, cfg_live.results_dir) ||
	                        strcmp(cfg_new.results_file, cfg_live.results_file));
	/* Scanners that changed or left are stopped (their fixes become
	 * final); unchanged ones keep streaming. */
	int keep[CFG_MAX_SCANNERS] = { 0 };
	for (int k = 0; k < CFG_MAX_SCANNERS; k++) {
		if (!slot_used[k])
			continue;
		const struct cfg_scanner *old = &sessions[k].cfg;
		const struct cfg_scanner *nw = cfg_find_scanner(&cfg_new, old->name);
		if (nw && same_scanner(&cfg_live, old, &cfg_new, nw)) {
			keep[nw - cfg_new.scanner] = 1;
			continue;
		}
		log_msg(LOG_INFO, TAG, "[%s] %s", old->name, nw ? "settings changed: restarting" : "removed");
		stop_slot(k, now_s);
	}
	if (moved) {
		results_fini(&results);
		if (open_results(&cfg_new, o->out) < 0) {
			log_msg(LOG_ERR, TAG, "new results place unusable: back to the old one");
			open_results(&cfg_live, o->out);
		}
	} else {
		results_reopen(&results);
	}
	if (strcmp(cfg_new.beep_device, cfg_live.beep_device)) {
		stop_beeper();
		start_beeper(&cfg_new);
	} else if (beep_ok) {
		/* Same device: new tone patterns take effect from the next step. */
		cfg_apply_beep_patterns(&cfg_new, &beeper);
	}
	/* Sessions point into their own copies of the scanner settings, so
	 * the old config can be overwritten now. */
	cfg_live = cfg_new;
	for (int i = 0; i < cfg_live.n_scanners; i++)
		if (!keep[i] && start_slot(&cfg_live, &cfg_live.scanner[i], now_s) < 0)
			log_msg(LOG_ERR, TAG, "[%s] no free slot", cfg_live.scanner[i].name);
	start_event("reload", &cfg_live);
	notify_ready(NULL);
	log_msg(LOG_NOTICE, TAG, "configuration reloaded: %d scanner%s", cfg_live.n_scanners,
	        cfg_live.n_scanners == 1 ? "" : "s");
}

static void status_line(double now_s, char *buf, size_t cap)
{
	size_t o = 0;
	buf[0] = '\0';
	for (int k = 0; k < CFG_MAX_SCANNERS && o + 2 < cap; k++) {
		if (!slot_used[k])
			continue;
		if (o) {
			o += (size_t)snprintf(buf + o, cap - o, "; ");
			if (o >= cap)
				break;
		}
		session_status(&sessions[k], now_s, buf + o, cap - o);
		o += strlen(buf + o);
	}
	/* Records the disk refuses are the one thing the operator must act
	 * on besides the scanners: say so where systemctl status shows it. */
	int q = results_queued(&results);
	if (q > 0 && o + 2 < cap)
		snprintf(buf + o, cap - o, "%sresults: %d record%s not saved yet", o ? "; " : "", q,
		         q == 1 ? "" : "s");
}

static int setup_signals(void)
{
	sigset_t set;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	sigaddset(&set, SIGHUP);
	if (sigprocmask(SIG_BLOCK, &set, NULL) < 0)
		return -1;
	signal(SIGPIPE, SIG_IGN);
	return signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
}

static int run_live(const struct opts *o)
{
	int sfd = setup_signals();
	if (sfd < 0) {
		log_msg(LOG_ERR, TAG, "signalfd: %s", strerror(errno));
		return 1;
	}
	if (open_results(&cfg_live, o->out) < 0)
		return 1;
	ctx.results = &results;
	ctx.next_id = results_max_id(&results) + 1;
	start_event("live", &cfg_live);
	start_beeper(&cfg_live);

	double now = mono_now();
	for (int i = 0; i < cfg_live.n_scanners; i++)
		start_slot(&cfg_live, &cfg_live.scanner[i], now);

	double wd_interval = notify_init();
	double next_wd = now, next_status = now;
	char status[1024], last_status[1024] = "";
	status_line(now, status, sizeof status);
	notify_ready(status);
	log_msg(LOG_NOTICE, TAG, "lmscald %s started: %d scanner%s, results id from %" PRIu64, LMSCAL_VERSION,
	        cfg_live.n_scanners, cfg_live.n_scanners == 1 ? "" : "s", ctx.next_id);

	int stopping = 0;
	double stop_deadline = 0;
	for (;;) {
		struct pollfd pfd[1 + CFG_MAX_SCANNERS];
		int slot_of[1 + CFG_MAX_SCANNERS];
		int n = 0;
		pfd[n].fd = sfd;
		pfd[n].events = POLLIN;
		slot_of[n++] = -1;
		double dl = now + 1.0;   /* status at least once a second */
		if (next_status < dl)
			dl = next_status;
		if (wd_interval > 0 && next_wd < dl)
			dl = next_wd;
		for (int k = 0; k < CFG_MAX_SCANNERS; k++) {
			if (!slot_used[k])
				continue;
			short ev;
			int fd = session_pollfd(&sessions[k], &ev);
			if (fd >= 0) {
				pfd[n].fd = fd;
				pfd[n].events = ev;
				slot_of[n++] = k;
			}
			double d = session_deadline(&sessions[k]);
			if (d >= 0 && d < dl)
				dl = d;
		}
		if (beep_ok) {
			double d = beep_tick(&beeper, now);
			if (d >= 0 && d < dl)
				dl = d;
		}
		if (stopping && stop_deadline < dl)
			dl = stop_deadline;
		int timeout_ms = (int)((dl - now) * 1000.0 + 0.999);
		if (timeout_ms < 0)
			timeout_ms = 0;
		int pr = poll(pfd, (nfds_t)n, timeout_ms);
		if (pr < 0 && errno != EINTR) {
			log_msg(LOG_ERR, TAG, "poll: %s", strerror(errno));
			break;
		}
		now = mono_now();
		struct timespec rt;
		rt_now(&rt);
		for (int i = 1; pr > 0 && i < n; i++)
			if (pfd[i].revents)
				session_io(&sessions[slot_of[i]], pfd[i].revents, now, &rt);
		if (pr > 0 && (pfd[0].revents & POLLIN)) {
			struct signalfd_siginfo si;
			while (read(sfd, &si, sizeof si) == (ssize_t)sizeof si) {
				if (si.ssi_signo == SIGHUP && !stopping) {
					reload(o, now);
				} else if ((si.ssi_signo == SIGTERM || si.ssi_signo == SIGINT) && !stopping) {
					log_msg(LOG_NOTICE, TAG, "%s: stopping", si.ssi_signo == SIGTERM ? "SIGTERM" : "SIGINT");
					notify_stopping();
					stopping = 1;
					stop_deadline = now + SESSION_STOP_WAIT_S + 0.5;
					rt_now(&rt);
					for (int k = 0; k < CFG_MAX_SCANNERS; k++)
						if (slot_used[k])
							session_stop(&sessions[k], now, &rt);
					if (beep_ok)
						beep_silence(&beeper);
				}
			}
		}
		for (int k = 0; k < CFG_MAX_SCANNERS; k++)
			if (slot_used[k])
				session_timer(&sessions[k], now, &rt);
		results_retry(&results);
		if (wd_interval > 0 && now >= next_wd) {
			notify_watchdog();
			next_wd = now + wd_interval;
		}
		if (now >= next_status) {
			status_line(now, status, sizeof status);
			if (strcmp(status, last_status)) {
				notify_status(status);
				memcpy(last_status, status, sizeof status);
			}
			next_status = now + 1.0;
		}
		if (stopping) {
			int all = 1;
			for (int k = 0; k < CFG_MAX_SCANNERS; k++)
				if (slot_used[k] && !session_stopped(&sessions[k]))
					all = 0;
			if (all || now >= stop_deadline)
				break;
		}
	}
	for (int k = 0; k < CFG_MAX_SCANNERS; k++)
		if (slot_used[k])
			stop_slot(k, now);
	stop_beeper();
	struct timespec rt;
	rt_now(&rt);
	results_stop(&results, &rt);
	results_retry(&results);
	results_fini(&results);
	close(sfd);
	log_msg(LOG_NOTICE, TAG, "stopped");
	return stopping ? 0 : 1;
}

int main(int argc, char **argv)
{
	struct opts o;
	static struct cfg_errors e;
	if (parse_args(argc, argv, &o) < 0)
		return 2;
	log_set_level(o.verbose ? LOG_DEBUG : LOG_INFO);
	if (cfg_load(o.config, &cfg_live, &e) < 0) {
		if (o.check)
			fputs(e.text, stderr);
		else
			log_cfg_errors(LOG_ERR, &e);
		return 1;
	}
	if (o.check)
		return check_start(&cfg_live, o.out);
	if (o.replay)
		return run_replay(&o);
	return run_live(&o);
}
