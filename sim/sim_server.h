/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_server.h — the TCP side of lms511-sim: one listening socket, one
 * client at a time (later clients are served after a disconnect), a
 * single-threaded non-blocking poll() loop with CLOCK_MONOTONIC deadlines,
 * scans at the scan period divided by --speed, the socket-level faults
 * (split, drop, stall, slowstart, sfa).  Bounded output buffer.
 */
#ifndef LMSCAL_SIM_SERVER_H
#define LMSCAL_SIM_SERVER_H

#include <stdint.h>

#include "sim_fault.h"
#include "sim_scene.h"

struct sim_server_opts {
	const char *bind_addr;     /* IPv4 dotted quad, default 127.0.0.1 */
	int    port;               /* 0: ephemeral */
	double duration_s;         /* wall time to run; 0: until SIGTERM/SIGINT */
	double speed;              /* scene time / wall time, > 0 */
	uint64_t seed;
	struct sim_faults faults;
};

/* Runs the simulated device until the duration ends or a signal arrives.
 * Prints "port N" on stdout once bound.  Returns the process exit code. */
int sim_server_run(const struct sim_scene *sc, const struct sim_server_opts *o);

#endif
