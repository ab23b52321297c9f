/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * rec.h — optional raw recording of one scanner's device->host byte
 * stream, appended exactly as received, so that `lmscald --replay FILE`
 * can run the same bytes through the pipeline later.  A failing disk
 * disables the recording (logged once); it never stops acquisition.
 */
#ifndef LMSCAL_REC_H
#define LMSCAL_REC_H

#include <stddef.h>
#include <stdint.h>

struct rec {
	int fd;                 /* -1: off */
	uint64_t bytes;         /* written since open */
	char path[256];
};

/* Opens path for appending (created 0640).  path "" leaves it off.
 * 0, or -1 with errno (the recording stays off). */
int  rec_open(struct rec *r, const char *path);
/* Appends n bytes; on a write error logs why and switches off. */
void rec_write(struct rec *r, const uint8_t *p, size_t n);
void rec_close(struct rec *r);

#endif
