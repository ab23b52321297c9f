/*
 * resolve.c — host names resolved off the poll loop (resolve.h).
 *
 * getaddrinfo has no timeout of its own: with a DNS server that does not
 * answer it takes the resolver's timeout times its attempts times the
 * servers, tens of seconds, and inside the loop that would stall every
 * scanner and the watchdog.  So a name is looked up in a detached thread
 * per lookup, at most one per slot, and the loop only ever takes a mutex
 * for a few copies.  A thread that overruns is abandoned: its generation
 * no longer matches and its answer is dropped when it returns.  The
 * caller polls (RESOLVE_POLL_S) instead of being woken: lookups are rare,
 * and a short poll keeps this out of the loop's descriptor set.
 */
#include "resolve.h"
#include "log.h"

#include <errno.h>
#include <netdb.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#define TAG "resolve"
/* Room for getaddrinfo and the NSS modules it loads; only touched pages
 * count towards the daemon's memory. */
#define RESOLVE_STACK_BYTES (256 * 1024)
#define RESOLVE_HOST_MAX 256

enum slot_state { SLOT_FREE = 0, SLOT_RUNNING, SLOT_OK, SLOT_FAILED };

struct slot {
	char host[RESOLVE_HOST_MAX];     /* the name this slot is about */
	char port[8];
	enum slot_state st;
	unsigned gen;                    /* of the lookup the answer belongs to */
	int busy;                        /* a thread (maybe abandoned) runs */
	double started_s, deadline_s, answered_s;
	struct sockaddr_storage addr;
	socklen_t len;
	char why[128];
	/* Read by the thread: written only while !busy. */
	char q_host[RESOLVE_HOST_MAX];
	char q_port[8];
	unsigned q_gen;
};

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static struct slot slots[RESOLVE_SLOTS];

static void *lookup_thread(void *arg)
{
	struct slot *s = arg;
	struct addrinfo hints, *ai = NULL;
	memset(&hints, 0, sizeof hints);
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_STREAM;
	hints.ai_flags = AI_NUMERICSERV;
	int rc = getaddrinfo(s->q_host, s->q_port, &hints, &ai);

	pthread_mutex_lock(&lock);
	if (s->q_gen == s->gen && s->st == SLOT_RUNNING) {
		if (rc == 0 && ai && ai->ai_addrlen <= sizeof s->addr) {
			memcpy(&s->addr, ai->ai_addr, ai->ai_addrlen);
			s->len = ai->ai_addrlen;
			s->st = SLOT_OK;
		} else {
			snprintf(s->why, sizeof s->why, "%s",
			         rc == EAI_SYSTEM ? strerror(errno) : rc ? gai_strerror(rc) : "no address");
			s->st = SLOT_FAILED;
		}
		s->answered_s = -1;   /* stamped by the next resolve_get */
	}
	s->busy = 0;
	pthread_mutex_unlock(&lock);
	if (ai)
		freeaddrinfo(ai);
	return NULL;
}

/* Starts a lookup in s (lock held, s not busy).  0, or -1 with why set. */
static int start(struct slot *s, double timeout_s, double now_s)
{
	pthread_attr_t attr;
	pthread_t th;
	memcpy(s->q_host, s->host, sizeof s->q_host);
	memcpy(s->q_port, s->port, sizeof s->q_port);
	s->gen++;
	s->q_gen = s->gen;
	s->st = SLOT_RUNNING;
	s->busy = 1;
	s->started_s = now_s;
	s->deadline_s = now_s + timeout_s;
	int rc = pthread_attr_init(&attr);
	if (rc == 0) {
		pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
		pthread_attr_setstacksize(&attr, RESOLVE_STACK_BYTES);
		rc = pthread_create(&th, &attr, lookup_thread, s);
		pthread_attr_destroy(&attr);
	}
	if (rc != 0) {
		s->busy = 0;
		s->st = SLOT_FAILED;
		snprintf(s->why, sizeof s->why, "cannot start a lookup: %s", strerror(rc));
		return -1;
	}
	return 0;
}

/* The slot for host:port, or a free one (lock held).  NULL when every
 * slot holds a running lookup. */
static struct slot *find(const char *host, const char *port)
{
	struct slot *idle = NULL;
	for (int i = 0; i < RESOLVE_SLOTS; i++) {
		struct slot *s = &slots[i];
		/* A busy slot stays its host's, so that a hung lookup is not
		 * joined by a second one for the same name. */
		if ((s->st != SLOT_FREE || s->busy) && !strcmp(s->host, host) && !strcmp(s->port, port))
			return s;
		/* Any slot without a thread can be taken over, the free first. */
		if (!s->busy && (!idle || s->st == SLOT_FREE))
			idle = s;
	}
	if (idle) {
		memset(idle->host, 0, sizeof idle->host);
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

int resolve_get(const char *host, unsigned port, double timeout_s, double now_s,
                struct sockaddr_storage *addr, socklen_t *len, char *err, size_t errcap)
{
	char p[8];
	int rc;
	snprintf(p, sizeof p, "%u", port);
	if (strlen(host) >= RESOLVE_HOST_MAX) {
		snprintf(err, errcap, "host name too long");
		return -1;
	}
	/* An address needs no lookup, and no thread. */
	if (literal(host, p, addr, len))
		return 1;

	pthread_mutex_lock(&lock);
	struct slot *s = find(host, p);
	if (!s) {
		snprintf(err, errcap, "%d host name lookups still hung", RESOLVE_SLOTS);
		rc = -1;
		goto out;
	}
	if (s->st == SLOT_OK && s->answered_s < 0)
		s->answered_s = now_s;
	if (s->st == SLOT_OK && now_s - s->answered_s < RESOLVE_TTL_S) {
		*addr = s->addr;
		*len = s->len;
		rc = 1;
		goto out;
	}
	if (s->st == SLOT_RUNNING) {
		if (now_s < s->deadline_s) {
			rc = 0;
			goto out;
		}
		/* Abandoned: the thread's answer will not match the generation. */
		s->gen++;
		s->st = SLOT_FAILED;
		snprintf(s->why, sizeof s->why, "no answer within %.1f s", now_s - s->started_s);
		log_msg(LOG_WARNING, TAG, "%s: lookup abandoned after %.1f s (the name server does "
		        "not answer)", host, now_s - s->started_s);
	}
	if (s->st == SLOT_FAILED) {
		/* Reported once; the next call tries again. */
		snprintf(err, errcap, "%s", s->why);
		s->st = SLOT_FREE;
		rc = -1;
		goto out;
	}
	/* Free, or an answer past its time. */
	if (s->busy) {
		snprintf(err, errcap, "an earlier lookup is still hung");
		rc = -1;
		goto out;
	}
	if (start(s, timeout_s, now_s) != 0) {
		snprintf(err, errcap, "%s", s->why);
		s->st = SLOT_FREE;
		rc = -1;
		goto out;
	}
	rc = 0;
out:
	pthread_mutex_unlock(&lock);
	return rc;
}

int resolve_busy(void)
{
	int n = 0;
	pthread_mutex_lock(&lock);
	for (int i = 0; i < RESOLVE_SLOTS; i++)
		n += slots[i].busy;
	pthread_mutex_unlock(&lock);
	return n;
}
