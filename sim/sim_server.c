/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_server.c — poll() loop of lms511-sim.  Scene time starts with the
 * first scan streamed to a subscriber (so a demo's spheres appear after the
 * client has connected) and then runs on at --speed whether or not anyone
 * listens, like the world in front of a real scanner.  A reconnecting client
 * resumes the same scene, with the telegram counter continuing.
 */
#include "sim_server.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "sim_device.h"

/* Output queue: room for ~70 full 0.1667° scans.  A client that stops
 * reading loses scans (counted) instead of growing our memory. */
#define OUT_CAP (256u * 1024u)
/* Largest chunk written per send() without the split fault. */
#define WRITE_CHUNK 65536u
/* If the loop falls this far behind the scan schedule, it resynchronises
 * instead of bursting the missed scans. */
#define MAX_LAG_S 0.5

static volatile sig_atomic_t stop_flag;

static void on_signal(int sig)
{
	(void)sig;
	stop_flag = 1;
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

struct srv {
	const struct sim_server_opts *o;
	struct sim_device dev;
	/* Fault decisions, one stream each so that the faults of scan k do not
	 * depend on how the socket writes happened to be timed: frame faults
	 * (the same stream as --capture uses), split sizes, sFA answers. */
	struct sim_rng frng, split_rng, sfa_rng;
	struct sim_fault_counts fc;
	int lfd, cfd;
	double t_start, conn_stream_start;
	int conn_streamed;               /* streaming began in this session */
	int scene_started;
	double next_scan;
	uint8_t out[OUT_CAP];
	size_t out_len, out_off;
	uint8_t frame[COLA_MAX_FRAME];
	struct cola_deframer rx;
	uint64_t connections, rejected, dropped_full, requests, ignored_booting;
};

static struct srv S;   /* large buffers: static, not on the stack */

static int queue(void *ctx, const uint8_t *p, size_t n)
{
	struct srv *s = ctx;
	if (s->out_off > 0 && s->out_len + n > OUT_CAP) {
		memmove(s->out, s->out + s->out_off, s->out_len - s->out_off);
		s->out_len -= s->out_off;
		s->out_off = 0;
	}
	if (s->out_len + n > OUT_CAP)
		return -1;
	memcpy(s->out + s->out_len, p, n);
	s->out_len += n;
	return 0;
}

static size_t queued(const struct srv *s)
{
	return s->out_len - s->out_off;
}

static void close_client(struct srv *s, const char *why)
{
	if (s->cfd < 0)
		return;
	fprintf(stderr, "lms511-sim: client disconnected (%s)\n", why);
	close(s->cfd);
	s->cfd = -1;
	s->out_len = s->out_off = 0;
	sim_dev_disconnect(&s->dev);
}

static int listen_on(const char *addr, int port)
{
	struct sockaddr_in sa;
	memset(&sa, 0, sizeof sa);
	sa.sin_family = AF_INET;
	sa.sin_port = htons((uint16_t)port);
	if (inet_pton(AF_INET, addr, &sa.sin_addr) != 1) {
		fprintf(stderr, "lms511-sim: --bind: '%s' is not an IPv4 address\n", addr);
		return -1;
	}
	int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (fd < 0) {
		fprintf(stderr, "lms511-sim: socket: %s\n", strerror(errno));
		return -1;
	}
	int one = 1;
	setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
	if (bind(fd, (struct sockaddr *)&sa, sizeof sa) < 0 || listen(fd, 4) < 0) {
		fprintf(stderr, "lms511-sim: bind %s:%d: %s\n", addr, port, strerror(errno));
		close(fd);
		return -1;
	}
	socklen_t sl = sizeof sa;
	getsockname(fd, (struct sockaddr *)&sa, &sl);
	printf("port %u\n", (unsigned)ntohs(sa.sin_port));
	fflush(stdout);
	return fd;
}

static void read_client(struct srv *s, double now);

static void accept_client(struct srv *s, double now)
{
	int fd = accept4(s->lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
	if (fd < 0)
		return;
	/* A client that reconnects at once may have closed the old session a
	 * moment before this poll round: read it first so its end of stream
	 * is seen before the new connection is judged a second client. */
	if (s->cfd >= 0)
		read_client(s, now);
	if (s->cfd >= 0) {
		/* One client at a time, like the device's single host port
		 * session: a second one is closed at once. */
		s->rejected++;
		close(fd);
		return;
	}
	int one = 1;
	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
	s->cfd = fd;
	s->connections++;
	s->conn_streamed = 0;
	s->out_len = s->out_off = 0;
	cola_deframer_init(&s->rx);
	sim_dev_connect(&s->dev);
	fprintf(stderr, "lms511-sim: client connected (#%llu)\n", (unsigned long long)s->connections);
}

static void handle_requests(struct srv *s, double now)
{
	const uint8_t *p;
	size_t len;
	while (cola_deframer_next(&s->rx, &p, &len) == 1) {
		s->requests++;
		if (s->o->faults.slowstart_s > 0 && now - s->t_start < s->o->faults.slowstart_s) {
			s->ignored_booting++;   /* a booting device answers nothing */
			continue;
		}
		ssize_t n;
		if (sim_rng_chance(&s->sfa_rng, s->o->faults.sfa_p)) {
			s->fc.sfa++;
			n = sim_dev_sfa(s->frame, sizeof s->frame, 0x0006);
		} else {
			n = sim_dev_request(&s->dev, p, len, s->frame, sizeof s->frame);
		}
		if (n > 0 && queue(s, s->frame, (size_t)n) < 0)
			s->dropped_full++;
	}
}

/* A CoLa-A host port (the cola-a fault): CoLa-B frames are not answered
 * at all, as a real device in the other dialect does (docs/cola-b.md §2.4);
 * an ASCII "sRN DeviceIdent" is answered in ASCII, lengths in hex. */
static void cola_a_requests(struct srv *s, const uint8_t *p, size_t n)
{
	static const char req[] = "\x02sRN DeviceIdent\x03";
	if (!memmem(p, n, req, sizeof req - 1))
		return;
	s->requests++;
	char a[96];
	int len = snprintf(a, sizeof a, "\x02sRA DeviceIdent %zX %s 5 V1.80\x03", strlen(s->dev.device_name),
	                   s->dev.device_name);
	if (queue(s, (const uint8_t *)a, (size_t)len) < 0)
		s->dropped_full++;
}

static void read_client(struct srv *s, double now)
{
	uint8_t buf[4096];
	for (;;) {
		ssize_t n = recv(s->cfd, buf, sizeof buf, 0);
		if (n == 0) {
			close_client(s, "end of stream");
			return;
		}
		if (n < 0) {
			if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
				return;
			close_client(s, strerror(errno));
			return;
		}
		if (s->o->faults.cola_a) {
			cola_a_requests(s, buf, (size_t)n);
			continue;
		}
		size_t off = 0;
		while (off < (size_t)n) {
			size_t took = cola_deframer_feed(&s->rx, buf + off, (size_t)n - off);
			off += took;
			uint64_t before = s->requests;
			handle_requests(s, now);
			if (took == 0 && s->requests == before) {
				/* a full deframer that yields nothing cannot make
				 * progress: end the session instead of spinning */
				close_client(s, "request buffer full");
				return;
			}
		}
	}
}

static void write_client(struct srv *s)
{
	int pieces = s->o->faults.split ? 16 : 4;
	while (queued(s) > 0 && pieces-- > 0) {
		size_t n = sim_fault_write_size(&s->o->faults, &s->split_rng, queued(s), WRITE_CHUNK);
		ssize_t w = send(s->cfd, s->out + s->out_off, n, MSG_NOSIGNAL);
		if (w < 0) {
			if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
				return;
			close_client(s, strerror(errno));
			return;
		}
		s->out_off += (size_t)w;
	}
	if (queued(s) == 0)
		s->out_len = s->out_off = 0;
}

/* Returns -1 when a scan could not be made into a telegram (the reason is
 * printed): the device model is wrong, and streaming on without that scan
 * would only show as a silent stream to the client. */
static int run_scans(struct srv *s, double now)
{
	const struct sim_faults *f = &s->o->faults;
	if (!s->scene_started) {
		if (s->cfd < 0 || !sim_dev_streaming(&s->dev))
			return 0;
		s->scene_started = 1;
		s->next_scan = now + sim_dev_period_us(&s->dev) * 1e-6 / s->o->speed;
		return 0;
	}
	if (s->cfd >= 0 && sim_dev_streaming(&s->dev) && !s->conn_streamed) {
		s->conn_streamed = 1;
		s->conn_stream_start = now;
	}
	if (now - s->next_scan > MAX_LAG_S)
		s->next_scan = now;
	while (now >= s->next_scan) {
		double streamed = s->conn_streamed ? now - s->conn_stream_start : 0.0;
		int may_output = s->cfd >= 0 && !(f->stall_s > 0 && streamed >= f->stall_s);
		ssize_t n = sim_dev_next_scan(&s->dev, may_output, s->frame, sizeof s->frame);
		if (n < 0) {
			fprintf(stderr, "lms511-sim: scan %llu cannot be sent: %s\n",
			        (unsigned long long)s->dev.scans_measured, s->dev.error);
			return -1;
		}
		if (n > 0 &&
		    sim_fault_emit_scan(f, &s->frng, s->frame, (size_t)n, queue, s, &s->fc) < 0)
			s->dropped_full++;
		s->next_scan += sim_dev_period_us(&s->dev) * 1e-6 / s->o->speed;
	}
	if (s->cfd >= 0 && s->conn_streamed && f->drop_s > 0 && now - s->conn_stream_start >= f->drop_s)
		close_client(s, "fault drop");
	return 0;
}

static void print_stats(const struct srv *s)
{
	fprintf(stderr,
	        "lms511-sim: stats connections=%llu rejected=%llu requests=%llu ignored_booting=%llu "
	        "scans=%llu telegrams=%llu dropped_full=%llu garbage=%llu garbage_bytes=%llu "
	        "badcrc=%llu truncated=%llu duplicated=%llu skipped=%llu sfa=%llu\n",
	        (unsigned long long)s->connections, (unsigned long long)s->rejected,
	        (unsigned long long)s->requests, (unsigned long long)s->ignored_booting,
	        (unsigned long long)s->dev.scans_measured, (unsigned long long)s->dev.telegrams_made,
	        (unsigned long long)s->dropped_full, (unsigned long long)s->fc.garbage_frames,
	        (unsigned long long)s->fc.garbage_bytes, (unsigned long long)s->fc.badcrc,
	        (unsigned long long)s->fc.truncated, (unsigned long long)s->fc.duplicated,
	        (unsigned long long)s->fc.skipped, (unsigned long long)s->fc.sfa);
}

int sim_server_run(const struct sim_scene *sc, const struct sim_server_opts *o)
{
	struct srv *s = &S;
	memset(s, 0, sizeof *s);
	s->o = o;
	s->cfd = -1;
	sim_dev_init(&s->dev, sc, o->seed, o->faults.refuse_login);
	if (o->faults.tim)
		s->dev.device_name = "TiM781S";
	sim_rng_seed(&s->frng, o->seed, 2);
	sim_rng_seed(&s->split_rng, o->seed, 5);
	sim_rng_seed(&s->sfa_rng, o->seed, 6);

	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);

	s->lfd = listen_on(o->bind_addr, o->port);
	if (s->lfd < 0)
		return 1;
	s->t_start = now_s();

	int failed = 0;
	while (!stop_flag) {
		double now = now_s();
		if (o->duration_s > 0 && now - s->t_start >= o->duration_s)
			break;
		if (run_scans(s, now) < 0) {
			failed = 1;
			break;
		}

		/* Sleep until the next deadline: scan, end of run, fault timers. */
		double wake = now + 1.0;
		if (s->scene_started && s->next_scan < wake)
			wake = s->next_scan;
		if (o->duration_s > 0 && s->t_start + o->duration_s < wake)
			wake = s->t_start + o->duration_s;
		if (s->conn_streamed && o->faults.drop_s > 0 &&
		    s->conn_stream_start + o->faults.drop_s < wake)
			wake = s->conn_stream_start + o->faults.drop_s;
		if (!s->scene_started && s->cfd >= 0 && now + 0.01 < wake)
			wake = now + 0.01;
		int timeout_ms = (int)ceil((wake - now) * 1000.0);
		if (timeout_ms < 0)
			timeout_ms = 0;

		struct pollfd pfd[2];
		int np = 0;
		pfd[np++] = (struct pollfd){ .fd = s->lfd, .events = POLLIN };
		if (s->cfd >= 0)
			pfd[np++] = (struct pollfd){ .fd = s->cfd,
			                             .events = POLLIN | (queued(s) ? POLLOUT : 0) };
		int r = poll(pfd, (nfds_t)np, timeout_ms);
		if (r < 0) {
			if (errno == EINTR)
				continue;
			fprintf(stderr, "lms511-sim: poll: %s\n", strerror(errno));
			break;
		}
		now = now_s();
		if (np > 1 && s->cfd >= 0 && (pfd[1].revents & (POLLIN | POLLHUP | POLLERR)))
			read_client(s, now);
		if (pfd[0].revents & POLLIN)
			accept_client(s, now);
		if (s->cfd >= 0 && queued(s))
			write_client(s);
	}
	close_client(s, "simulator stopping");
	close(s->lfd);
	print_stats(s);
	return failed;
}
