/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * notify.c — thin wrapper over libsystemd's sd_notify (notify.h).
 */
#include "notify.h"

#include <stdint.h>
#include <systemd/sd-daemon.h>
#include "log.h"

double notify_init(void)
{
	uint64_t usec = 0;
	int r = sd_watchdog_enabled(0, &usec);
	if (r <= 0 || usec == 0)
		return 0.0;
	/* Ping at half the timeout: one missed loop turn is not a restart. */
	return (double)usec * 1e-6 / 2.0;
}

void notify_ready(const char *status)
{
	if (status)
		sd_notifyf(0, "READY=1\nSTATUS=%s", status);
	else
		sd_notify(0, "READY=1");
}

void notify_status(const char *status)
{
	sd_notifyf(0, "STATUS=%s", status);
}

void notify_watchdog(void)
{
	sd_notify(0, "WATCHDOG=1");
}

void notify_reloading(void)
{
	sd_notify(0, "RELOADING=1");
}

void notify_stopping(void)
{
	sd_notify(0, "STOPPING=1");
}
