/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * resolve.c — host names resolved off the poll loop (resolve.h).
 *
 * getaddrinfo has no timeout of its own: with a name server that does not
 * answer it takes the resolver's timeout times its attempts times the
 * servers, tens of seconds, and inside the loop that would stall every
 * scanner and the watchdog.  So a name is looked up in a child process,
 * one per slot: the child calls getaddrinfo, writes the first address to
 * a pipe in one write(2) and exits.  The loop only reads the pipe (non-
 * blocking) when the session asks.  A lookup past its timeout is ended
 * with SIGKILL, which a thread could not be; and what getaddrinfo loads
 * and allocates (NSS modules, the resolver's buffers, a stack) stays in
 * the child, off the daemon's memory.  The caller polls (RESOLVE_POLL_S)
 * instead of being woken: lookups are rare, and a short poll keeps this
 * out of the loop's descriptor set.
 */
#include "resolve.h"
#include "log.h"

#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#define TAG "resolve"
#define RESOLVE_HOST_MAX 256

/* What the child writes: one record, well under PIPE_BUF, so a single
 * write(2) is atomic and the reader sees all of it or nothing. */
struct answer {
	int rc;                          /* getaddrinfo's, or EAI_SYSTEM */
	int err;                         /* errno for EAI_SYSTEM */
	socklen_t len;
	struct sockaddr_storage addr;
};

enum slot_state { SLOT_FREE = 0, SLOT_RUNNING, SLOT_OK };

struct slot {
	char host[RESOLVE_HOST_MAX];
	char port[8];
	enum slot_state st;
	pid_t pid;                       /* the running child, or 0 */
	int fd;                          /* its pipe, read end, or -1 */
	pid_t zombie;                    /* a child ended but not reaped yet */
	double started_s, deadline_s, answered_s;
	struct sockaddr_storage addr;
	socklen_t len;
};

static struct slot slots[RESOLVE_SLOTS];
static int slots_ready;

static void reap(struct slot *s)
{
	if (s->zombie > 0 && waitpid(s->zombie, NULL, WNOHANG) != 0)
		s->zombie = 0;
}

static void end_child(struct slot *s, int kill_it)
{
	if (s->fd >= 0)
		close(s->fd);
	s->fd = -1;
	if (s->pid > 0) {
		if (kill_it)
			kill(s->pid, SIGKILL);
		s->zombie = s->pid;
		s->pid = 0;
		reap(s);
	}
}

static void child(int fd, const char *host, const char *port, pid_t parent)
{
	struct addrinfo hints, *ai = NULL;
	struct answer a;
	sigset_t none;
	/* The daemon's blocked signals (taken by its signalfd) would make a
	 * stop wait for this child; and it must not outlive the daemon, even
	 * one killed with SIGKILL. */
	sigemptyset(&none);
	sigprocmask(SIG_SETMASK, &none, NULL);
	prctl(PR_SET_PDEATHSIG, SIGKILL);
	if (getppid() != parent)
		_exit(1);
	memset(&hints, 0, sizeof hints);
	memset(&a, 0, sizeof a);
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_STREAM;
	hints.ai_flags = AI_NUMERICSERV;
	a.rc = getaddrinfo(host, port, &hints, &ai);
	a.err = errno;
	if (a.rc == 0 && ai && ai->ai_addrlen <= sizeof a.addr) {
		memcpy(&a.addr, ai->ai_addr, ai->ai_addrlen);
		a.len = ai->ai_addrlen;
	} else if (a.rc == 0)
		a.rc = EAI_FAIL;
	ssize_t w = write(fd, &a, sizeof a);
	_exit(w == (ssize_t)sizeof a ? 0 : 1);
}

/* Starts a lookup in s.  0, or -1 with a reason in err. */
static int start(struct slot *s, double timeout_s, double now_s, char *err, size_t errcap)
{
	int p[2];
	if (pipe2(p, O_CLOEXEC | O_NONBLOCK) != 0) {
		snprintf(err, errcap, "cannot start a lookup: pipe: %s", strerror(errno));
		return -1;
	}
	pid_t parent = getpid();
	pid_t pid = fork();
	if (pid < 0) {
		snprintf(err, errcap, "cannot start a lookup: fork: %s", strerror(errno));
		close(p[0]);
		close(p[1]);
		return -1;
	}
	if (pid == 0) {
		close(p[0]);
		child(p[1], s->host, s->port, parent);
	}
	close(p[1]);
	s->pid = pid;
	s->fd = p[0];
	s->st = SLOT_RUNNING;
	s->started_s = now_s;
	s->deadline_s = now_s + timeout_s;
	return 0;
}

/* The slot for host:port, or a free one.  NULL when every slot holds a
 * running lookup. */
static struct slot *find(const char *host, const char *port)
{
	struct slot *idle = NULL;
	if (!slots_ready) {
		for (int i = 0; i < RESOLVE_SLOTS; i++)
			slots[i].fd = -1;
		slots_ready = 1;
	}
	for (int i = 0; i < RESOLVE_SLOTS; i++) {
		struct slot *s = &slots[i];
		reap(s);
		if (s->st != SLOT_FREE && !strcmp(s->host, host) && !strcmp(s->port, port))
			return s;
		if (s->st != SLOT_RUNNING && (!idle || s->st == SLOT_FREE))
			idle = s;
	}
	if (idle) {
		snprintf(idle->host, sizeof idle->host, "%s", host);
		snprintf(idle->port, sizeof idle->port, "%s", port);
		idle->st = SLOT_FREE;
	}
	return idle;
}

static int literal(const char *host, const char *port, struct sockaddr_storage *addr,
                   socklen_t *len)
{
	struct addrinfo hints, *ai = NULL;
	memset(&hints, 0, sizeof hints);
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_STREAM;
	hints.ai_flags = AI_NUMERICHOST | AI_NUMERICSERV;
	if (getaddrinfo(host, port, &hints, &ai) != 0 || !ai)
		return 0;
	int ok = ai->ai_addrlen <= sizeof *addr;
	if (ok) {
		memcpy(addr, ai->ai_addr, ai->ai_addrlen);
		*len = ai->ai_addrlen;
	}
	freeaddrinfo(ai);
	return ok;
}

/* Collects the child's answer when it is there: 1 answered (slot OK or
 * FREE with err set), 0 still running. */
static int collect(struct slot *s, double now_s, char *err, size_t errcap, int *failed)
{
	struct answer a;
	ssize_t n = read(s->fd, &a, sizeof a);
	if (n < 0 && (errno == EAGAIN || errno == EINTR))
		return 0;
	*failed = 1;
	if (n == (ssize_t)sizeof a) {
		if (a.rc == 0) {
			s->addr = a.addr;
			s->len = a.len;
			s->answered_s = now_s;
			s->st = SLOT_OK;
			*failed = 0;
		} else
			snprintf(err, errcap, "%s", a.rc == EAI_SYSTEM ? strerror(a.err) : gai_strerror(a.rc));
	} else
		snprintf(err, errcap, "the lookup process ended without an answer");
	end_child(s, 0);
	if (*failed)
		s->st = SLOT_FREE;
	return 1;
}

int resolve_get(const char *host, unsigned port, double timeout_s, double now_s,
                struct sockaddr_storage *addr, socklen_t *len, char *err, size_t errcap)
{
	char p[8];
	int failed = 0;
	snprintf(p, sizeof p, "%u", port);
	if (strlen(host) >= RESOLVE_HOST_MAX) {
		snprintf(err, errcap, "host name too long");
		return -1;
	}
	/* An address needs no lookup, and no child. */
	if (literal(host, p, addr, len))
		return 1;

	struct slot *s = find(host, p);
	if (!s) {
		snprintf(err, errcap, "%d host name lookups already running", RESOLVE_SLOTS);
		return -1;
	}
	if (s->st == SLOT_RUNNING) {
		if (!collect(s, now_s, err, errcap, &failed)) {
			if (now_s < s->deadline_s)
				return 0;
			/* Over its time: ended, and reported as the failure. */
			end_child(s, 1);
			s->st = SLOT_FREE;
			snprintf(err, errcap, "no answer within %.1f s", now_s - s->started_s);
			log_msg(LOG_WARNING, TAG, "%s: lookup ended after %.1f s (the name server does "
			        "not answer)", host, now_s - s->started_s);
			return -1;
		}
		if (failed)
			return -1;
	}
	if (s->st == SLOT_OK && now_s - s->answered_s < RESOLVE_TTL_S) {
		*addr = s->addr;
		*len = s->len;
		return 1;
	}
	/* Free, or an answer past its time: look it up (again). */
	if (start(s, timeout_s, now_s, err, errcap) != 0) {
		s->st = SLOT_FREE;
		return -1;
	}
	return 0;
}

int resolve_busy(void)
{
	int n = 0;
	for (int i = 0; i < RESOLVE_SLOTS; i++) {
		reap(&slots[i]);
		n += slots[i].pid > 0 || slots[i].zombie > 0;
	}
	return n;
}
