/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * resolve.h — scanner host names to addresses without blocking the poll
 * loop.
 *
 * An address literal is parsed on the spot.  A name is looked up by
 * getaddrinfo in a child process; the caller asks again (every
 * RESOLVE_POLL_S) until the answer is there or its timeout has passed.  A
 * lookup that overruns is ended (SIGKILL) and reported as the failure,
 * while every other scanner goes on.  Answers are kept RESOLVE_TTL_S.
 */
#ifndef LMSCAL_RESOLVE_H
#define LMSCAL_RESOLVE_H

#include <stddef.h>
#include <sys/socket.h>

/* How often a caller with a lookup in flight asks again (s). */
#define RESOLVE_POLL_S 0.05
/* How long an answer is used before the name is looked up again (s):
 * a reconnection within this time does not wait for the DNS. */
#define RESOLVE_TTL_S  60.0
/* Lookups tracked at once: one per configured scanner is enough. */
#define RESOLVE_SLOTS  8

/* host:port to an address.  now_s is CLOCK_MONOTONIC s; timeout_s bounds
 * a lookup started by this call.  Returns 1 with addr and len set, 0 while
 * the lookup runs (ask again later), or -1 with a reason in err (then the
 * next call starts a new lookup). */
int resolve_get(const char *host, unsigned port, double timeout_s, double now_s,
                struct sockaddr_storage *addr, socklen_t *len, char *err, size_t errcap);

/* Lookup processes running or not yet reaped, for tests. */
int resolve_busy(void);

#endif
