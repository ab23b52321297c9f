/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_inject.c — simulated spheres in real recordings (sim_inject.h).
 *
 * Exact ray casting against balls and y-axis cylinders in the scanner
 * frame, the recorded range as the background behind them, Gaussian noise
 * and the channel's quantisation.  Frames are rewritten through the
 * project's own decoder and encoder (proto/lmd.c), checked to reproduce
 * the recorded bytes before anything is changed.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cola.h"
#include "lms5xx.h"
#include "sim_inject.h"

/* docs/cola-b.md §3: values below 16 are codes (0 no echo, 1 dazzled). */
#define INJECT_MIN_VALID 16u
/* The spot is sampled by a centre ray and rings of 6 and 12: each ray
 * stands for 1/19 of the footprint's area, the rings at the radius that
 * halves the area of their annulus (sqrt(4/19), sqrt(13/19) of the spot's
 * half-width). */
#define INJECT_SPOT_RAYS 19
/* Lambertian brightness of a sample: a floor for grazing incidence plus the
 * cosine term, as the simulator weighs its echoes (sim_raycast.c); the
 * recorded background counts as seen head-on. */
#define INJECT_W_FLOOR 0.3
#define INJECT_W_COS   0.7

void sim_inject_init(struct sim_inject *inj, uint64_t seed)
{
	memset(inj, 0, sizeof *inj);
	inj->sigma_r_m = lms5xx.range_noise_m;
	scangen_rng_seed(&inj->rng, seed);
}

int sim_inject_add(struct sim_inject *inj, enum sim_inject_kind kind, double x_m, double y_m,
                   double z_m, double radius_m, double appear_s, double leave_s)
{
	if (inj->n >= SIM_INJECT_MAX_OBJECTS || !(radius_m > 0.0) || !isfinite(x_m) ||
	    !isfinite(y_m) || !isfinite(z_m) || !(leave_s > appear_s))
		return -1;
	if (kind != SIM_INJECT_SPHERE && kind != SIM_INJECT_POLE)
		return -1;
	struct sim_inject_object *o = &inj->obj[inj->n++];
	o->kind = kind;
	o->x_m = x_m;
	o->y_m = kind == SIM_INJECT_POLE ? 0.0 : y_m;
	o->z_m = z_m;
	o->radius_m = radius_m;
	o->appear_s = appear_s;
	o->leave_s = leave_s;
	return 0;
}

/* Nearest entry of the unit ray d (from the origin) into object o: range
 * and |cos| of the incidence, or 0 for a miss. */
static double hit_object(const struct sim_inject_object *o, const double d[3], double *cos_inc)
{
	double c[3] = {o->x_m, o->y_m, o->z_m};
	double R = o->radius_m;
	if (o->kind == SIM_INJECT_POLE) {
		/* a cylinder along y: intersect in the x-z projection */
		double L = hypot(d[0], d[2]);
		if (!(L > 0.0))
			return 0.0;
		double ux = d[0] / L, uz = d[2] / L;
		double b = ux * c[0] + uz * c[2];
		double q = c[0] * c[0] + c[2] * c[2] - R * R;
		double disc = b * b - q;
		if (q <= 0.0 || disc < 0.0 || b <= 0.0)
			return 0.0;
		double tp = b - sqrt(disc);
		double px = tp * ux - c[0], pz = tp * uz - c[2];
		*cos_inc = fabs(ux * px + uz * pz) / R;
		return tp / L;
	}
	double b = d[0] * c[0] + d[1] * c[1] + d[2] * c[2];
	double q = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - R * R;
	double disc = b * b - q;
	if (q <= 0.0 || disc < 0.0 || b <= 0.0)
		return 0.0;
	double t = b - sqrt(disc);
	double p[3] = {t * d[0] - c[0], t * d[1] - c[1], t * d[2] - c[2]};
	*cos_inc = fabs(d[0] * p[0] + d[1] * p[1] + d[2] * p[2]) / R;
	return t;
}

static int present(const struct sim_inject_object *o, double t_s)
{
	return t_s >= o->appear_s && t_s < o->leave_s;
}

/* Nearest object along d at t_s: range (0 for none) and its |cos|. */
static double nearest(const struct sim_inject *inj, double t_s, const double d[3], double *cos_inc)
{
	double best = 0.0;
	for (int i = 0; i < inj->n; i++) {
		if (!present(&inj->obj[i], t_s))
			continue;
		double ci = 1.0, t = hit_object(&inj->obj[i], d, &ci);
		if (t > 0.0 && (best == 0.0 || t < best)) {
			best = t;
			*cos_inc = ci;
		}
	}
	return best;
}

double sim_inject_true_range(const struct sim_inject *inj, double t_s, double theta_deg)
{
	double th = theta_deg * (M_PI / 180.0);
	double d[3] = {-cos(th), 0.0, -sin(th)}, ci;
	return nearest(inj, t_s, d, &ci);
}

/* Range of the first echo of the beam at angle th (rad) over a recorded
 * background bg_m (0: no return there), or 0 when the objects do not make
 * the first echo. */
static double echo_range(const struct sim_inject *inj, double t_s, double th, double bg_m)
{
	double d[3] = {-cos(th), 0.0, -sin(th)};
	if (!(inj->spot_mrad > 0.0)) {
		double ci, t = nearest(inj, t_s, d, &ci);
		return t > 0.0 && (bg_m <= 0.0 || t < bg_m) ? t : 0.0;
	}
	/* u: in-plane normal to the beam; v: the plane's normal (y) */
	double u[3] = {sin(th), 0.0, -cos(th)}, v[3] = {0.0, 1.0, 0.0};
	double half = 0.5 * inj->spot_mrad * 1e-3;
	double rng[INJECT_SPOT_RAYS], w[INJECT_SPOT_RAYS];
	int on_obj = 0, n = 0;
	for (int k = 0; k < INJECT_SPOT_RAYS; k++) {
		double a = 0.0, b = 0.0;
		if (k >= 1 && k <= 6) {
			double phi = (k - 1) * (M_PI / 3.0), rr = sqrt(4.0 / 19.0) * half;
			a = rr * cos(phi);
			b = rr * sin(phi);
		} else if (k > 6) {
			double phi = (k - 7) * (M_PI / 6.0), rr = sqrt(13.0 / 19.0) * half;
			a = rr * cos(phi);
			b = rr * sin(phi);
		}
		double ds[3];
		for (int j = 0; j < 3; j++)
			ds[j] = d[j] + a * u[j] + b * v[j];
		double len = sqrt(ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2]);
		for (int j = 0; j < 3; j++)
			ds[j] /= len;
		double ci = 1.0, t = nearest(inj, t_s, ds, &ci);
		if (t > 0.0 && (bg_m <= 0.0 || t < bg_m)) {
			rng[n] = t;
			w[n] = INJECT_W_FLOOR + INJECT_W_COS * ci;
			on_obj++;
			n++;
		} else if (bg_m > 0.0) {
			rng[n] = bg_m;
			w[n] = INJECT_W_FLOOR + INJECT_W_COS;
			n++;
		}
	}
	if (!on_obj)
		return 0.0;
	double first = rng[0];
	for (int i = 1; i < n; i++)
		first = fmin(first, rng[i]);
	double ws = 0.0, wr = 0.0;
	for (int i = 0; i < n; i++)
		if (rng[i] - first <= SIM_INJECT_MERGE_M) {
			ws += w[i];
			wr += w[i] * rng[i];
		}
	double r = wr / ws;
	/* the first echo is the recorded background itself: nothing to change */
	return bg_m > 0.0 && fabs(r - bg_m) < 1e-9 ? 0.0 : r;
}

int sim_inject_scan(struct sim_inject *inj, double t_s, struct lmd_scan *scan)
{
	/* Angular window of each present object (its silhouette plus the
	 * spot): beams outside every window cannot meet one. */
	double lo[SIM_INJECT_MAX_OBJECTS], hi[SIM_INJECT_MAX_OBJECTS];
	int nw = 0;
	for (int i = 0; i < inj->n; i++) {
		const struct sim_inject_object *o = &inj->obj[i];
		if (!present(o, t_s))
			continue;
		double d = hypot(o->x_m, o->z_m);
		double half = d > o->radius_m ? asin(o->radius_m / d) : M_PI;
		half += inj->spot_mrad * 1e-3 + 1e-3;
		/* telegram angle of the centre: (x, z) = (−cos θ, −sin θ)·d */
		double th = atan2(-o->z_m, -o->x_m);
		lo[nw] = th - half;
		hi[nw] = th + half;
		nw++;
	}
	if (!nw)
		return 0;
	int changed = 0;
	int nch = scan->n_ch16 < LMD_MAX_CH16 ? scan->n_ch16 : LMD_MAX_CH16;
	for (int ch = 0; ch < nch; ch++) {
		struct lmd_channel *c = &scan->ch16[ch];
		if (strcmp(c->content, "DIST1") != 0 || !(c->scale > 0.0f) || c->step_1e4deg == 0)
			continue;
		double k = c->scale / 1000.0, off = c->offset / 1000.0;
		int count = c->count < LMD_MAX_POINTS ? c->count : LMD_MAX_POINTS;
		double start = c->start_1e4deg * 1e-4 * (M_PI / 180.0);
		double step = c->step_1e4deg * 1e-4 * (M_PI / 180.0);
		/* beam index ranges of the windows (a telegram's angles may run
		 * past 180°: the window is tried a turn either way) */
		static uint8_t mark[LMD_MAX_POINTS];
		memset(mark, 0, (size_t)count);
		for (int i = 0; i < nw; i++)
			for (int turn = -1; turn <= 1; turn++) {
				double a = lo[i] + turn * 2.0 * M_PI, z = hi[i] + turn * 2.0 * M_PI;
				int b0 = (int)ceil((a - start) / step), b1 = (int)floor((z - start) / step);
				if (b0 < 0)
					b0 = 0;
				if (b1 > count - 1)
					b1 = count - 1;
				for (int b = b0; b <= b1; b++)
					mark[b] = 1;
			}
		for (int b = 0; b < count; b++) {
			if (!mark[b])
				continue;
			double th = ((double)c->start_1e4deg + (double)b * c->step_1e4deg) * 1e-4 * (M_PI / 180.0);
			double bg = c->data[b] >= INJECT_MIN_VALID ? c->data[b] * k + off : 0.0;
			double r = echo_range(inj, t_s, th, bg);
			if (!(r > 0.0))
				continue;
			r += inj->sigma_r_m * scangen_gauss(&inj->rng);
			double v = nearbyint((r - off) / k);
			if (v < INJECT_MIN_VALID)
				v = INJECT_MIN_VALID;
			if (v > 65535.0)
				v = 65535.0;
			c->data[b] = (uint16_t)v;
			changed++;
		}
	}
	return changed;
}

/* ---- streams ------------------------------------------------------------ */

struct frame {
	const uint8_t *payload;
	uint32_t len;
};

/* The next frame at *pos, checked; 1, 0 at the end, -1 on a bad frame. */
static int next_frame(const uint8_t *in, size_t in_len, size_t *pos, struct frame *f, char *err,
                      size_t err_cap)
{
	size_t p = *pos;
	if (p == in_len)
		return 0;
	if (in_len - p < COLA_OVERHEAD || memcmp(in + p, "\x02\x02\x02\x02", 4) != 0) {
		snprintf(err, err_cap, "byte %zu: no CoLa-B frame starts here", p);
		return -1;
	}
	uint32_t len = (uint32_t)in[p + 4] << 24 | (uint32_t)in[p + 5] << 16 |
	               (uint32_t)in[p + 6] << 8 | in[p + 7];
	if (len == 0 || len > COLA_MAX_PAYLOAD || in_len - p - COLA_OVERHEAD < len) {
		snprintf(err, err_cap, "byte %zu: frame length %u does not fit the file", p, len);
		return -1;
	}
	if (cola_checksum(in + p + COLA_HEADER_LEN, len) != in[p + COLA_HEADER_LEN + len]) {
		snprintf(err, err_cap, "byte %zu: bad frame checksum", p);
		return -1;
	}
	f->payload = in + p + COLA_HEADER_LEN;
	f->len = len;
	*pos = p + COLA_OVERHEAD + len;
	return 1;
}

static int is_scan(const struct frame *f)
{
	/* the name ends at a space: "sRA LMDscandatacfg" is not a scan */
	return f->len > 16 && f->payload[15] == ' ' &&
	       (!memcmp(f->payload, "sSN LMDscandata", 15) || !memcmp(f->payload, "sRA LMDscandata", 15));
}

int sim_inject_read_scans(const uint8_t *in, size_t in_len, struct lmd_scan *scans, int cap,
                          char *err, size_t err_cap)
{
	size_t pos = 0;
	struct frame f;
	int n = 0, rc;
	unsigned fno = 0;
	while ((rc = next_frame(in, in_len, &pos, &f, err, err_cap)) == 1) {
		if (is_scan(&f)) {
			const char *why = "";
			if (n >= cap) {
				snprintf(err, err_cap, "frame %u: more than %d scans", fno, cap);
				return -1;
			}
			if (lmd_decode(f.payload, f.len, &scans[n], &why) < 0) {
				snprintf(err, err_cap, "frame %u: %s", fno, why);
				return -1;
			}
			n++;
		}
		fno++;
	}
	return rc < 0 ? -1 : n;
}

static int put_frame(uint8_t *out, size_t out_cap, size_t *out_len, const uint8_t *payload,
                     size_t len)
{
	ssize_t k = cola_frame_encode(out + *out_len, out_cap - *out_len, payload, len);
	if (k < 0)
		return -1;
	*out_len += (size_t)k;
	return 0;
}

int sim_inject_stream(struct sim_inject *inj, const uint8_t *in, size_t in_len, int loops,
                      uint8_t *out, size_t out_cap, size_t *out_len,
                      struct sim_inject_stats *st, char *err, size_t err_cap)
{
	/* static: one scan and one payload are ~40 KiB, too much for a stack
	 * frame in a test; the tool is single-threaded. */
	static struct lmd_scan scan;
	static uint8_t payload[COLA_MAX_PAYLOAD];
	memset(st, 0, sizeof *st);
	*out_len = 0;
	if (loops < 1) {
		snprintf(err, err_cap, "loops must be >= 1");
		return -1;
	}
	/* first pass: count scans, their counter and tick span and the period */
	size_t pos = 0;
	struct frame f;
	int rc;
	uint32_t tick_first = 0, tick_last = 0, period_us = 0;
	while ((rc = next_frame(in, in_len, &pos, &f, err, err_cap)) == 1) {
		st->frames_in++;
		if (!is_scan(&f))
			continue;
		const char *why = "";
		if (lmd_decode(f.payload, f.len, &scan, &why) < 0) {
			snprintf(err, err_cap, "frame %u: %s", st->frames_in - 1, why);
			return -1;
		}
		if (st->scans_in == 0) {
			tick_first = scan.gen_tick_us;
			period_us = scan.scan_freq_hz100 ? (uint32_t)(1e8 / scan.scan_freq_hz100 + 0.5) : 40000;
		}
		tick_last = scan.gen_tick_us;
		st->scans_in++;
	}
	if (rc < 0)
		return -1;
	uint32_t span_us = tick_last - tick_first + period_us;
	for (int k = 0; k < loops; k++) {
		pos = 0;
		unsigned fno = 0, sno = 0;
		while (next_frame(in, in_len, &pos, &f, err, err_cap) == 1) {
			fno++;
			if (!is_scan(&f)) {
				if (k == 0) {
					if (put_frame(out, out_cap, out_len, f.payload, f.len) < 0)
						goto full;
					st->frames_out++;
				}
				continue;
			}
			const char *why = "";
			if (lmd_decode(f.payload, f.len, &scan, &why) < 0) {
				snprintf(err, err_cap, "frame %u: %s", fno - 1, why);
				return -1;
			}
			if (k == 0) {
				ssize_t m = lmd_encode(&scan, payload, sizeof payload);
				if (m != (ssize_t)f.len || memcmp(payload, f.payload, f.len) != 0) {
					snprintf(err, err_cap,
					         "frame %u: re-encoding does not reproduce the recorded bytes", fno - 1);
					return -1;
				}
			}
			scan.telegram_counter = (uint16_t)(scan.telegram_counter + k * st->scans_in);
			scan.scan_counter = (uint16_t)(scan.scan_counter + k * st->scans_in);
			scan.gen_tick_us += (uint32_t)k * span_us;
			scan.tx_tick_us += (uint32_t)k * span_us;
			double t_s = ((double)k * st->scans_in + sno) * period_us * 1e-6;
			st->beams_changed += (unsigned long)sim_inject_scan(inj, t_s, &scan);
			ssize_t m = lmd_encode(&scan, payload, sizeof payload);
			if (m < 0) {
				snprintf(err, err_cap, "frame %u: cannot encode the injected scan", fno - 1);
				return -1;
			}
			if (put_frame(out, out_cap, out_len, payload, (size_t)m) < 0)
				goto full;
			st->frames_out++;
			st->scans_out++;
			sno++;
		}
	}
	return 0;
full:
	snprintf(err, err_cap, "output buffer of %zu bytes is full", out_cap);
	return -1;
}
