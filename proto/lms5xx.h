/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * lms5xx.h — the SICK LMS5xx family as lmscal drives it (docs/cola-b.md §4):
 * the one home of the device's facts.  The daemon checks its configuration
 * and the device's answers against this table, the simulator plays it and
 * the test generator makes scans of it.  (The solver's plan keeps a copy of
 * the defaults, since solver/core may not include proto/;
 * test_solver_plan_device fails when the two differ.)  Data and look-ups
 * only: no I/O, no allocation.
 *
 * A new device variant is a change of this table, not of the daemon, the
 * simulator and the tests.
 */
#ifndef LMSCAL_LMS5XX_H
#define LMSCAL_LMS5XX_H

#include <stddef.h>
#include <stdint.h>

/* Points of one scan line at most: the 190° field of view at the finest
 * step, 190° / 0.1667° + 1 (§4 item 3).  A macro, not a table member,
 * because it sizes arrays: the decoder's channels, the detector's and the
 * fits' scratch buffers. */
#define LMS5XX_MAX_POINTS 1141

/* DIST and RSSI channels a telegram carries at most (§4 item 4): sizes
 * arrays too. */
#define LMS5XX_MAX_ECHOES 5

/* One scan configuration in mLMPsetscancfg's units (cola-b.md §2.2). */
struct lms5xx_mode {
	uint16_t freq_hz100;      /* 1/100 Hz: 2500 = 25 Hz */
	uint16_t step_1e4deg;     /* 1/10000 degree: 1667 = 0.1667° */
};

struct lms5xx_model {
	const char *family;                   /* "LMS5xx", for messages */
	/* DeviceIdent names of the family start with one of these (compared
	 * without case: recordings show "LMS511-10100 PRO", manuals "lms5xx"). */
	const char *const *ident_prefixes;
	size_t n_ident_prefixes;
	/* Telegram angles of the whole field of view, 1/10000 degree (§4 item 1). */
	int32_t fov_start_1e4deg;
	int32_t fov_stop_1e4deg;
	unsigned max_points;                  /* LMS5XX_MAX_POINTS */
	/* The frequency × step pairs mLMPsetscancfg accepts (status 0), by
	 * frequency then step. */
	const struct lms5xx_mode *modes;
	size_t n_modes;
	/* Every step the family's manuals name, offered at some frequency or
	 * not (0.75° is in the older manual only): a step outside this list is
	 * "resolution unknown" (status 3 with an unknown frequency, 2 with a
	 * known one), one inside it but not paired is "not at this frequency". */
	const uint16_t *known_steps;
	size_t n_known_steps;
	/* Echo and data-channel policy (§2.2, §4 item 4): the firmware picks
	 * echoes with FREchoFilter and ignores the mask beyond DIST1, and
	 * sends 8-bit RSSI only. */
	unsigned max_echoes;                  /* LMS5XX_MAX_ECHOES */
	uint8_t  channel_mask;                /* LMDscandatacfg: DIST1 */
	uint8_t  rssi_16bit;                  /* 0: 8-bit RSSI only */
	uint8_t  echo_filter_first;           /* FREchoFilter codes */
	uint8_t  echo_filter_all;
	uint16_t port_cola_b;                 /* TCP port of CoLa-B (§4 item 5) */
	/* Defaults of the daemon, the simulator, the generator and the plan. */
	const struct lms5xx_mode *default_mode;   /* a row of modes: 25 Hz, 0.1667° */
	double range_noise_m;                 /* σ_r, 1σ at 1–10 m (data sheet, HR) */
	double max_range_m;                   /* working range */
};

extern const struct lms5xx_model lms5xx;

/* The mode's frequency in Hz and step in degrees (the step as on the wire:
 * 1667 gives 0.1667, not 1/6). */
double lms5xx_mode_hz(const struct lms5xx_mode *m);
double lms5xx_mode_deg(const struct lms5xx_mode *m);
/* The field of view in degrees, -5 and 185. */
double lms5xx_fov_start_deg(void);
double lms5xx_fov_stop_deg(void);

/* A resolution in degrees as the wire carries it: round(deg × 10000), 0
 * when out of the 16-bit field.  A frequency in 1/100 Hz, 0 when it is
 * not a whole number of them (a 25.3 Hz asked for is a typo, not 25 Hz)
 * or out of the field. */
uint16_t lms5xx_step_of_deg(double resolution_deg);
uint16_t lms5xx_hz100_of_hz(double frequency_hz);

/* Beams of a scan line over the whole field of view at a step: 190° /
 * step + 1, rounded as the device counts (§4 item 3: 1141 at 1667). */
unsigned lms5xx_points(uint32_t step_1e4deg);
/* The shot rate f·360°/step in the telegram's unit of 100 Hz (§4 item 6:
 * 540 at 25 Hz and 0.1667°). */
uint32_t lms5xx_shot_rate_100hz(uint32_t freq_hz100, uint32_t step_1e4deg);

/* Whether the family knows the frequency (any of its modes has it), the
 * step (in known_steps), and whether it accepts the pair. */
int lms5xx_frequency_known(uint32_t freq_hz100);
int lms5xx_step_known(uint32_t step_1e4deg);
int lms5xx_mode_accepted(uint32_t freq_hz100, uint32_t step_1e4deg);
/* The same for a configuration or a scene in Hz and degrees: the frequency
 * exactly one of the device's, the resolution by its wire step, as the
 * device judges what the daemon sends. */
int lms5xx_config_accepted(double frequency_hz, double resolution_deg);

/* The mLMPsetscancfg status byte the device answers to a one-sector
 * request (cola-b.md §2.2): 0 accepted, 1 frequency, 2 resolution not at
 * this frequency, 3 both unknown, 4 sector outside the field of view. */
uint8_t lms5xx_scancfg_status(uint32_t freq_hz100, uint32_t step_1e4deg,
                              int32_t start_1e4deg, int32_t stop_1e4deg);

/* Whether a DeviceIdent name is one of the family's. */
int lms5xx_ident_matches(const char *ident);

/* The accepted pairs as text, "25 Hz: 0.1667 0.25 0.5 1°; 35 Hz: …", for
 * messages; truncated to cap.  Returns out. */
char *lms5xx_modes_text(char *out, size_t cap);

/* The FREchoFilter code that puts DIST<echo> into the telegram: the first
 * echo alone for 1, all echoes otherwise. */
uint8_t lms5xx_echo_filter_for(int echo);

#endif
