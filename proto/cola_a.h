/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cola_a.h — as much of CoLa-A (ASCII SOPAS: STX, text, ETX) as it takes
 * to recognise a port that speaks it (docs/cola-b.md §2.4, §4 item 5):
 * the probe request and the reading of its answer.  lmscald speaks CoLa-B
 * only; a CoLa-A answer lets it name the mistake instead of timing out.
 * Pure functions: no I/O, no malloc.
 */
#ifndef LMSCAL_COLA_A_H
#define LMSCAL_COLA_A_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

/* Writes "STX sRN DeviceIdent ETX" into out; returns its length, or -1
 * when cap is too small. */
ssize_t cola_a_req_ident(uint8_t *out, size_t cap);

/* Looks for a CoLa-A telegram (STX, 's', …, ETX) in p.  Returns 1 when one
 * is complete in p, with the device's name from an "sRA DeviceIdent <len>
 * <name> …" answer in dev (printable ASCII, "" for another telegram);
 * 0 when p holds none (or only its start). */
int cola_a_find_answer(const uint8_t *p, size_t n, char *dev, size_t dev_cap);

#endif
