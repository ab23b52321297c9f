/*
 * detect.c — sphere arcs in one LMDscandata scan line (detect.h).
 *
 * Beams -> scanner-frame points (METHOD.md §2) -> segments by adaptive
 * breakpoints -> size and occlusion gates -> Hyper fit -> beam-weighted
 * geometric fit (circlefit.c) -> acceptance.  One pass over the beams, then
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

/* Borges & Aldon 2004: the breakpoint threshold assumes the worst surface
 * the segmenter must keep whole is inclined λ to the beam; 10° is their
 * recommended value for indoor/outdoor clutter. */
#define DETECT_BREAK_ANGLE_DEG 10.0
/* COLA-B.md §3: DIST values 0 (no echo), 1 (dazzled) and 4..15 (reserved)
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
/* DISTk channels exist for echoes 1..5 (COLA-B.md §3). */
#define DETECT_MAX_ECHO 5

void detect_params_default(struct detect_params *p)
{
	p->radius_m = 0.075;         /* METHOD.md §1: standard target sphere */
	p->sigma_r_m = 0.007;        /* LMS511 HR data sheet, 1σ at 1–10 m */
	p->echo = 1;
	p->min_range_m = 0.1;        /* nearer: the housing window and dust */
	p->max_range_m = 80.0;       /* LMS511 working range */
	p->min_points = 5;
	p->trim_end_beams = 1;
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
}

/* Beams to points and segments in one pass.  Returns the point count. */
static int points_and_segments(const struct detect_params *p, const struct lmd_channel *c,
                               unsigned count, struct detect_work *w, int *n_seg,
                               float *range_out)
{
	double k = (double)c->scale / 1000.0, off = (double)c->offset / 1000.0;
	double rmin = fmax(p->min_range_m, DETECT_MIN_VALID_M), rmax = p->max_range_m;
	double noise3 = 3.0 * p->sigma_r_m, ratio = w->break_ratio;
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

/* An object in front: an adjacent valid beam outside the segment must be
 * farther than the segment's end next to it (a nearer neighbour means the
 * segment is seen past an occluding edge, or is the far rim of an arc). */
static int in_front(const struct detect_work *w, int n, int a, int b)
{
	if (a > 0 && w->beam[a - 1] == w->beam[a] - 1 && w->r_m[a - 1] < w->r_m[a])
		return 0;
	if (b + 1 < n && w->beam[b + 1] == w->beam[b] + 1 && w->r_m[b + 1] < w->r_m[b])
		return 0;
	return 1;
}

/* Size gates on the trimmed arc [a, b]: a circle of radius at most R + tol
 * at this range spans a bounded chord and number of beams. */
static int size_ok(const struct detect_params *p, const struct detect_work *w, int a, int b,
                   int n_raw)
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
	double chord_max = 2.0 * rmax + DETECT_CHORD_SIGMAS * p->sigma_r_m;
	return dx * dx + dz * dz <= chord_max * chord_max;
}

/* Fits the trimmed arc [a, b].  Returns 0 and fills f when accepted. */
static int fit_arc(const struct detect_params *p, const struct detect_work *w, int a, int b,
                   struct detect_fit *f)
{
	int n = b - a + 1;
	const double *x = &w->x_m[a], *z = &w->z_m[a];
	struct cfit_circle init;
	if (cfit_hyper(x, z, n, &init, NULL) < 0)
		return -1;
	if (init.r > DETECT_MAX_INIT_RADIUS_FACTOR * p->radius_m)
		return -1;
	struct cfit_beam_fit bf;
	/* No bias correction: measured to make the per-line radius worse
	 * (circlefit.c); the fused fix is unbiased by other means (track.c). */
	if (cfit_beam(x, z, n, p->sigma_r_m, &init, 0, &bf, NULL) < 0)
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
	const struct lmd_channel *c = find_dist_channel(scan, p->echo);
	if (!c || c->step_1e4deg == 0 || !(p->sigma_r_m > 0.0) || !(p->radius_m > 0.0))
		return 0;
	unsigned count = c->count < LMD_MAX_POINTS ? c->count : LMD_MAX_POINTS;
	ensure_table(p, c, count, w);

	int ns;
	int n = points_and_segments(p, c, count, w, &ns, out->range_m);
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
		int a = a0 + trim, b = b0 - trim;
		if (b - a + 1 > DETECT_MAX_ARC_BEAMS)
			continue;
		if (!size_ok(p, w, a, b, len) || !in_front(w, n, a0, b0))
			continue;
		out->n_candidates++;
		if (out->n_fits >= DETECT_MAX_FITS) {
			out->n_rejected++;
			continue;
		}
		if (fit_arc(p, w, a, b, &out->fit[out->n_fits]) < 0) {
			out->n_rejected++;
			continue;
		}
		out->n_fits++;
	}
	return out->n_fits;
}
