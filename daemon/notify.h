/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * notify.h — the systemd service protocol (sd_notify): READY=1, STATUS=,
 * WATCHDOG=1, RELOADING=1, STOPPING=1.  Without $NOTIFY_SOCKET every call
 * is a no-op, so the daemon runs the same in a terminal.  The protocol is
 * spoken without libsystemd (notify.c says why).
 */
#ifndef LMSCAL_NOTIFY_H
#define LMSCAL_NOTIFY_H

/* Reads WatchdogSec ($WATCHDOG_USEC, for this process when $WATCHDOG_PID
 * says so); returns the interval at which WATCHDOG=1 must be sent (half
 * the timeout), or 0 when off. */
double notify_init(void);
void notify_ready(const char *status);
void notify_status(const char *status);
void notify_watchdog(void);
void notify_reloading(void);
void notify_stopping(void);

#endif
