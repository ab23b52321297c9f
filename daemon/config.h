/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * config.h — lmscald's configuration (docs/design.md "The contract").
 *
 * The YAML file is parsed once, table-driven, into a struct cfg with a
 * default for every key that the contract does not require.  Unknown and
 * duplicate keys, wrong types and out-of-range values are errors reported
 * as "FILE:LINE:COL: message" lines.  The struct owns no heap memory, so a
 * new one can be loaded beside the old one and swapped in only when valid.
 */
#ifndef LMSCAL_CONFIG_H
#define LMSCAL_CONFIG_H

#include <stddef.h>
#include <stdint.h>
#include "beep.h"
#include "detect.h"
#include "track.h"

#define CFG_MAX_SCANNERS 8     /* a van carries 3; room for test rigs */
#define CFG_NAME_MAX     31    /* scanner names: [a-z0-9_-]{1,31} */
#define CFG_HOST_MAX     255   /* DNS name limit */
#define CFG_PATH_MAX     255

enum cfg_scan_mode {
	CFG_SCAN_KEEP = 0,      /* accept what the device has */
	CFG_SCAN_SET,           /* mLMPsetscancfg frequency_hz / resolution_deg */
};

struct cfg_scanner {
	char     name[CFG_NAME_MAX + 1];
	char     host[CFG_HOST_MAX + 1];
	uint16_t port;                  /* 2112: CoLa-B host port */
	int      side;                  /* +1 positive, -1 negative */
	enum cfg_scan_mode scan_mode;
	double   frequency_hz;          /* when scan_mode == SET (proto/lms5xx.h: 25) */
	double   resolution_deg;        /* when scan_mode == SET (the pair the device accepts) */
	int      echo;                  /* 1..5 */
	double   connect_timeout_s;     /* 5 */
	double   answer_timeout_s;      /* 5 */
	double   boot_timeout_s;        /* 120: failures within it are "booting" */
	int      watchdog_scans;        /* scan periods without a scan before a reconnect (25) */
	int      login_level;           /* 3 = authorised client */
	uint32_t password_hash;         /* F4724744 for level 3 */
	char     record[CFG_PATH_MAX + 1]; /* raw device->host recording, "" = off */
	double   range_noise_m;         /* σ_r, the LMS5xx data sheet's by default */
};

struct cfg {
	char   path[CFG_PATH_MAX + 1];  /* the file it came from */
	int    n_scanners;
	struct cfg_scanner scanner[CFG_MAX_SCANNERS];
	double sphere_radius_m;
	struct detect_params detect;    /* radius/sigma/echo are per scanner: see cfg_detect_params */
	struct track_params track;      /* radius/side per scanner: see cfg_track_params */
	char   results_dir[CFG_PATH_MAX + 1];
	char   results_file[CFG_PATH_MAX + 1];  /* "" = per-day files in results_dir */
	char   beep_device[CFG_PATH_MAX + 1];   /* "none", "stderr" or an evdev path */
	/* beep.patterns: every pattern, the built-in steps unless configured */
	struct beep_steps beep_pattern[BEEP_N_PATTERNS];
};

/* Error lines collected by a load, "FILE:LINE:COL: message\n" each. */
struct cfg_errors {
	int  n;
	char text[4096];
};

/* Fills c with every default (no scanners). */
void cfg_defaults(struct cfg *c);
/* Parses path into c.  Returns 0 when valid, else -1 with e->n > 0. */
int  cfg_load(const char *path, struct cfg *c, struct cfg_errors *e);
/* Same from a memory buffer; name is used in the messages. */
int  cfg_load_buffer(const char *name, const char *text, size_t len,
                     struct cfg *c, struct cfg_errors *e);
/* The scanner called name, or the first when name is NULL; NULL if none. */
const struct cfg_scanner *cfg_find_scanner(const struct cfg *c, const char *name);
/* Detection and tracking parameters for one scanner. */
void cfg_detect_params(const struct cfg *c, const struct cfg_scanner *s, struct detect_params *p);
void cfg_track_params(const struct cfg *c, const struct cfg_scanner *s, struct track_params *p);
/* Gives the beeper the configured tone patterns (after each beep_init). */
void cfg_apply_beep_patterns(const struct cfg *c, struct beep *b);
/* The configuration key of a pattern: "locked_good", ...; NULL if unknown. */
const char *cfg_beep_pattern_key(enum beep_pattern p);

#endif
