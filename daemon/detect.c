/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * detect.c — sphere arcs in one LMDscandata scan line (detect.h).
 *
 * Beams -> scanner-frame points (docs/method.md §2) -> segments by adaptive
 * breakpoints -> size and occlusion gates -> Hyper fit -> beam-weighted
 * geometric fit (circlefit.c) -> acceptance.  A segment hidden on one side
 * by a nearer object is fitted from its visible beams and says so; one
 * hidden on both sides is not a candidate.  Across scans (detect_work)
 * the range noise σ_r is measured and used in every gate, and a
 * background range image tells an arc placed in front of the scene seen
 * before from one that stood there since the stream began (fg_frac; the
 * tracker decides what that means).  One pass over the beams, then
 * work only on the few short segments.  No allocation, no I/O.  Not here:
 * association over scans and fusion into fixes (track.c).
 *
 * A pole of radius ρ ≤ R cuts the scan plane in a circle exactly like a
 * sphere whose centre is sqrt(R² − ρ²) off the plane; one scan line cannot
 * tell them apart, so no radius floor is applied here.  A 0.05 m pole comes
 * out as a fix with S = 0.056 m, which the tracker reports as "poor: arc
 * too short" (S > s_max_good); the solver drops fixes that match no
 * surveyed sphere.
 */
#include <math.h>
#include <string.h>
#include "circlefit.h"
#include "detect.h"
#include "fixmodel.h"
#include "lms5xx.h"

/* Borges & Aldon 2004: the breakpoint threshold assumes the worst surface
 * the segmenter must keep whole is inclined λ to the beam; 10° is their
 * recommended value for indoor/outdoor clutter.  The fix model's, which
 * predicts where the segments end at a sphere's silhouettes (fixmodel.h),
 * as the σ_r allowed on top (points_and_segments). */
#define DETECT_BREAK_ANGLE_DEG FM_BREAK_ANGLE_DEG
/* docs/cola-b.md §3: DIST values 0 (no echo), 1 (dazzled) and 4..15 (reserved)
 * are codes, not ranges; valid distances start at 16. */
#define DETECT_MIN_VALID_RAW 16u
#define DETECT_MIN_VALID_M   0.016
/* Marker for a valid beam-direction table in struct detect_work. */
#define DETECT_CACHE_MAGIC 0x6c6d7364u /* "lmsd" */
/* A candidate whose algebraic radius exceeds this multiple of R is a line
 * piece (wall, ground); the geometric refinement is not worth running. */
#define DETECT_MAX_INIT_RADIUS_FACTOR 4.0
/* Accept r' up to R + radius_tol + this many standard errors of r' from
 * the fit: a plane through the diameter gives r' = R, and per-line noise
 * must not truncate its distribution (a truncated one biases the fused r'). */
#define DETECT_RADIUS_SIGMAS 4.0
/* Slack in beams over the count a circle of radius R + tol can span:
 * rounding at both ends and the mixed end pixels. */
#define DETECT_COUNT_SLACK 3
/* Slack on the chord: range noise on both end points (3σ each). */
#define DETECT_CHORD_SIGMAS 6.0
/* Before the iterative fit: a candidate whose algebraic circle already
 * leaves a χ² this many times the acceptance limit is not refined (a
 * piece of wall or clutter; the refinement lowers χ² by a few per cent on
 * an arc, never by this factor).  In a furnished room these are most of
 * the candidates, and the refinement most of the detector's time. */
#define DETECT_PREFIT_CHI2_FACTOR 4.0
/* DISTk channels exist for echoes 1..5 (docs/cola-b.md §3). */
#define DETECT_MAX_ECHO 5
/* Background range image.  A return nearer than the background by more
 * than DETECT_BG_SIGMAS σ_r plus one quantum is not the surface seen
 * before (a Gaussian range passes it by chance with probability 3e-5);
 * farther by as much in DETECT_BG_FAR_RUN updates of the beam in a row
 * (each beam is updated every DETECT_BG_STRIDE scans: 12 scans, 0.5 s at
 * 25 Hz), the beam now sees past what stood there and the farther range
 * becomes the background (several in a row: an edge pixel flickering
 * between two surfaces does not move it).  A nearer object becomes background only after
 * DETECT_BG_ABSORB_SCANS scans in a row (10 min at 25 Hz): a sphere stays
 * "placed" for as long as a calibration session keeps it in place.
 * Matching returns refine the background with weight DETECT_BG_GAIN.
 * A beam without a return in the first scan has no background: the scene
 * is beyond range there, and a return is in front of it. */
#define DETECT_BG_SIGMAS 4.0
#define DETECT_BG_STRIDE 4
#define DETECT_BG_FAR_RUN 3
#define DETECT_BG_ABSORB_SCANS 15000
#define DETECT_BG_GAIN 0.0625
/* Range noise from |r_t − r_t−1| of every beam with two returns: the
 * median of |N(0, 2σ²)| is 0.6745·√2·σ = 0.9539σ, and the median ignores
 * what moved (a few per cent of the beams in a room with people).  An
 * estimate every DETECT_NOISE_EVERY scans from at least
 * DETECT_NOISE_MIN_SAMPLES differences (a quarter of the beams each scan,
 * as the background: eight LMS511 scans give 2280); then
 * the histogram is halved, so the estimate follows the last ~100 scans. */
#define DETECT_NOISE_MEDIAN_FACTOR 0.9539
#define DETECT_NOISE_EVERY 32
#define DETECT_NOISE_MIN_SAMPLES 2000
/* Floor of the measured σ_r, in channel quanta: the data cannot show less
 * than the rounding noise of one reading, 1/sqrt(12) of a quantum
 * (noiseless synthetic scans would otherwise give 0). */
#define DETECT_NOISE_FLOOR_QUANTA 0.2887

void detect_params_default(struct detect_params *p)
{
	p->radius_m = FM_RADIUS_M;   /* the fix model's (fixmodel.h), as the plan's */
	p->sigma_r_m = lms5xx.range_noise_m;    /* the data sheet's, until measured */
	p->measure_noise = 1;
	p->echo = 1;
	p->min_range_m = 0.1;        /* nearer: the housing window and dust */
	p->max_range_m = lms5xx.max_range_m;    /* the working range */
	p->min_points = FM_MIN_POINTS;
	p->trim_end_beams = FM_TRIM_END_BEAMS;
	/* Per-line noise on r' is handled by DETECT_RADIUS_SIGMAS; this covers
	 * the device's systematic range error scaling the arc (±25 mm on the
	 * range is < 1 mm on r'), with margin. */
	p->radius_tol_m = 0.005;
	/* Normalised residual RMS sqrt(χ²/(n − 3)) <= 2.5: a true arc fails
	 * with probability exp(−6.25) ≈ 0.2 % at the fewest (5) points. */
	p->rms_factor = 2.5;
	p->break_angle_deg = DETECT_BREAK_ANGLE_DEG;
}

void detect_work_init(struct detect_work *w)
{
	w->cache_magic = 0;
}

/* A new stream or geometry: no background, no noise estimate. */
static void background_reset(struct detect_work *w)
{
	w->bg_scans = 0;
	w->noise_n = 0;
	w->noise_scans = 0;
	w->noise_sigma_m = 0.0;
	memset(w->noise_hist, 0, sizeof w->noise_hist);
}

void detect_beam_to_xz(double range_m, double theta_deg, double *x_m, double *z_m)
{
	double t = theta_deg * (M_PI / 180.0);
	*x_m = -range_m * cos(t);
	*z_m = -range_m * sin(t);
}

static const struct lmd_channel *find_dist_channel(const struct lmd_scan *s, int echo)
{
	if (echo < 1 || echo > DETECT_MAX_ECHO)
		return NULL;
	char name[6] = {'D', 'I', 'S', 'T', (char)('0' + echo), '\0'};
	int n = s->n_ch16 < LMD_MAX_CH16 ? s->n_ch16 : LMD_MAX_CH16;
	for (int i = 0; i < n; i++)
		if (!memcmp(s->ch16[i].content, name, 6))
			return &s->ch16[i];
	return NULL;
}

/* Rebuilds the beam table when the channel geometry changed. */
static void ensure_table(const struct detect_params *p, const struct lmd_channel *c,
                         unsigned count, struct detect_work *w)
{
	if (w->cache_magic == DETECT_CACHE_MAGIC && w->cache_start_1e4deg == c->start_1e4deg &&
	    w->cache_step_1e4deg == c->step_1e4deg && w->cache_count == count)
		return;
	for (unsigned i = 0; i < count; i++) {
		double theta_deg = ((double)c->start_1e4deg + (double)i * c->step_1e4deg) * 1e-4;
		detect_beam_to_xz(1.0, theta_deg, &w->dir_x[i], &w->dir_z[i]);
	}
	double dphi = c->step_1e4deg * 1e-4 * (M_PI / 180.0);
	double lambda = p->break_angle_deg * (M_PI / 180.0);
	/* λ must exceed Δφ; a nonsense setting degrades to "never break on
	 * distance" rather than a negative threshold. */
	w->break_ratio = lambda > dphi ? sin(dphi) / sin(lambda - dphi) : 1e9;
	w->step_rad = dphi;
	w->start_rad = c->start_1e4deg * 1e-4 * (M_PI / 180.0);
	w->cache_start_1e4deg = c->start_1e4deg;
	w->cache_step_1e4deg = c->step_1e4deg;
	w->cache_count = (uint16_t)count;
	w->cache_magic = DETECT_CACHE_MAGIC;
	background_reset(w);
}

/* Background tolerance: DETECT_BG_SIGMAS σ_r plus one channel quantum. */
static double bg_tolerance(double sigma_m, double quantum_m)
{
	return DETECT_BG_SIGMAS * sigma_m + quantum_m;
}

/* Share of the arc [a, b] nearer than the background by the tolerance. */
static double foreground_fraction(const struct detect_work *w, int a, int b, double tol)
{
	if (w->bg_scans == 0)
		return 0.0; /* the first scan: everything has stood since the start */
	int fg = 0;
	for (int i = a; i <= b; i++) {
		double bg = w->bg_m[w->beam[i]];
		/* no background (no return so far): the scene is far there */
		fg += !(bg > 0.0) || w->r_m[i] < bg - tol;
	}
	return (double)fg / (b - a + 1);
}

/* Folds this scan into the background image and the noise histogram. */
static void background_update(const struct lmd_channel *c, unsigned count, const float *range_m,
                              double tol, double quantum_m, struct detect_work *w)
{
	(void)quantum_m;
	if (w->bg_scans == 0) {
		for (unsigned i = 0; i < count; i++) {
			w->bg_m[i] = range_m[i];
			w->bg_near_run[i] = 0;
			w->bg_far_run[i] = 0;
		}
	}
	/* Each scan updates one beam in DETECT_BG_STRIDE (the phase turns
	 * every scan), so every beam is updated every DETECT_BG_STRIDE scans:
	 * a quarter of the work, and the runs below count updates. */
	unsigned phase = (unsigned)(w->bg_scans % DETECT_BG_STRIDE);
	unsigned next = (phase + 1) % DETECT_BG_STRIDE;
	for (unsigned i = next; i < count; i += DETECT_BG_STRIDE)
		w->prev_raw[i] = range_m[i] > 0.0f ? c->data[i] : 0; /* for the next scan's Δ */
	if (w->bg_scans == 0) {
		w->bg_scans++;
		return;
	}
	for (unsigned i = phase; i < count; i += DETECT_BG_STRIDE) {
		uint16_t v = c->data[i], pv = w->prev_raw[i];
		double r = range_m[i];
		if (r > 0.0 && pv >= DETECT_MIN_VALID_RAW) {
			unsigned d = v > pv ? v - pv : pv - v;
			if (d < DETECT_NOISE_BINS)
				w->noise_hist[d]++;
			w->noise_n++; /* larger steps count above every bin */
		}
		if (!(r > 0.0))
			continue;
		double bg = w->bg_m[i];
		/* No background yet counts as far: a return there is something
		 * new in front, absorbed like any other only after the long run. */
		if (!(bg > 0.0) || r < bg - tol) {
			w->bg_far_run[i] = 0;
			if (++w->bg_near_run[i] >= DETECT_BG_ABSORB_SCANS / DETECT_BG_STRIDE) {
				w->bg_m[i] = (float)r;
				w->bg_near_run[i] = 0;
			}
		} else if (r > bg + tol) {
			w->bg_near_run[i] = 0;
			if (++w->bg_far_run[i] >= DETECT_BG_FAR_RUN) {
				w->bg_m[i] = (float)r;
				w->bg_far_run[i] = 0;
			}
		} else {
			w->bg_near_run[i] = 0;
			w->bg_far_run[i] = 0;
			w->bg_m[i] = (float)(bg + DETECT_BG_GAIN * (r - bg));
		}
	}
	w->bg_scans++;
	if (++w->noise_scans < DETECT_NOISE_EVERY || w->noise_n < DETECT_NOISE_MIN_SAMPLES)
		return;
	/* median of |Δ| with the integer values spread over their bins */
	double half = 0.5 * w->noise_n, cum = 0.0, med = -1.0;
	for (int k = 0; k < DETECT_NOISE_BINS; k++) {
		double h = w->noise_hist[k];
		if (cum + h >= half && h > 0.0) {
			double lo = k == 0 ? 0.0 : k - 0.5, width = k == 0 ? 0.5 : 1.0;
			med = lo + (half - cum) / h * width;
			break;
		}
		cum += h;
	}
	if (med >= 0.0)
		w->noise_sigma_m = fmax(med / DETECT_NOISE_MEDIAN_FACTOR, DETECT_NOISE_FLOOR_QUANTA) * quantum_m;
	for (int k = 0; k < DETECT_NOISE_BINS; k++)
		w->noise_hist[k] /= 2;
	w->noise_n /= 2;
	w->noise_scans = 0;
}

/* Beams to points and segments in one pass.  Returns the point count. */
static int points_and_segments(const struct detect_params *p, double sigma_m,
                               const struct lmd_channel *c, unsigned count, struct detect_work *w,
                               int *n_seg, float *range_out)
{
	double k = (double)c->scale / 1000.0, off = (double)c->offset / 1000.0;
	double rmin = fmax(p->min_range_m, DETECT_MIN_VALID_M), rmax = p->max_range_m;
	double noise3 = FM_BREAK_NOISE_SIGMAS * sigma_m, ratio = w->break_ratio;
	int n = 0, ns = 0, prev_beam = -2;
	for (unsigned i = 0; i < count; i++) {
		uint16_t v = c->data[i];
		range_out[i] = 0.0f;
		if (v < DETECT_MIN_VALID_RAW)
			continue;
		double r = v * k + off;
		if (!(r >= rmin && r <= rmax)) /* also drops NaN from a NaN scale */
			continue;
		range_out[i] = (float)r;
		double x = r * w->dir_x[i], z = r * w->dir_z[i];
		int join = 0;
		if (prev_beam == (int)i - 1) {
			double dx = x - w->x_m[n - 1], dz = z - w->z_m[n - 1];
			double thr = w->r_m[n - 1] * ratio + noise3;
			join = dx * dx + dz * dz <= thr * thr;
		}
		if (join) {
			w->seg_len[ns - 1]++;
		} else {
			w->seg_start[ns] = n;
			w->seg_len[ns] = 1;
			ns++;
		}
		w->x_m[n] = x;
		w->z_m[n] = z;
		w->r_m[n] = r;
		w->theta_rad[n] = w->start_rad + i * w->step_rad;
		w->beam[n] = (int)i;
		prev_beam = (int)i;
		n++;
	}
	*n_seg = ns;
	return n;
}

/* How the segment [a, b] (point indices) ends on one side: 1 when the
 * adjacent beam returns from a nearer surface (the arc goes on behind an
 * occluding object), 0 otherwise (the neighbour is farther, has no return,
 * or the field ends: detect_scan tells the last apart).  A segment that is
 * nearer on neither side is seen past occluders on both: the far rim of an
 * arc, a piece of wall between two legs; it is not a candidate, nor is one
 * bounded by an occluder or the field's edge on both sides (detect_scan). */
static int occluded_before(const struct detect_work *w, int a)
{
	return a > 0 && w->beam[a - 1] == w->beam[a] - 1 && w->r_m[a - 1] < w->r_m[a];
}

static int occluded_after(const struct detect_work *w, int n, int b)
{
	return b + 1 < n && w->beam[b + 1] == w->beam[b] + 1 && w->r_m[b + 1] < w->r_m[b];
}

/* Size gates on the trimmed arc [a, b]: a circle of radius at most R + tol
 * at this range spans a bounded chord and number of beams. */
static int size_ok(const struct detect_params *p, double sigma_m, const struct detect_work *w,
                   int a, int b, int n_raw)
{
	double rmax = p->radius_m + p->radius_tol_m;
	double near = w->r_m[a];
	for (int i = a + 1; i <= b; i++)
		near = fmin(near, w->r_m[i]);
	/* The centre is at least r' beyond the nearest point; using the
	 * nearest range itself bounds the angular size from above. */
	double half = rmax < near ? asin(rmax / near) : M_PI / 2.0;
	double max_beams = 2.0 * half / w->step_rad + 1.0 + DETECT_COUNT_SLACK;
	if (n_raw > max_beams)
		return 0;
	double dx = w->x_m[b] - w->x_m[a], dz = w->z_m[b] - w->z_m[a];
	double chord_max = 2.0 * rmax + DETECT_CHORD_SIGMAS * sigma_m;
	return dx * dx + dz * dz <= chord_max * chord_max;
}

/* χ² of the circle c with cfit_beam's noise model (range noise along the
 * beam, its variance floor). */
static double prefit_chi2(const double *x, const double *z, int n, double sigma_m,
                          const struct cfit_circle *c)
{
	double inv_s2 = 1.0 / (sigma_m * sigma_m), chi2 = 0.0;
	for (int i = 0; i < n; i++) {
		double dx = x[i] - c->xc, dz = z[i] - c->yc;
		double d = hypot(dx, dz), rho = hypot(x[i], z[i]);
		if (!(d > 0.0) || !(rho > 0.0))
			return INFINITY;
		double cs = (x[i] * dx + z[i] * dz) / (rho * d); /* beam · normal */
		double e = d - c->r;
		chi2 += e * e * inv_s2 / (cs * cs + CFIT_FLOOR_FRAC * CFIT_FLOOR_FRAC);
	}
	return chi2;
}

/* Fits the trimmed arc [a, b].  Returns 0 and fills f when accepted. */
static int fit_arc(const struct detect_params *p, double sigma_m, const struct detect_work *w,
                   int a, int b, struct detect_fit *f)
{
	int n = b - a + 1;
	const double *x = &w->x_m[a], *z = &w->z_m[a];
	struct cfit_circle init;
	if (cfit_hyper(x, z, n, &init, NULL) < 0)
		return -1;
	if (init.r > DETECT_MAX_INIT_RADIUS_FACTOR * p->radius_m)
		return -1;
	double limit = p->rms_factor * p->rms_factor * (n - 3);
	if (prefit_chi2(x, z, n, sigma_m, &init) > DETECT_PREFIT_CHI2_FACTOR * limit)
		return -1;
	struct cfit_beam_fit bf;
	/* No bias correction: measured to make the per-line radius worse
	 * (circlefit.c); the fused fix is unbiased by other means (track.c). */
	if (cfit_beam(x, z, n, sigma_m, &init, 0, &bf, NULL) < 0)
		return -1;
	double sr = sqrt(fmax(bf.cov[2][2], 0.0));
	if (!(bf.c.r <= p->radius_m + p->radius_tol_m + DETECT_RADIUS_SIGMAS * sr))
		return -1;
	double range = hypot(bf.c.xc, bf.c.yc);
	double near = w->r_m[a];
	for (int i = a + 1; i <= b; i++)
		near = fmin(near, w->r_m[i]);
	/* Convex towards the scanner: the centre lies behind the surface. */
	if (!(range > near))
		return -1;
	double dof = n - 3;
	if (!(bf.chi2 <= p->rms_factor * p->rms_factor * dof))
		return -1;
	f->xc_m = bf.c.xc;
	f->zc_m = bf.c.yc;
	f->r_m = bf.c.r;
	f->rms_m = bf.rms;
	f->range_m = range;
	f->n_points = n;
	f->first_beam = w->beam[a];
	f->last_beam = w->beam[b];
	memcpy(f->cov, bf.cov, sizeof f->cov);
	return 0;
}

int detect_scan(const struct detect_params *p, const struct lmd_scan *scan,
                struct detect_work *w, struct detect_result *out)
{
	out->n_fits = 0;
	out->n_valid_points = 0;
	out->n_segments = 0;
	out->n_candidates = 0;
	out->n_rejected = 0;
	out->n_beams = 0;
	out->sigma_r_m = p->sigma_r_m;
	out->noise_measured = 0;
	const struct lmd_channel *c = find_dist_channel(scan, p->echo);
	if (!c || c->step_1e4deg == 0 || !(p->sigma_r_m > 0.0) || !(p->radius_m > 0.0) ||
	    !(c->scale > 0.0f) || !isfinite(c->scale) || !isfinite(c->offset))
		return 0;
	unsigned count = c->count < LMD_MAX_POINTS ? c->count : LMD_MAX_POINTS;
	ensure_table(p, c, count, w);
	double sigma = p->sigma_r_m;
	if (p->measure_noise && w->noise_sigma_m > 0.0) {
		sigma = w->noise_sigma_m;
		out->noise_measured = 1;
	}
	out->sigma_r_m = sigma;
	double quantum = (double)c->scale / 1000.0;
	double tol = bg_tolerance(sigma, quantum);

	int ns;
	int n = points_and_segments(p, sigma, c, count, w, &ns, out->range_m);
	out->n_beams = (int)count;
	out->start_1e4deg = c->start_1e4deg;
	out->step_1e4deg = c->step_1e4deg;
	out->n_valid_points = n;
	out->n_segments = ns;

	int trim = p->trim_end_beams > 0 ? p->trim_end_beams : 0;
	int need = p->min_points > CFIT_MIN_POINTS ? p->min_points : CFIT_MIN_POINTS;
	for (int s = 0; s < ns; s++) {
		int len = w->seg_len[s];
		if (len - 2 * trim < need)
			continue;
		int a0 = w->seg_start[s], b0 = a0 + len - 1;
		int occ_a = occluded_before(w, a0), occ_b = occluded_after(w, n, b0);
		int edge_a = w->beam[a0] == 0, edge_b = w->beam[b0] == (int)count - 1;
		/* no silhouette on either side: nothing says where it ends */
		if ((occ_a || edge_a) && (occ_b || edge_b))
			continue;
		/* Next to an occluder the end beam may mix the two surfaces
		 * over the spot: one more beam off that end.  At the field's
		 * edge the end beam is a whole one on the object: none. */
		int a = a0 + (edge_a ? 0 : trim + occ_a), b = b0 - (edge_b ? 0 : trim + occ_b);
		if (b - a + 1 < need || b - a + 1 > DETECT_MAX_ARC_BEAMS)
			continue;
		if (!size_ok(p, sigma, w, a, b, len))
			continue;
		out->n_candidates++;
		if (out->n_fits >= DETECT_MAX_FITS) {
			out->n_rejected++;
			continue;
		}
		struct detect_fit *f = &out->fit[out->n_fits];
		if (fit_arc(p, sigma, w, a, b, f) < 0) {
			out->n_rejected++;
			continue;
		}
		f->seg_first_beam = w->beam[a0];
		f->seg_last_beam = w->beam[b0];
		f->occl_first = occ_a;
		f->occl_last = occ_b;
		f->edge_first = edge_a;
		f->edge_last = edge_b;
		f->fg_frac = foreground_fraction(w, a, b, tol);
		out->n_fits++;
	}
	background_update(c, count, out->range_m, tol, quantum, w);
	return out->n_fits;
}
