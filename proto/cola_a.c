/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cola_a.c — the CoLa-A probe and its answer (cola_a.h).
 */
#include "cola_a.h"

#include <stdio.h>
#include <string.h>

#define COLA_A_STX 0x02
#define COLA_A_ETX 0x03

ssize_t cola_a_req_ident(uint8_t *out, size_t cap)
{
	static const char probe[] = "\x02sRN DeviceIdent\x03";
	if (cap < sizeof probe - 1)
		return -1;
	memcpy(out, probe, sizeof probe - 1);
	return (ssize_t)(sizeof probe - 1);
}

int cola_a_find_answer(const uint8_t *p, size_t n, char *dev, size_t dev_cap)
{
	if (dev_cap > 0)
		dev[0] = '\0';
	/* A CoLa-B frame starts 02 02 02 02: STX followed by 's' is only ever
	 * CoLa-A, whatever the command. */
	for (size_t i = 0; i + 1 < n; i++) {
		if (p[i] != COLA_A_STX || p[i + 1] != 's')
			continue;
		const uint8_t *etx = memchr(p + i, COLA_A_ETX, n - i);
		if (!etx)
			return 0;
		/* The text, with anything unprintable made '?': it ends up in
		 * the journal. */
		char text[96], name[48];
		size_t len = (size_t)(etx - (p + i + 1));
		if (len >= sizeof text)
			len = sizeof text - 1;
		for (size_t k = 0; k < len; k++) {
			uint8_t c = p[i + 1 + k];
			text[k] = c >= 0x20 && c < 0x7f ? (char)c : '?';
		}
		text[len] = '\0';
		/* "sRA DeviceIdent 8 LMS511xx 5 V1.80": skip the length token */
		if (sscanf(text, "sRA DeviceIdent %*s %47s", name) == 1 && dev_cap > 0)
			snprintf(dev, dev_cap, "%s", name);
		return 1;
	}
	return 0;
}
