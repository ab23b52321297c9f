/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * track.c — per-scan circle fits -> sphere tracks -> fixes (track.h,
 * docs/method.md §4).
 *
 * Change detection (change_test, below): a locked track holds each scan
 * back from its fix for TRACK_HOLD_SCANS scans and tests it against the
 * fused profile; a move ends the fix with the scans before it ("moved").
 *
 * Association: each scan's fits join the nearest live track within
 * assoc_dist_m (greedy by distance, one fit per track per scan; distance
 * measured on the arc's apex range and the centre across the beam, see
 * assoc_dist2); the rest open new tracks.  Fusion: a median-anchored trimmed mean per axis
 * (x_c, z_c, r') over the track's ring of fits: median and MAD-scale of the
 * ring, inliers = fits within TRACK_TRIM_SIGMAS scales on all three axes,
 * the mean and spread of the inliers.  Per-line estimates have heavy tails
 * (docs/method.md §4: no finite moments), which the window removes; inside it
 * the mean is efficient.  Fits beyond the ring are judged against the last
 * window and pooled through running sums.  The per-line robust mean is
 * used for association, the lock pre-filter, the "unstable" grade and as
 * the fallback fix.
 *
 * The fused position itself is a fit to the per-beam mean ranges of the
 * track's scans.  With σ_r = 7 mm on a 0.07 m circle a single line is far
 * outside the small-noise regime: every per-line fitter (Hyper included)
 * comes out 1–3 mm too near with r' too small at 3–5 m (measured with
 * scangen, see bench_detect), and averaging per-line fits keeps that bias.
 * The scene is static, so beam k hits the same surface point every scan;
 * averaging its ranges first brings the noise to σ_r/sqrt(n), where the
 * fit's bias (∝ σ²) vanishes; its covariance, with the observed per-beam
 * range scatter as the noise, gives the reported sigmas (measured within
 * a few per cent of the actual error over seeds, bench_detect and
 * test_track).  The per-line robust mean is the fallback when the profile
 * cannot be used (geometry changed, too few beams); then sigma =
 * std/sqrt(n) of the per-line fits.
 * No allocation; time from the caller.  Not here: fitting (detect.c),
 * logging and beeping (the daemon).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>
#include "circlefit.h"
#include "fixmodel.h"
#include "track.h"

/* Trimming window in robust standard deviations; 3 keeps 99.73 % of a
 * Gaussian per axis. */
#define TRACK_TRIM_SIGMAS 3.0
/* Variance of a normal truncated at ±3σ is 0.97334 σ²: divide it out so the
 * sigmas from inliers estimate the untruncated spread. */
#define TRACK_TRIM_VAR_FACTOR 0.97334
/* MAD -> σ for a normal distribution. */
#define TRACK_MAD_TO_SIGMA 1.4826
/* Floor of the robust scale: noiseless (synthetic) fits would otherwise
 * give a zero window that rejects rounding noise.  1 µm is far below any
 * real per-scan spread (millimetres). */
#define TRACK_SCALE_FLOOR_M 1e-6
/* Unstable: per-scan scatter more than this times what the fit covariance
 * (σ_r) predicts. */
#define TRACK_UNSTABLE_RATIO 2.0
/* An update is worth sending when the position moved by at least half the
 * log's 0.1 mm print resolution, or a sigma shrank by 10 %. */
#define TRACK_UPDATE_MIN_MOVE_M 5e-5
#define TRACK_UPDATE_SIGMA_GAIN 0.9
/* Before a lock the estimate is re-evaluated on the cadence of the fix
 * model (fixmodel.h, fm_eval_due), which the plan's lock time follows. */
/* Profile beams: on the fitted arc in at least half the scans (a beam that
 * is mostly on the trimmed arc is on the sphere, not a mixed end pixel);
 * the fix model's, which predicts the profile (fixmodel.h). */
#define TRACK_PROFILE_MIN_ARC FM_PROFILE_MIN_ARC
/* Per-beam clipping: 5σ keeps all but 6e-7 of Gaussian ranges (no bias
 * worth the name) and drops a hand or a leg passing through the beam; the
 * constant term covers the 1 mm quantisation of a nearly noiseless beam. */
#define TRACK_PROFILE_CLIP_AFTER 10u
#define TRACK_PROFILE_CLIP_SIGMAS 5.0
#define TRACK_PROFILE_CLIP_M 0.002
/* Present without a fit: 80 % of the arc beams within 4σ of their means. */
#define TRACK_PROFILE_PRESENT_SIGMAS 4.0
#define TRACK_PROFILE_PRESENT_FRAC 0.8
/* Beams beyond the arc's extent kept in the profile (the mixed end pixels
 * and the noise in where a segment ends). */
#define TRACK_PROFILE_MARGIN 4
/* Median and MAD from at most this many ring samples (scattered, below):
 * they only place the trimming window, which is then applied to all. */
/* Joining by beams (profile_match, profiles_same, profile_extend): a
 * profile beam's mean from at least TRACK_MATCH_MIN_SCANS scans, its
 * spread at most TRACK_MATCH_MAX_SPREAD times that of a static surface. */
#define TRACK_MATCH_MIN_SCANS 3u
#define TRACK_MATCH_MAX_SPREAD 2.0
#define TRACK_ROBUST_SUBSAMPLE 128
#define TRACK_ROBUST_PRIME 7919

/*
 * Evidence before a lock (lock_evidence).  A repeatable centre is not
 * enough: a wall end, a bit of clutter or a table leg repeats as well as a
 * sphere.  Each test asks whether the fused data is a sphere's arc:
 *
 * duty — a sphere in free view is fitted in nearly every scan (the per-line
 * gates pass a true arc with probability >= 0.99, detect.c).  Clutter that
 * fits a circle now and then does not.  TRACK_MIN_DUTY 0.6 leaves room for
 * a sphere that a person walks past.
 *
 * edges — a circle of radius r' at range D is seen over 2·asin(r'/D): its
 * silhouette ends at the tangent beams.  A piece of a larger shape ends
 * where that shape ends, not at a tangent.  The arc's measured end on each
 * side is the outermost beam of the fused profile (on the fitted arc in at
 * least TRACK_PROFILE_MIN_ARC of the scans of the most frequent beam, as
 * the profile fit takes them) less the beams the detector trims there:
 * the segments' typical end.  Not their mean: with range noise above the
 * σ_r the segmenter measured on the scene (7 mm on a sphere in a 3.6 mm
 * room) a near sphere's 50–60 beams break somewhere in most scans, the
 * fit keeps one piece, and the mean end came out 6–9 beams inside the
 * tangent at 0.8 m while the profile's stayed within one (bench_rooms).
 * Where that end is expected follows from the fused circle and the beam
 * (edge_bounds): the first beam whose return is the sphere lies between
 * the tangent less the spot's in-plane half-width (a footprint that
 * reaches the sphere while its axis misses; TRACK_PIXEL_BEAMS for the end
 * pixel that mixes with a near background and joins or not) and the
 * tangent plus one beam of rounding plus the half-width plus the shrink of
 * the cut the footprint's far rays meet at S + w·D/2; each widened by
 * TRACK_EDGE_SIGMAS standard errors of the fused tangent.  At 5 mrad on
 * 0.1667° the half-width is 0.86 beam and the shrink 0.64 beam at
 * S = 45 mm, at any range (both scale with D).  A side hidden by a nearer
 * object, or cut by the field of view's edge (a known boundary like an
 * occluder's), must not end beyond the outer bound; the field's edge
 * then is the measured end.
 *
 * points — the beep policy: an arc shows at least TRACK_MIN_POINT_SHARE of
 * the beams a sphere spans at that range (after the trimmed end beams;
 * where the field's edge cuts it, of those inside the field), unless a
 * nearer object hides part of it.
 *
 * profile — the per-beam mean ranges lie on the fitted circle within their
 * noise: χ²/dof of the fused profile fit <= TRACK_PROFILE_CHI2_MAX, with
 * the per-beam noise of the mean raised by TRACK_PROFILE_SYS_M for what
 * stays after averaging (range error that depends on the incidence and
 * the surface, about 1 mm on a matte sphere).
 *
 * sagitta — the depth of the profile below its chord is the circle's for
 * that chord, within TRACK_SAGITTA_SIGMAS of its noise.
 *
 * radius — the per-scan r' scatters as the fit covariance predicts; a
 * swaying leg or a person does not: spread <= TRACK_RADIUS_SCATTER_RATIO
 * times the predicted σ.
 *
 * standing — an arc that was not in front of the background when it was
 * fitted (the background model of detect.c) has stood there since the
 * stream began: a sphere left in place across a restart, or a pole.  It
 * locks only after TRACK_STANDING_DWELL_FACTOR times the usual scans (the
 * duty and radius tests then judge twice the evidence: 2 s at 25 Hz), and
 * says so (fix.standing).
 */
#define TRACK_MIN_DUTY 0.6
#define TRACK_EDGE_SIGMAS 3.0
#define TRACK_PIXEL_BEAMS 1.0
/* detect.c's default trim_end_beams, one more beside an occluder */
#define TRACK_TRIM_BEAMS FM_TRIM_END_BEAMS
#define TRACK_MIN_POINT_SHARE 0.75
#define TRACK_PROFILE_CHI2_MAX 3.0
#define TRACK_PROFILE_SYS_M 0.001
#define TRACK_SAGITTA_SIGMAS 4.0
#define TRACK_RADIUS_SCATTER_RATIO 2.0
#define TRACK_FG_MIN_FRAC 0.5      /* a fit is in front when half its beams are */
#define TRACK_FG_MIN_SHARE 0.5     /* a track is placed when half its fits are */
#define TRACK_STANDING_DWELL_FACTOR 2
#define TRACK_SIDE_SHARE 0.5       /* a side is a silhouette / hidden in most fits */

/* The defaults that decide a fix are the fix model's (fixmodel.h), which
 * lmscal plan predicts with. */
void track_params_default(struct track_params *p)
{
	p->radius_m = FM_RADIUS_M;
	p->side = 1;
	p->lock_min_scans = FM_LOCK_MIN_SCANS;
	p->lock_sigma_m = FM_LOCK_SIGMA_M;
	p->assoc_dist_m = 0.03;     /* > 3× the per-line centre noise at 5 m */
	p->absent_s = 1.0;
	p->update_interval_s = 1.0;
	p->s_min_good_m = FM_S_MIN_GOOD_M;
	p->s_max_good_m = FM_S_MAX_GOOD_M;
	p->min_points_good = FM_MIN_POINTS_GOOD;
	p->s_max_lock_m = FM_S_MAX_LOCK_M;
	p->spot_mrad = FM_SPOT_MRAD;
}

void track_lock_model(const struct track_params *p, struct fm_params *m)
{
	m->radius_m = p->radius_m;
	m->lock_min_scans = p->lock_min_scans;
	m->lock_sigma_m = p->lock_sigma_m;
	m->s_max_lock_m = p->s_max_lock_m;
	m->s_min_good_m = p->s_min_good_m;
	m->s_max_good_m = p->s_max_good_m;
	m->min_points_good = p->min_points_good;
	m->spot_mrad = p->spot_mrad;
}

void track_init(struct tracker *t, const struct track_params *p, uint32_t first_id)
{
	/* Slots are cleared whole when they open (slot_open) and nothing
	 * reads an unused slot (t->used says which are), so only the flags
	 * are cleared: the ~190 KiB of slots stay untouched until needed. */
	t->p = *p;
	track_lock_model(p, &t->fm);
	t->next_id = first_id;
	for (int i = 0; i < TRACK_MAX_TRACKS; i++)
		t->used[i] = 0;
	t->n_fits_dropped = 0;
	t->n_events_deferred = 0;
	t->n_merged = 0;
	t->n_moved = 0;
	t->sigma_r_m = 0.0;
	memset(t->n_refused, 0, sizeof t->n_refused);
}

/* k-th smallest of a[0..n-1] (reorders a).  Hoare selection, O(n). */
static double select_kth(double *a, int n, int k)
{
	int lo = 0, hi = n - 1;
	while (lo < hi) {
		double pivot = a[lo + (hi - lo) / 2];
		int i = lo, j = hi;
		while (i <= j) {
			while (a[i] < pivot)
				i++;
			while (a[j] > pivot)
				j--;
			if (i <= j) {
				double tmp = a[i];
				a[i] = a[j];
				a[j] = tmp;
				i++;
				j--;
			}
		}
		if (k <= j)
			hi = j;
		else if (k >= i)
			lo = i;
		else
			break;
	}
	return a[k];
}

static double median_of(double *a, int n)
{
	if (n % 2)
		return select_kth(a, n, n / 2);
	double hi = select_kth(a, n, n / 2);
	double lo = a[0];
	for (int i = 1; i < n / 2; i++) /* after selection a[0..n/2-1] <= hi */
		lo = fmax(lo, a[i]);
	return 0.5 * (lo + hi);
}

static const float *ring_axis(const struct track_slot *s, int k)
{
	return k == 0 ? s->dx : k == 1 ? s->dz : s->dr;
}

static int within_window(const struct track_estimate *e, const double rel[3], const double med_rel[3])
{
	for (int k = 0; k < 3; k++)
		if (fabs(rel[k] - med_rel[k]) > TRACK_TRIM_SIGMAS * e->scale[k])
			return 0;
	return 1;
}

/* Recomputes s->est from the ring and the overflow sums. */
static void estimate(struct tracker *t, struct track_slot *s)
{
	struct track_estimate *e = &s->est;
	int n = (int)s->n_ring;
	double med_rel[3];
	/* Subsample j -> (j·P) mod n, P prime > TRACK_MAX_SAMPLES: distinct and
	 * scattered, so a periodic pattern in the fits cannot alias. */
	int ns = n < TRACK_ROBUST_SUBSAMPLE ? n : TRACK_ROBUST_SUBSAMPLE;
	for (int k = 0; k < 3; k++) {
		const float *v = ring_axis(s, k);
		for (int j = 0; j < ns; j++)
			t->scratch[j] = v[ns == n ? j : (int)(((long)j * TRACK_ROBUST_PRIME) % n)];
		med_rel[k] = median_of(t->scratch, ns);
		for (int j = 0; j < ns; j++)
			t->scratch[j] = fabs((double)v[ns == n ? j : (int)(((long)j * TRACK_ROBUST_PRIME) % n)] -
			                     med_rel[k]);
		double mad = median_of(t->scratch, ns);
		e->scale[k] = fmax(TRACK_MAD_TO_SIGMA * mad, TRACK_SCALE_FLOOR_M);
	}
	double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
	uint32_t n_in = 0;
	for (int i = 0; i < n; i++) {
		double rel[3] = {s->dx[i], s->dz[i], s->dr[i]};
		if (!within_window(e, rel, med_rel))
			continue;
		for (int k = 0; k < 3; k++) {
			sum[k] += rel[k];
			sq[k] += rel[k] * rel[k];
		}
		n_in++;
	}
	for (int k = 0; k < 3; k++) {
		sum[k] += s->over_sum[k];
		sq[k] += s->over_sq[k];
	}
	n_in += s->n_over;
	const double anchor[3] = {s->x0_m, s->z0_m, s->r0_m};
	for (int k = 0; k < 3; k++) {
		double m = n_in ? sum[k] / n_in : med_rel[k];
		double var = n_in > 1 ? (sq[k] - n_in * m * m) / (n_in - 1) : 0.0;
		e->mean[k] = anchor[k] + m;
		e->std[k] = sqrt(fmax(var, 0.0) / TRACK_TRIM_VAR_FACTOR);
		e->med[k] = anchor[k] + med_rel[k];
	}
	e->n_in = n_in;
	e->valid = n_in > 0;
	s->since_eval = 0;
	s->ref_x_m = e->mean[0];
	s->ref_z_m = e->mean[1];
	s->ref_r_m = e->mean[2];
}

/* Fits the per-beam mean ranges.  Returns 0 with (xc, zc, r') in out and
 * their standard errors in sig (from the per-beam range scatter).
 * Beams used: those on the fitted arc in at least TRACK_PROFILE_MIN_ARC of
 * the scans of the most frequent one; their mean is over every scan, on
 * the arc or not, so it is not selected by the noise. */
struct profile_stats {
	int    n;
	double chi2_dof;          /* with the mean-range noise plus TRACK_PROFILE_SYS_M */
	double sagitta_sigmas;
	/* In: sphere radius and spot half-width (rad; 0: not wanted).  Out:
	 * the RMS shift of (xc, zc, r') the footprint model predicts (fm_spot_spread). */
	double radius_m, spot_half_rad;
	double spot_dp[3];
	int    k_first, k_last;   /* outermost profile beams of the fit, before profile_extend */
	int    n_arc;             /* profile beams of the fit, before profile_extend */
};

/* The footprint (mixed-pixel) term of the sigmas is the fix model's
 * (fixmodel/spot.c, fm_spot_spread). */
/* Reuse the term while the fix moves less than this (it changes by a
 * fraction of itself per millimetre of geometry). */
#define TRACK_SPOT_REUSE_M 2e-4

/* Scanner-frame point and telegram angle (rad) of profile beam k at
 * mean range m. */
static void profile_point(const struct track_slot *s, int k, double m, double *x, double *z,
                          double *th_rad)
{
	double theta_deg = ((double)s->prof_start_1e4deg + (double)(s->prof_base + k) * s->prof_step_1e4deg) * 1e-4;
	detect_beam_to_xz(m, theta_deg, x, z);
	*th_rad = theta_deg * (M_PI / 180.0);
}

static int side_occluded(uint32_t n_occl, uint32_t n_all);

/*
 * Beside a nearer object the detector trims one beam more than at a
 * silhouette (the spot may mix the two surfaces there), and on a partly
 * hidden arc those beams are a large share of what is left: with 9 of
 * 12 visible beams behind a pole the centre's bound is 1.28 mm in z after
 * 22 s, with 11 of them 0.82 mm.  Such a beam is not at grazing incidence,
 * so once it is measured it is as good as any: it is taken when its mean
 * range lies on the circle fitted without it, within TRACK_EXTEND_SIGMAS
 * of its own noise and of the circle's extrapolation there (a mixed
 * reading is millimetres off), its spread is that of a static surface
 * and it was seen in most scans.  Outwards from the fitted arc by at most
 * TRACK_EXTEND_BEAMS, stopping at the first that fails.  Returns how many.
 */
#define TRACK_EXTEND_BEAMS 2
#define TRACK_EXTEND_SIGMAS 3.0
static int profile_extend(const struct track_slot *s, const struct cfit_beam_fit *bf, int kend,
                          int dir, double sd_pool, double cnt_mean)
{
	int added = 0;
	for (int step = 1; step <= TRACK_EXTEND_BEAMS; step++) {
		int k = kend + dir * step;
		if (k < 0 || k >= TRACK_PROFILE_BEAMS)
			break;
		uint32_t c = s->prof_cnt[k];
		if (c < 2 || c < TRACK_PROFILE_MIN_ARC * cnt_mean)
			break;
		double m = s->prof_sum[k] / c;
		double sd = sqrt(fmax(s->prof_sq[k] - c * m * m, 0.0) / (c - 1));
		if (sd > TRACK_MATCH_MAX_SPREAD * sd_pool)
			break;
		double x, zz, th;
		profile_point(s, k, 1.0, &x, &zz, &th); /* unit beam direction */
		double cx = bf->c.xc, cz = bf->c.yc, r = bf->c.r;
		double b = x * cx + zz * cz, q = b * b - (cx * cx + cz * cz) + r * r;
		if (!(q > 0.0) || !(b > 0.0))
			break;
		double sq = sqrt(q), pred = b - sq;
		/* ∂pred/∂(xc, zc, r) and the variance of the extrapolation */
		double g[3] = {x - (b * x - cx) / sq, zz - (b * zz - cz) / sq, -r / sq};
		double var = 0.0;
		for (int a = 0; a < 3; a++)
			for (int e = 0; e < 3; e++)
				var += g[a] * bf->cov[a][e] * g[e];
		var += sd * sd / c;
		if (fabs(m - pred) > TRACK_EXTEND_SIGMAS * sqrt(fmax(var, 0.0)))
			break;
		added++;
	}
	return added;
}

static int profile_fit(const struct track_slot *s, double out[3], double sig[3],
                       struct profile_stats *ps)
{
	if (!s->prof_ok)
		return -1;
	uint32_t max_arc = 0;
	for (int k = 0; k < TRACK_PROFILE_BEAMS; k++)
		if (s->prof_in_arc[k] > max_arc)
			max_arc = s->prof_in_arc[k];
	if (max_arc < 2)
		return -1;
	double x[TRACK_PROFILE_BEAMS], z[TRACK_PROFILE_BEAMS], th[TRACK_PROFILE_BEAMS];
	double var_sum = 0.0, cnt_sum = 0.0;
	int n = 0, kmin = -1, kmax = -1;
	for (int k = 0; k < TRACK_PROFILE_BEAMS; k++) {
		uint32_t c = s->prof_cnt[k];
		if (c < 2 || s->prof_in_arc[k] < TRACK_PROFILE_MIN_ARC * max_arc)
			continue;
		double m = s->prof_sum[k] / c;
		var_sum += fmax(s->prof_sq[k] - c * m * m, 0.0) / (c - 1);
		cnt_sum += c;
		profile_point(s, k, m, &x[n], &z[n], &th[n]);
		if (kmin < 0)
			kmin = k;
		kmax = k;
		n++;
	}
	if (n < CFIT_MIN_POINTS)
		return -1;
	/* Noise of a mean range: the pooled per-beam spread over sqrt(count).
	 * A floor keeps noiseless (synthetic) data from a zero σ. */
	double sigma_mean = sqrt(var_sum / n) / sqrt(cnt_sum / n);
	sigma_mean = fmax(sigma_mean, 1e-6);
	struct cfit_circle init;
	struct cfit_beam_fit bf;
	if (cfit_hyper(x, z, n, &init, NULL) < 0 ||
	    cfit_beam(x, z, n, sigma_mean, &init, 0, &bf, NULL) < 0)
		return -1;
	/* the beams the detector trimmed next to an occluder, when they agree */
	int lo_add = 0, hi_add = 0, n_arc = n;
	double sd_pool = sqrt(var_sum / n), cnt_mean = cnt_sum / n;
	if (side_occluded(s->n_occl_first, s->n_all))
		lo_add = profile_extend(s, &bf, kmin, -1, sd_pool, cnt_mean);
	if (side_occluded(s->n_occl_last, s->n_all))
		hi_add = profile_extend(s, &bf, kmax, +1, sd_pool, cnt_mean);
	if (lo_add + hi_add > 0) {
		double x2[TRACK_PROFILE_BEAMS], z2[TRACK_PROFILE_BEAMS], th2[TRACK_PROFILE_BEAMS];
		int n2 = 0;
		for (int k = kmin - lo_add; k < kmin; k++, n2++)
			profile_point(s, k, s->prof_sum[k] / s->prof_cnt[k], &x2[n2], &z2[n2], &th2[n2]);
		for (int i = 0; i < n; i++, n2++) {
			x2[n2] = x[i];
			z2[n2] = z[i];
			th2[n2] = th[i];
		}
		for (int k = kmax + 1; k <= kmax + hi_add; k++, n2++)
			profile_point(s, k, s->prof_sum[k] / s->prof_cnt[k], &x2[n2], &z2[n2], &th2[n2]);
		struct cfit_beam_fit bf2;
		if (cfit_beam(x2, z2, n2, sigma_mean, &bf.c, 0, &bf2, NULL) == 0) {
			bf = bf2;
			n = n2;
			memcpy(x, x2, n2 * sizeof x[0]);
			memcpy(z, z2, n2 * sizeof z[0]);
			memcpy(th, th2, n2 * sizeof th[0]);
		}
	}
	out[0] = bf.c.xc;
	out[1] = bf.c.yc;
	out[2] = bf.c.r;
	for (int k = 0; k < 3; k++)
		sig[k] = sqrt(fmax(bf.cov[k][k], 0.0));
	if (ps) {
		double se2 = sigma_mean * sigma_mean + TRACK_PROFILE_SYS_M * TRACK_PROFILE_SYS_M;
		ps->n = n;
		ps->k_first = kmin;
		ps->k_last = kmax;
		ps->n_arc = n_arc;
		ps->chi2_dof = n > 3 ? bf.chi2 * sigma_mean * sigma_mean / se2 / (n - 3) : 0.0;
		/* Depth below the chord of the end points, against the circle's
		 * sagitta r' − sqrt(r'² − c²/4) for that chord. */
		double cx = x[n - 1] - x[0], cz = z[n - 1] - z[0], c = hypot(cx, cz), depth = 0.0;
		if (c > 0.0) {
			for (int i = 1; i < n - 1; i++) {
				double d = fabs((x[i] - x[0]) * cz - (z[i] - z[0]) * cx) / c;
				depth = fmax(depth, d);
			}
		}
		double r = bf.c.r, h = 0.5 * c;
		double pred = h < r ? r - sqrt(r * r - h * h) : r;
		ps->sagitta_sigmas = fabs(depth - pred) / (2.0 * sqrt(se2));
		fm_spot_spread(x, z, th, n, out, ps->radius_m, ps->spot_half_rad,
		               s->prof_step_1e4deg * 1e-4 * (M_PI / 180.0), ps->spot_dp);
	}
	return 0;
}

/* Adds one range to profile beam k (rng 0: no return there); on_arc: the
 * beam is on the fitted arc this scan.  A range more than
 * TRACK_PROFILE_CLIP_SIGMAS from its beam's mean (once the beam has
 * TRACK_PROFILE_CLIP_AFTER ranges) is skipped: something passed through. */
static void profile_add_beam(struct track_slot *s, int k, double rng, int on_arc)
{
	if (on_arc)
		s->prof_in_arc[k]++;
	if (!(rng > 0.0))
		return;
	uint32_t c = s->prof_cnt[k];
	if (c >= TRACK_PROFILE_CLIP_AFTER) {
		/* |rng − m| > K·sd + c0, without the square root */
		double m = s->prof_sum[k] / c;
		double var = fmax(s->prof_sq[k] / c - m * m, 0.0);
		double e = fabs(rng - m) - TRACK_PROFILE_CLIP_M;
		if (e > 0.0 && e * e > TRACK_PROFILE_CLIP_SIGMAS * TRACK_PROFILE_CLIP_SIGMAS * var)
			return;
	}
	s->prof_sum[k] += rng;
	s->prof_sq[k] += rng * rng;
	s->prof_cnt[k]++;
}

/* Whether the scan's beams are the profile's (same telegram geometry). */
static int profile_geometry_same(const struct track_slot *s, const struct detect_result *r)
{
	return s->prof_ok && r->start_1e4deg == s->prof_start_1e4deg && r->step_1e4deg == s->prof_step_1e4deg;
}

/* Widens the fitted extent by the fit f (NULL: none) and gives the
 * profile beams a scan adds to: only those near where the arc has been
 * (the others never qualify), that exist in the telegram.  k1 < k0 when
 * there are none. */
static void profile_window(struct track_slot *s, const struct detect_result *r, const struct detect_fit *f,
                           int *k0, int *k1)
{
	if (f) {
		int lo = f->first_beam - s->prof_base, hi = f->last_beam - s->prof_base;
		if (lo < s->prof_lo)
			s->prof_lo = lo;
		if (hi > s->prof_hi)
			s->prof_hi = hi;
	}
	int a = s->prof_lo - TRACK_PROFILE_MARGIN, b = s->prof_hi + TRACK_PROFILE_MARGIN;
	if (a < 0)
		a = 0;
	if (b > TRACK_PROFILE_BEAMS - 1)
		b = TRACK_PROFILE_BEAMS - 1;
	if (a < -s->prof_base)
		a = -s->prof_base;
	if (b > r->n_beams - 1 - s->prof_base)
		b = r->n_beams - 1 - s->prof_base;
	*k0 = a;
	*k1 = b;
}

/* Adds the scan's ranges on the track's beams to the profile.  f is the
 * fit that joined the track this scan (its beams count as "on the arc"),
 * or NULL when the sphere is present without a fit. */
static void profile_add(struct track_slot *s, const struct detect_result *r, const struct detect_fit *f)
{
	if (!profile_geometry_same(s, r)) {
		s->prof_ok = 0; /* beams no longer see the same points */
		return;
	}
	int k0, k1;
	profile_window(s, r, f, &k0, &k1);
	for (int k = k0; k <= k1; k++) {
		int beam = s->prof_base + k;
		profile_add_beam(s, k, r->range_m[beam], f && beam >= f->first_beam && beam <= f->last_beam);
	}
}

static void profile_start(struct track_slot *s, const struct detect_result *r, const struct detect_fit *f)
{
	int n = f->last_beam - f->first_beam + 1;
	s->prof_ok = 1;
	s->prof_start_1e4deg = r->start_1e4deg;
	s->prof_step_1e4deg = r->step_1e4deg;
	s->prof_n_beams = r->n_beams;
	s->prof_base = f->first_beam - (TRACK_PROFILE_BEAMS - n) / 2;
	s->prof_lo = f->first_beam - s->prof_base;
	s->prof_hi = f->last_beam - s->prof_base;
}

/* The profile's beams that exist in the table: prof_lo..prof_hi clamped. */
static void profile_span(const struct track_slot *s, int *k0, int *k1)
{
	*k0 = s->prof_lo > 0 ? s->prof_lo : 0;
	*k1 = s->prof_hi < TRACK_PROFILE_BEAMS - 1 ? s->prof_hi : TRACK_PROFILE_BEAMS - 1;
}

/* The most arcs any beam of the profile took part in. */
static uint32_t profile_max_arc(const struct track_slot *s)
{
	uint32_t max_arc = 0;
	int k0, k1;
	profile_span(s, &k0, &k1);
	for (int k = k0; k <= k1; k++)
		if (s->prof_in_arc[k] > max_arc)
			max_arc = s->prof_in_arc[k];
	return max_arc;
}

/* A sphere can be in view while its fit fails (the per-line gates reject
 * a noisy arc now and then).  Leaving those scans out would select the
 * profile by the noise: measured, the mean ranges of a 6 m sphere came out
 * ±0.5 mm in the pattern of a tighter circle, 2.6 mm in z.  So a track
 * without a fit this scan still takes the scan when most of its arc beams
 * read what they usually read. */
static int profile_present(const struct track_slot *s, const struct detect_result *r)
{
	if (!s->prof_ok || r->start_1e4deg != s->prof_start_1e4deg ||
	    r->step_1e4deg != s->prof_step_1e4deg)
		return 0;
	uint32_t max_arc = profile_max_arc(s);
	int core = 0, ok = 0;
	int k0, k1;
	profile_span(s, &k0, &k1);
	for (int k = k0; k <= k1; k++) {
		uint32_t c = s->prof_cnt[k];
		if (c < TRACK_PROFILE_CLIP_AFTER || s->prof_in_arc[k] < TRACK_PROFILE_MIN_ARC * max_arc)
			continue;
		core++;
		int beam = s->prof_base + k;
		if (beam < 0 || beam >= r->n_beams)
			continue;
		double rng = r->range_m[beam];
		double m = s->prof_sum[k] / c;
		double sd = sqrt(fmax(s->prof_sq[k] / c - m * m, 0.0));
		if (rng > 0.0 && fabs(rng - m) <= TRACK_PROFILE_PRESENT_SIGMAS * sd + TRACK_PROFILE_CLIP_M)
			ok++;
	}
	return core >= CFIT_MIN_POINTS && ok >= TRACK_PROFILE_PRESENT_FRAC * core;
}

static int side_occluded(uint32_t n_occl, uint32_t n_all)
{
	return n_occl > TRACK_SIDE_SHARE * n_all;
}

static int track_is_occluded(const struct track_slot *s)
{
	return side_occluded(s->n_occl_first, s->n_all) || side_occluded(s->n_occl_last, s->n_all);
}

/* Part of the arc out of view: behind a nearer object or beyond the field. */
static int track_is_partial(const struct track_slot *s)
{
	return track_is_occluded(s) || side_occluded(s->n_fov_first, s->n_all) ||
	       side_occluded(s->n_fov_last, s->n_all);
}

/* The profile fit, when it exists and agrees with the per-line median to
 * within the association distance (otherwise something other than the
 * sphere is in the profile and the per-line robust mean is used).
 * Sigmas: the fit's covariance with the per-beam range scatter as noise.
 * The per-line scatter std/sqrt(n) would understate the error of the
 * fused value by 15–40 % here (the per-line fits are biased and trimmed;
 * measured over 100 seeds at 3 and 4.5 m, bench_detect), while the
 * covariance matches the observed error to within a few per cent. */
static int profile_usable(const struct tracker *t, const struct track_slot *s, double pos[3],
                          double sig[3])
{
	const struct track_estimate *e = &s->est;
	if (profile_fit(s, pos, sig, NULL) < 0)
		return 0;
	/* Compared in the association metric (apex range and the centre
	 * across the beam, assoc_dist2): the per-line centre and r' slide
	 * together along the beam.  On a partly hidden arc they slide along
	 * the normal of the visible piece, across the beam too, and their
	 * medians come out centimetres off (r' 23 mm low, the centre 28 mm
	 * across on a 12-beam half arc at 11 mm), and on one the field's edge
	 * cuts: there the apex range alone is compared. */
	double rm = hypot(e->med[0], e->med[1]);
	if (!(rm > 0.0))
		return 0;
	double ux = e->med[0] / rm, uz = e->med[1] / rm;
	double across = track_is_partial(s) ? 0.0 : (pos[0] - e->med[0]) * uz - (pos[1] - e->med[1]) * ux;
	double along = (hypot(pos[0], pos[1]) - pos[2]) - (rm - e->med[2]);
	return hypot(across, along) <= t->p.assoc_dist_m;
}

/* The fused position (profile fit when usable, else the per-line mean)
 * and its sigmas; 1 when it came from the profile. */
static int fused(const struct tracker *t, const struct track_slot *s, double pos[3], double sig[3])
{
	const struct track_estimate *e = &s->est;
	double n = e->n_in > 0 ? e->n_in : 1, sqn = sqrt(n);
	if (profile_usable(t, s, pos, sig))
		return 1;
	for (int k = 0; k < 3; k++) {
		pos[k] = e->mean[k];
		sig[k] = e->std[k] / sqn;
	}
	return 0;
}

static int track_is_standing(const struct track_slot *s)
{
	return !s->born_moved && s->n_all > 0 && s->n_fg < TRACK_FG_MIN_SHARE * s->n_all;
}

/* How far (beams) the segments' end may lie outside (*out_b) and inside
 * (*in_b) the tangent beam of the fused circle (xc, zc, r') = pos with
 * standard errors sig, at a beam pitch of pitch_rad (see "edges" at the
 * top of this file); *shrink_b: the beams inside the tangent whose
 * footprint's far rays miss the sphere (mixed pixels). */
static void edge_bounds(const struct track_params *p, const double pos[3], const double sig[3],
                        double pitch_rad, double *out_b, double *in_b, double *shrink_b)
{
	double D = hypot(pos[0], pos[1]), r = pos[2], R = p->radius_m;
	double Dp = D * pitch_rad;                 /* metres per beam at the sphere */
	double hw = 0.5e-3 * (p->spot_mrad > 0.0 ? p->spot_mrad : 0.0);
	double h_in = hw / pitch_rad;              /* the footprint's in-plane half-width */
	double S = r < R ? sqrt(R * R - r * r) : 0.0, dS = hw * D;
	/* the cuts the footprint's rays nearest and farthest from the centre meet */
	double r_big = S > dS ? sqrt(R * R - (S - dS) * (S - dS)) : R;
	double r_small = S + dS < R ? sqrt(R * R - (S + dS) * (S + dS)) : 0.0;
	/* standard error of the tangent: the centre across the beam and r' */
	double sa2 = D > 0.0 ? (pos[1] * pos[1] * sig[0] * sig[0] + pos[0] * pos[0] * sig[1] * sig[1]) / (D * D) : 0.0;
	double g = D > r ? D / sqrt(D * D - r * r) : 1.0;
	double st = Dp > 0.0 ? sqrt(sa2 + g * g * sig[2] * sig[2]) / Dp : 0.0;
	double slack = TRACK_EDGE_SIGMAS * st;
	*shrink_b = Dp > 0.0 ? fmax(r - r_small, 0.0) / Dp : 0.0;
	*out_b = h_in + (Dp > 0.0 ? fmax(r_big - r, 0.0) / Dp : 0.0) + TRACK_PIXEL_BEAMS + slack;
	*in_b = 1.0 + h_in + (Dp > 0.0 ? fmax(r - r_small, 0.0) / Dp : 0.0) + TRACK_PIXEL_BEAMS + slack;
}

/* Runs the lock tests (see the top of this file) in order of cost and
 * fills ev; returns the first that fails, TRACK_OK when all pass.
 * pos is the fused (xc, zc, r'), sig its standard errors. */
static enum track_refusal lock_evidence(const struct tracker *t, const struct track_slot *s,
                                        const double pos[3], const double sig[3], int from_profile,
                                        struct track_evidence *ev)
{
	memset(ev, 0, sizeof *ev);
	enum track_refusal why = TRACK_OK;
#define REFUSE(r) do { if (why == TRACK_OK) why = (r); } while (0)
	uint64_t span = s->last_scan - s->first_scan + 1;
	ev->duty = span ? (double)s->n_all / (double)span : 0.0;
	ev->fg_share = s->n_all ? (double)s->n_fg / s->n_all : 0.0;
	if (ev->duty < TRACK_MIN_DUTY)
		REFUSE(TRACK_REFUSE_DUTY);

	/* Fits that carry no beam geometry (a detect_result without its
	 * telegram's beams: n_beams 0) leave nothing to judge the arc's shape
	 * by; the daemon's results always carry it. */
	int geometry = s->prof_step_1e4deg != 0 && s->prof_ok;
	struct profile_stats ps;
	memset(&ps, 0, sizeof ps);
	double pp[3], psig[3];
	int have_ps = from_profile && profile_fit(s, pp, psig, &ps) == 0;
	/* tangent beams of the fused circle */
	double D = hypot(pos[0], pos[1]), r = pos[2];
	double step = s->prof_step_1e4deg ? s->prof_step_1e4deg : 1.0;
	double th_1e4 = atan2(-pos[1], -pos[0]) * (180.0 / M_PI) * 1e4;
	double bc = (th_1e4 - s->prof_start_1e4deg) / step;
	double ref = s->prof_base + 0.5 * TRACK_PROFILE_BEAMS, turn = 360.0 * 1e4 / step;
	while (bc < ref - 0.5 * turn)
		bc += turn;
	while (bc > ref + 0.5 * turn)
		bc -= turn;
	double half = r > 0.0 && r < D ? asin(r / D) * (180.0 / M_PI) * 1e4 / step : 0.0;
	double lo = bc - half, hi = bc + half;
	int occ_first = side_occluded(s->n_occl_first, s->n_all);
	int occ_last = side_occluded(s->n_occl_last, s->n_all);
	int fov_first = side_occluded(s->n_fov_first, s->n_all);
	int fov_last = side_occluded(s->n_fov_last, s->n_all);
	double shrink_b = 0.0;
	if (geometry && have_ps) {
		double out_b, in_b;
		edge_bounds(&t->p, pos, sig, step * 1e-4 * (M_PI / 180.0), &out_b, &in_b, &shrink_b);
		/* the segments' end: the profile's outermost arc beam less the trim */
		double e_first = fov_first ? 0.0 : s->prof_base + ps.k_first - TRACK_TRIM_BEAMS - occ_first;
		double e_last = fov_last ? s->prof_n_beams - 1.0 : s->prof_base + ps.k_last + TRACK_TRIM_BEAMS + occ_last;
		ev->edge_first_beams = e_first - lo;
		ev->edge_last_beams = e_last - hi;
		int edges_ok = ev->edge_first_beams >= -out_b && -ev->edge_last_beams >= -out_b;
		/* a silhouette: not inside by more than the footprint and rounding */
		if (!occ_first && !fov_first)
			edges_ok &= ev->edge_first_beams <= in_b;
		if (!occ_last && !fov_last)
			edges_ok &= -ev->edge_last_beams <= in_b;
		if (!edges_ok)
			REFUSE(TRACK_REFUSE_EDGES);
	}
	/* Visible beams after the trimmed ends against the span (beep
	 * policy), the span clipped at the field's edge where it cuts the arc.
	 * Visible: the beams of the fused profile, not the mean per-scan fit,
	 * which the segment breaks of a noisy near sphere shorten (see edges);
	 * the span less the mixed pixels at each silhouette (edge_bounds:
	 * 1.3 beams a side at S = 60 mm and 5 mrad). */
	double first_b = fov_first ? fmax(lo, 0.0) : lo;
	double last_b = fov_last ? fmin(hi, s->prof_n_beams - 1.0) : hi;
	double trimmed = last_b - first_b + 1.0 - (fov_first ? 0 : TRACK_TRIM_BEAMS + shrink_b) -
	                 (fov_last ? 0 : TRACK_TRIM_BEAMS + shrink_b);
	ev->points_ratio = trimmed > 0.0 && have_ps ? ps.n_arc / trimmed : 0.0;
	if (geometry && have_ps && !track_is_occluded(s) && ev->points_ratio < TRACK_MIN_POINT_SHARE)
		REFUSE(TRACK_REFUSE_POINTS);

	if (have_ps) {
		ev->chi2_dof = ps.chi2_dof;
		ev->sagitta_sigmas = ps.sagitta_sigmas;
		if (ps.chi2_dof > TRACK_PROFILE_CHI2_MAX)
			REFUSE(TRACK_REFUSE_PROFILE);
		if (ps.sagitta_sigmas > TRACK_SAGITTA_SIGMAS)
			REFUSE(TRACK_REFUSE_SAGITTA);
	} else if (geometry) {
		REFUSE(TRACK_REFUSE_PROFILE); /* no fused profile: nothing to judge */
	}
	double pred_r = s->n_all ? sqrt(s->sum_var_r / s->n_all) : 0.0;
	ev->radius_ratio = pred_r > 0.0 ? s->est.std[2] / pred_r : 0.0;
	if (ev->radius_ratio > TRACK_RADIUS_SCATTER_RATIO)
		REFUSE(TRACK_REFUSE_RADIUS);
	if (track_is_standing(s) &&
	    span < (uint64_t)TRACK_STANDING_DWELL_FACTOR * (uint64_t)(t->p.lock_min_scans > 0 ? t->p.lock_min_scans : 1))
		REFUSE(TRACK_REFUSE_DWELL);
#undef REFUSE
	ev->refused_by = why;
	return why;
}

static void make_fix(const struct tracker *t, struct track_slot *s, struct track_fix *f)
{
	const struct track_params *p = &t->p;
	const struct track_estimate *e = &s->est;
	double pos[3], sig[3];
	int from_profile = fused(t, s, pos, sig);
	struct track_evidence evd;
	lock_evidence(t, s, pos, sig, from_profile, &evd);
	double R = p->radius_m, r = pos[2];
	/* the mixed-pixel term (profile_stats), in quadrature */
	if (from_profile && p->spot_mrad > 0.0) {
		int fresh = s->spot_valid;
		for (int k = 0; k < 3 && fresh; k++)
			fresh = fabs(pos[k] - s->spot_at[k]) <= TRACK_SPOT_REUSE_M;
		if (!fresh) {
			struct profile_stats ps;
			memset(&ps, 0, sizeof ps);
			ps.radius_m = R;
			ps.spot_half_rad = 0.5e-3 * p->spot_mrad;
			double pp[3], psig[3];
			s->spot_valid = profile_fit(s, pp, psig, &ps) == 0;
			memcpy(s->spot_at, pos, sizeof s->spot_at);
			memcpy(s->spot_dp, ps.spot_dp, sizeof s->spot_dp);
		}
		if (s->spot_valid)
			for (int k = 0; k < 3; k++)
				sig[k] = hypot(sig[k], s->spot_dp[k]);
	}
	/* the circle the change test takes its range gradients at */
	s->chg_ref_ok = from_profile;
	memcpy(s->chg_ref, pos, sizeof s->chg_ref);
	double S = fm_s_of_r(R, r);
	double sy = fm_sigma_y(R, r, sig[2]);

	memset(f, 0, sizeof *f);
	f->id = s->id;
	f->x_m = pos[0];
	f->y_m = (p->side < 0 ? -1.0 : 1.0) * S;
	f->z_m = pos[1];
	f->r_m = r;
	f->s_m = S;
	f->sigma_x_m = sig[0];
	f->sigma_y_m = sy;
	f->sigma_z_m = sig[1];
	f->scans = e->n_in;
	f->points_mean = s->n_all ? s->sum_points / s->n_all : 0.0;
	f->rms_m = s->n_all ? s->sum_rms / s->n_all : 0.0;
	f->first_scan = s->first_scan;
	f->last_scan = s->last_scan;
	f->occluded = track_is_occluded(s);
	f->standing = s->locked ? s->standing_at_lock : track_is_standing(s);
	f->sigma_range_m = t->sigma_r_m;
	f->evidence = evd;

	double pred_x = s->n_all ? sqrt(s->sum_var_x / s->n_all) : 0.0;
	double pred_z = s->n_all ? sqrt(s->sum_var_z / s->n_all) : 0.0;
	enum fm_grade g = fm_grade(&t->fm, S, f->points_mean);
	if (g != FM_GOOD)
		f->quality = (enum track_quality)g;
	else if (e->std[0] > TRACK_UNSTABLE_RATIO * pred_x || e->std[1] > TRACK_UNSTABLE_RATIO * pred_z)
		f->quality = TRACK_POOR_UNSTABLE;
	else
		f->quality = TRACK_GOOD;
}

/* What a fit gives its track (slot_add), kept in the form a held scan
 * stores it. */
static void held_from_fit(const struct track_slot *s, const struct detect_fit *f, struct track_held *h)
{
	h->has_fit = 1;
	h->rel[0] = f->xc_m - s->x0_m;
	h->rel[1] = f->zc_m - s->z0_m;
	h->rel[2] = f->r_m - s->r0_m;
	h->n_points = (int16_t)f->n_points;
	h->rms_m = (float)f->rms_m;
	h->var[0] = (float)f->cov[0][0];
	h->var[1] = (float)f->cov[1][1];
	h->var[2] = (float)f->cov[2][2];
	h->fg_frac = (float)f->fg_frac;
	h->occl_first = f->occl_first != 0;
	h->occl_last = f->occl_last != 0;
	h->fov_first = f->edge_first != 0;
	h->fov_last = f->edge_last != 0;
	h->arc_lo = (int16_t)(f->first_beam - s->prof_base);
	h->arc_hi = (int16_t)(f->last_beam - s->prof_base);
}

/* Fuses one fit into the track: the ring (or the running sums beyond
 * it) and the evidence counters. */
static void fuse_fit(struct tracker *t, struct track_slot *s, const struct track_held *h)
{
	const double *rel = h->rel;
	if (s->n_ring < TRACK_MAX_SAMPLES) {
		s->dx[s->n_ring] = (float)rel[0];
		s->dz[s->n_ring] = (float)rel[1];
		s->dr[s->n_ring] = (float)rel[2];
		s->n_ring++;
	} else {
		if (!s->est.valid)
			estimate(t, s);
		double med_rel[3] = {s->est.med[0] - s->x0_m, s->est.med[1] - s->z0_m,
		                     s->est.med[2] - s->r0_m};
		if (within_window(&s->est, rel, med_rel)) {
			for (int k = 0; k < 3; k++) {
				s->over_sum[k] += rel[k];
				s->over_sq[k] += rel[k] * rel[k];
			}
			s->n_over++;
		}
	}
	s->n_all++;
	s->sum_points += h->n_points;
	s->sum_rms += h->rms_m;
	s->sum_var_x += h->var[0];
	s->sum_var_z += h->var[1];
	s->sum_var_r += h->var[2];
	s->n_fg += h->fg_frac >= TRACK_FG_MIN_FRAC;
	s->n_occl += h->occl_first || h->occl_last;
	s->n_occl_first += h->occl_first;
	s->n_occl_last += h->occl_last;
	s->n_fov_first += h->fov_first;
	s->n_fov_last += h->fov_last;
	s->since_eval++;
}

/* Fuses the oldest held scan into the track. */
static void hold_commit_oldest(struct tracker *t, struct track_slot *s)
{
	const struct track_held *h = &s->hold[s->hold_tail];
	const float *rng = &s->hold_rng[h->pos % TRACK_HOLD_FLOATS];
	for (int j = 0; j < h->n; j++) {
		int k = h->k0 + j;
		profile_add_beam(s, k, rng[j], h->has_fit && k >= h->arc_lo && k <= h->arc_hi);
	}
	if (h->has_fit)
		fuse_fit(t, s, h);
	s->last_scan = h->scan_no;
	s->hold_tail = (s->hold_tail + 1) % TRACK_HOLD_SCANS;
	if (--s->n_hold == 0)
		s->hold_wr = 0;
}

/* Forgets the held scans from scan_no on (they came after a move). */
static void hold_drop_from(struct track_slot *s, uint64_t scan_no)
{
	while (s->n_hold > 0) {
		const struct track_held *h = &s->hold[(s->hold_tail + s->n_hold - 1) % TRACK_HOLD_SCANS];
		if (h->scan_no < scan_no)
			break;
		s->n_hold--;
		s->hold_wr = h->pos;
	}
	if (s->n_hold == 0)
		s->hold_wr = 0;
}

/* The held scans before the current run of inconsistent ones go into the
 * fix, those of the run are dropped: what a fix ends with. */
static void hold_settle(struct tracker *t, struct track_slot *s)
{
	if (s->chg_alarm)
		hold_drop_from(s, s->chg_from_scan);
	else if (s->chg_run > 0)
		hold_drop_from(s, s->chg_run_scan);
	while (s->n_hold > 0)
		hold_commit_oldest(t, s);
}

/* Room for n ranges that do not wrap around hold_rng: *pos, or -1. */
static int hold_alloc(struct track_slot *s, int n, uint64_t *pos)
{
	uint64_t wr = s->hold_wr;
	if (wr % TRACK_HOLD_FLOATS + (uint64_t)n > TRACK_HOLD_FLOATS)
		wr += TRACK_HOLD_FLOATS - wr % TRACK_HOLD_FLOATS;
	uint64_t tail = s->n_hold ? s->hold[s->hold_tail].pos : wr;
	if (wr + (uint64_t)n - tail > TRACK_HOLD_FLOATS)
		return -1;
	*pos = wr;
	s->hold_wr = wr + (uint64_t)n;
	return 0;
}

/* Holds back a locked track's scan (f its fit, NULL when present without
 * one): the oldest held scan is fused when there is no room. */
static void hold_push(struct tracker *t, struct track_slot *s, uint64_t scan_no,
                      const struct detect_result *r, const struct detect_fit *f)
{
	int k0, k1;
	profile_window(s, r, f, &k0, &k1);
	int n = k1 >= k0 ? k1 - k0 + 1 : 0;
	uint64_t pos = 0;
	while (s->n_hold == TRACK_HOLD_SCANS || hold_alloc(s, n, &pos) < 0)
		hold_commit_oldest(t, s);
	struct track_held *h = &s->hold[(s->hold_tail + s->n_hold) % TRACK_HOLD_SCANS];
	memset(h, 0, sizeof *h);
	if (f)
		held_from_fit(s, f, h);
	h->scan_no = scan_no;
	h->pos = pos;
	h->k0 = (int16_t)k0;
	h->n = (int16_t)n;
	float *dst = &s->hold_rng[pos % TRACK_HOLD_FLOATS];
	for (int j = 0; j < n; j++)
		dst[j] = r->range_m[s->prof_base + k0 + j];
	s->n_hold++;
}

/* A scan of the track: f the fit that joined it, or NULL when the sphere
 * is present without a fit (profile_present).  Every fit's ranges go into
 * the profile: choosing scans by how their own fit came out would select
 * on the noise and bias the mean ranges (measured: +0.5 mm in z at 4.5 m
 * with a 3-scale window).  A locked track holds the scan back
 * (hold_push); a change of the telegram geometry ends the profile. */
static void slot_add(struct tracker *t, struct track_slot *s, uint64_t scan_no, double now_s,
                     const struct detect_result *r, const struct detect_fit *f)
{
	s->last_seen_s = now_s;
	s->seen_scan = scan_no;
	if (s->chg_alarm)
		return; /* moved: ends as soon as its FINAL finds room */
	if (s->locked && profile_geometry_same(s, r)) {
		hold_push(t, s, scan_no, r, f);
		return;
	}
	while (s->n_hold > 0)
		hold_commit_oldest(t, s);
	profile_add(s, r, f);
	if (f) {
		struct track_held h;
		held_from_fit(s, f, &h);
		fuse_fit(t, s, &h);
	}
	s->last_scan = scan_no;
}

static struct track_slot *slot_open(struct tracker *t, uint64_t scan_no, double now_s,
                                    const struct detect_result *r, const struct detect_fit *f)
{
	struct track_slot *s = NULL;
	for (int i = 0; i < TRACK_MAX_TRACKS && !s; i++)
		if (!t->used[i])
			s = &t->slot[i];
	if (!s) {
		/* Full: give the newcomer the slot of the unlocked track with the
		 * least evidence (fewest fits, then longest unseen) among those
		 * not seen in this scan.  In a room with people walking, short
		 * tracks of legs come and go every scan; a sphere a leg hides for
		 * a few scans must not lose its track to them (measured in the
		 * clutter scene: it did with "longest unseen" alone).  Locked
		 * tracks are never dropped. */
		for (int i = 0; i < TRACK_MAX_TRACKS; i++) {
			struct track_slot *c = &t->slot[i];
			if (c->locked || c->seen_scan == scan_no)
				continue;
			if (!s || c->n_all < s->n_all ||
			    (c->n_all == s->n_all && c->last_seen_s < s->last_seen_s))
				s = c;
		}
		if (!s) {
			t->n_fits_dropped++;
			return NULL;
		}
	}
	memset(s, 0, offsetof(struct track_slot, win));
	t->used[s - t->slot] = 1;
	s->id = t->next_id++;
	s->x0_m = f->xc_m;
	s->z0_m = f->zc_m;
	s->r0_m = f->r_m;
	s->ref_x_m = f->xc_m;
	s->ref_z_m = f->zc_m;
	s->ref_r_m = f->r_m;
	s->first_scan = scan_no;
	profile_start(s, r, f);
	slot_add(t, s, scan_no, now_s, r, f);
	return s;
}

/* Lock: the fix model's criterion (fixmodel.h: enough fits, the per-line
 * scatter as a cheap pre-filter that runs every scan, the profile fit's
 * standard error, which decides since its sigmas are the reported ones),
 * then every test of lock_evidence passed. */
static int lockable(struct tracker *t, const struct track_slot *s)
{
	const struct track_estimate *e = &s->est;
	if (!e->valid || fm_lock_scatter(&t->fm, (int)e->n_in, e->std[0], e->std[1]) != FM_LOCK_OK)
		return 0;
	double pos[3], sig[3];
	int from_profile = fused(t, s, pos, sig);
	if (fm_lock_fused(&t->fm, pos[2], sig[0], sig[1]) != FM_LOCK_OK)
		return 0;
	struct track_evidence ev;
	enum track_refusal why = lock_evidence(t, s, pos, sig, from_profile, &ev);
	if (why != TRACK_OK) {
		t->n_refused[why]++;
		return 0;
	}
	return 1;
}

static int changed(const struct track_fix *a, const struct track_fix *b)
{
	if (fabs(a->x_m - b->x_m) >= TRACK_UPDATE_MIN_MOVE_M ||
	    fabs(a->y_m - b->y_m) >= TRACK_UPDATE_MIN_MOVE_M ||
	    fabs(a->z_m - b->z_m) >= TRACK_UPDATE_MIN_MOVE_M)
		return 1;
	return a->sigma_x_m < TRACK_UPDATE_SIGMA_GAIN * b->sigma_x_m ||
	       a->sigma_y_m < TRACK_UPDATE_SIGMA_GAIN * b->sigma_y_m ||
	       a->sigma_z_m < TRACK_UPDATE_SIGMA_GAIN * b->sigma_z_m ||
	       a->quality != b->quality;
}

static void emit(struct track_event *ev, int *n, enum track_event_kind kind, enum track_end end,
                 const struct track_fix *f)
{
	ev[*n].kind = kind;
	ev[*n].end = end;
	ev[*n].fix = *f;
	(*n)++;
}

/*
 * Distance of a fit from a track.  Per line, the centre and r' are strongly
 * correlated along the beam (a smaller circle a little nearer fits almost
 * as well), with errors of 1–3 cm at 5 m, while the point of the arc
 * nearest the scanner (range |c| − r') and the centre's position across the
 * beam are good to a few mm.  Those two make the metric, so one sphere
 * does not split into two tracks; a sphere moved by more than assoc_dist_m
 * still becomes a new one.
 */
static double assoc_dist2(const struct track_slot *s, const struct detect_fit *f)
{
	double rt = hypot(s->ref_x_m, s->ref_z_m);
	if (!(rt > 0.0))
		return INFINITY;
	double ux = s->ref_x_m / rt, uz = s->ref_z_m / rt;
	double dx = f->xc_m - s->ref_x_m, dz = f->zc_m - s->ref_z_m;
	double across = dx * uz - dz * ux;
	double along = (hypot(f->xc_m, f->zc_m) - f->r_m) - (rt - s->ref_r_m);
	return across * across + along * along;
}

/*
 * A fit far from every track's centre may still be the same arc: a
 * partly hidden sphere shows a piece of its circle whose per-line centre
 * and r' slide along one direction by centimetres (measured: 9 beams at
 * 3.9 mm, 12 at 11 mm), and those fits opened new tracks that split the
 * sphere's duty between them.  The beams say more than the centre: a fit
 * whose beams lie on a track's profile and read what they usually read
 * (within TRACK_PROFILE_PRESENT_SIGMAS, as profile_present) is that
 * object.  Returns the number of agreeing beams, 0 for no match: at least
 * TRACK_PROFILE_PRESENT_FRAC of the fit's beams that are core beams of the
 * profile must agree, and at least CFIT_MIN_POINTS.
 */
static int profile_match(const struct track_slot *s, const struct detect_result *r,
                         const struct detect_fit *f)
{
	if (!s->prof_ok || r->start_1e4deg != s->prof_start_1e4deg ||
	    r->step_1e4deg != s->prof_step_1e4deg)
		return 0;
	uint32_t max_arc = 0;
	for (int k = s->prof_lo; k <= s->prof_hi; k++)
		if (k >= 0 && k < TRACK_PROFILE_BEAMS && s->prof_in_arc[k] > max_arc)
			max_arc = s->prof_in_arc[k];
	if (max_arc < TRACK_MATCH_MIN_SCANS)
		return 0;
	int n = 0, ok = 0;
	for (int beam = f->first_beam; beam <= f->last_beam; beam++) {
		int k = beam - s->prof_base;
		if (k < 0 || k >= TRACK_PROFILE_BEAMS || beam >= r->n_beams)
			continue;
		uint32_t c = s->prof_cnt[k];
		if (c < TRACK_MATCH_MIN_SCANS || s->prof_in_arc[k] < TRACK_PROFILE_MIN_ARC * max_arc)
			continue;
		n++;
		double rng = r->range_m[beam];
		double m = s->prof_sum[k] / c;
		/* A static surface's beam spreads by σ_r; one that spreads more
		 * saw something move (a leg, a hand) and vouches for nothing.  A
		 * spread from a few scans may be small by chance: at least σ_r. */
		double sd = sqrt(fmax(s->prof_sq[k] / c - m * m, 0.0));
		if (sd > TRACK_MATCH_MAX_SPREAD * r->sigma_r_m)
			continue;
		sd = fmax(sd, r->sigma_r_m);
		ok += rng > 0.0 && fabs(rng - m) <= TRACK_PROFILE_PRESENT_SIGMAS * sd + TRACK_PROFILE_CLIP_M;
	}
	return ok >= CFIT_MIN_POINTS && ok >= TRACK_PROFILE_PRESENT_FRAC * n ? ok : 0;
}

/* Greedy nearest-first association of fits to live tracks; then the fits
 * left over join the free track whose profile they match best.  A fit
 * that matches best the profile of a track already fitted this scan is a
 * piece of that track's arc (a noisy near sphere's segments break in
 * most scans, see "edges"): TRACK_FRAGMENT, it opens no track of its own. */
#define TRACK_FRAGMENT (-2)
static void associate(const struct tracker *t, const struct detect_result *r, int match[DETECT_MAX_FITS])
{
	int nf = r->n_fits < DETECT_MAX_FITS ? r->n_fits : DETECT_MAX_FITS;
	int taken[TRACK_MAX_TRACKS] = {0};
	for (int i = 0; i < nf; i++)
		match[i] = -1;
	double lim2 = t->p.assoc_dist_m * t->p.assoc_dist_m;
	for (;;) {
		double best = lim2;
		int bf = -1, bt = -1;
		for (int i = 0; i < nf; i++) {
			if (match[i] >= 0)
				continue;
			for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
				const struct track_slot *s = &t->slot[j];
				if (!t->used[j] || taken[j])
					continue;
				double d2 = assoc_dist2(s, &r->fit[i]);
				if (d2 <= best) {
					best = d2;
					bf = i;
					bt = j;
				}
			}
		}
		if (bf < 0)
			break;
		match[bf] = bt;
		taken[bt] = 1;
	}
	for (int i = 0; i < nf; i++) {
		if (match[i] >= 0)
			continue;
		int best = 0, bt = -1;
		for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
			const struct track_slot *s = &t->slot[j];
			if (!t->used[j])
				continue;
			int ok = profile_match(s, r, &r->fit[i]);
			if (ok > best) {
				best = ok;
				bt = j;
			}
		}
		if (bt >= 0 && taken[bt]) {
			match[i] = TRACK_FRAGMENT;
		} else if (bt >= 0) {
			match[i] = bt;
			taken[bt] = 1;
		}
	}
}

/* Largest prof_in_arc over the fitted extent: the scale of "core" beams. */
/*
 * Two tracks of one object.  A fit that opened a track before the first
 * one's profile could vouch for it (its first TRACK_MATCH_MIN_SCANS scans)
 * leaves two tracks on one partly hidden sphere, each fed by the fits
 * nearest its centre and neither passing the duty test (measured: 0.57
 * and 0.29 on the TiM).  Both profiles sum the same beams in the same
 * scans, so they say it: the younger track b is the older a's when at
 * least TRACK_PROFILE_PRESENT_FRAC of b's core beams are core beams of a
 * whose means agree as profile_match asks of one scan, and at least
 * CFIT_MIN_POINTS.
 */
static int profiles_same(const struct track_slot *a, const struct track_slot *b, double sigma_m)
{
	if (!a->prof_ok || !b->prof_ok || a->prof_start_1e4deg != b->prof_start_1e4deg ||
	    a->prof_step_1e4deg != b->prof_step_1e4deg)
		return 0;
	/* the fitted extents must overlap by a fit's worth of beams (cheap) */
	int lo = b->prof_base + b->prof_lo, hi = b->prof_base + b->prof_hi;
	if (a->prof_base + a->prof_lo > lo)
		lo = a->prof_base + a->prof_lo;
	if (a->prof_base + a->prof_hi < hi)
		hi = a->prof_base + a->prof_hi;
	if (hi - lo + 1 < CFIT_MIN_POINTS)
		return 0;
	uint32_t ma = profile_max_arc(a), mb = profile_max_arc(b);
	if (ma < TRACK_MATCH_MIN_SCANS || mb < TRACK_MATCH_MIN_SCANS)
		return 0;
	int n = 0, ok = 0;
	int k0, k1;
	profile_span(b, &k0, &k1);
	for (int kb = k0; kb <= k1; kb++) {
		uint32_t cb = b->prof_cnt[kb];
		if (cb < TRACK_MATCH_MIN_SCANS || b->prof_in_arc[kb] < TRACK_PROFILE_MIN_ARC * mb)
			continue;
		n++;
		int ka = b->prof_base + kb - a->prof_base;
		if (ka < 0 || ka >= TRACK_PROFILE_BEAMS)
			continue;
		uint32_t ca = a->prof_cnt[ka];
		if (ca < TRACK_MATCH_MIN_SCANS || a->prof_in_arc[ka] < TRACK_PROFILE_MIN_ARC * ma)
			continue;
		double m = a->prof_sum[ka] / ca;
		double sd = sqrt(fmax(a->prof_sq[ka] / ca - m * m, 0.0));
		if (sd > TRACK_MATCH_MAX_SPREAD * sigma_m)
			continue;
		sd = fmax(sd, sigma_m);
		ok += fabs(b->prof_sum[kb] / cb - m) <= TRACK_PROFILE_PRESENT_SIGMAS * sd + TRACK_PROFILE_CLIP_M;
	}
	return ok >= CFIT_MIN_POINTS && ok >= TRACK_PROFILE_PRESENT_FRAC * n;
}

/* Folds the evidence counters of b into a (the caller frees b).  The ring of b is
 * not carried over: a's robust estimate stands on its own fits, and its
 * profile already holds every scan. */
static void slot_merge(struct track_slot *a, struct track_slot *b)
{
	a->n_all += b->n_all;
	uint64_t span = (a->last_scan > b->last_scan ? a->last_scan : b->last_scan) - a->first_scan + 1;
	if (a->n_all > span)
		a->n_all = (uint32_t)span; /* both fitted in one scan: one fit a scan */
	a->sum_points += b->sum_points;
	a->sum_rms += b->sum_rms;
	a->sum_var_x += b->sum_var_x;
	a->sum_var_z += b->sum_var_z;
	a->sum_var_r += b->sum_var_r;
	a->n_fg += b->n_fg;
	a->n_occl += b->n_occl;
	a->n_occl_first += b->n_occl_first;
	a->n_occl_last += b->n_occl_last;
	a->n_fov_first += b->n_fov_first;
	a->n_fov_last += b->n_fov_last;
	if (b->last_scan > a->last_scan)
		a->last_scan = b->last_scan;
	if (b->seen_scan > a->seen_scan)
		a->seen_scan = b->seen_scan;
	if (b->last_seen_s > a->last_seen_s)
		a->last_seen_s = b->last_seen_s;
}

/*
 * Change detection: a fix fuses the scans of one position of the sphere.
 * A locked track tests every scan's ranges on its core beams (those of
 * the profile fit) against the profile's mean ranges.  Linearised at the
 * last fix's circle, the deviations e_k = range_k − mean_k give the scan's
 * displacement of (xc, zc, r') from the fused circle by weighted least
 * squares: g = Σ w_k·J_k·e_k, H = Σ w_k·J_k·J_kᵀ, J_k the gradient of the
 * beam's range on the circle, w_k = 1/σ_k² with σ_k the beam's own scatter
 * (at least σ_r).  That is the scan's own circle fit taken at the fused
 * circle, free of the per-line fit's bias and heavy tails; its covariance
 * H⁻¹ plus the fused means' share, H⁻¹/c for means of c scans, makes
 *     T₁ = gᵀ·H⁻¹·g / (1 + 1/c)
 * χ²(3) for a sphere that stands still.  A move shows in two ways:
 *   - a jump: TRACK_CHANGE_PERSIST consecutive scans with T₁ beyond
 *     TRACK_CHANGE_CHI2_SCAN (one wild scan, a hand through the beam, does
 *     not split a track);
 *   - a small or slow move: the same statistic over the sums of the last
 *     TRACK_CHANGE_WINDOW tested scans, T_W = Gᵀ·H_W⁻¹·G / (1 + W/c) (the
 *     fused means are common to the W scans), beyond
 *     TRACK_CHANGE_CHI2_WINDOW; a scan beyond the per-scan threshold
 *     enters the sums scaled down to it, so that a burst of wild scans does
 *     not carry the window.  A drift keeps the fused means lagging behind
 *     the sphere, so it shows as a growing offset and is caught.
 * A beam whose range left its mean by more than TRACK_CHANGE_GONE_RADII
 * sphere radii does not see the sphere (something in front, or the
 * background behind where it stood) and takes no part; a scan with fewer
 * than half the core beams left is not tested (a person walking past; a
 * sphere taken away ends "absent" as before).  The deviations are clipped
 * at TRACK_CHANGE_CLIP_SIGMAS, so a single bad beam cannot carry the test.
 * Found, the change point is the start of the window suffix with the
 * largest statistic (the maximum-likelihood split for a shift of the
 * mean); the held scans from there on are dropped, the older ones fused,
 * and the fix ends "moved".  The scans after it open a new track, which
 * locks on its own evidence.
 * Thresholds: χ²(3) exceeds 16.27 with probability 1e-3 and 30.7 with 1e-6.
 * Measured over 60 s of a standing sphere at 1–4 m, 4 seeds each (scangen,
 * σ_r 7 mm): the largest T_W 13–27, runs of T₁ beyond its threshold at
 * most 1 scan long; with 7 mm noise a nudge of 5 mm is found after 4–13
 * scans (median over seeds, at most 15) at 1–3 m, one of 20 mm or more
 * after 2–3 (bench_detect).
 * Only beams at an incidence cosine of at least TRACK_CHANGE_MIN_COS on
 * the fused circle take part: nearer the silhouette the spot mixes the
 * sphere with what lies behind it, and a person walking there moved the
 * end beams by centimetres (measured in the clutter scene: T₁ 45–76 over
 * three scans with the beams down to 0.25; without them no move was found).
 */
#define TRACK_CHANGE_GONE_RADII 2.0
#define TRACK_CHANGE_CLIP_SIGMAS 4.0
#define TRACK_CHANGE_MIN_COS 0.5
#define TRACK_CHANGE_HUBER_ITER 4
#define TRACK_CHANGE_CHI2_SCAN 16.27
#define TRACK_CHANGE_PERSIST 3u
#define TRACK_CHANGE_CHI2_WINDOW 30.7

/* H = L·D·Lᵀ for the symmetric 3×3 H in upper-triangle form (h00 h01 h02
 * h11 h12 h22) and y = L⁻¹·g: then gᵀ·H⁻¹·g = Σ yᵢ²/dᵢ and H⁻¹·g = L⁻ᵀ·D⁻¹·y.
 * No square root: this runs three times a scan for each locked track.
 * Returns -1 when H is not positive definite. */
static int ldl3(const double h[6], const double g[3], double d[3], double l[3], double y[3])
{
	d[0] = h[0];
	if (!(d[0] > 0.0))
		return -1;
	l[0] = h[1] / d[0];                         /* l10 */
	l[1] = h[2] / d[0];                         /* l20 */
	d[1] = h[3] - l[0] * l[0] * d[0];
	if (!(d[1] > 0.0))
		return -1;
	l[2] = (h[4] - l[1] * l[0] * d[0]) / d[1];  /* l21 */
	d[2] = h[5] - l[1] * l[1] * d[0] - l[2] * l[2] * d[1];
	if (!(d[2] > 0.0) || !isfinite(d[2]))
		return -1;
	y[0] = g[0];
	y[1] = g[1] - l[0] * y[0];
	y[2] = g[2] - l[1] * y[0] - l[2] * y[1];
	return 0;
}

/* gᵀ·H⁻¹·g; -1 when H is not positive definite. */
static double quad_form(const double g[3], const double h[6])
{
	double d[3], l[3], y[3];
	if (ldl3(h, g, d, l, y) < 0)
		return -1.0;
	return y[0] * y[0] / d[0] + y[1] * y[1] / d[1] + y[2] * y[2] / d[2];
}

/* How change_sums treats a deviation beyond TRACK_CHANGE_CLIP_SIGMAS
 * from the displacement dq. */
enum change_mode { CHANGE_HUBER, CHANGE_EXCLUDE };

/* Normal equations of the beams' deviations e (gradients J, weights w,
 * 1/count ic) for a displacement: g = Σ w·J·e, h = Σ w·J·Jᵀ (upper
 * triangle), *inv_c = Σ ic.  Returns the beams used. */
static int change_sums(int n, const double *e, const double (*J)[3], const double *w, const double *ic,
                       const double dq[3], enum change_mode mode, double g[3], double h[6], double *inv_c)
{
	int used = 0;
	memset(g, 0, 3 * sizeof g[0]);
	memset(h, 0, 6 * sizeof h[0]);
	*inv_c = 0.0;
	for (int i = 0; i < n; i++) {
		const double *j = J[i];
		double ei = e[i];
		double pred = j[0] * dq[0] + j[1] * dq[1] + j[2] * dq[2], d = ei - pred;
		if (d * d * w[i] > TRACK_CHANGE_CLIP_SIGMAS * TRACK_CHANGE_CLIP_SIGMAS) {
			if (mode == CHANGE_EXCLUDE)
				continue;
			ei = pred + (d > 0.0 ? 1.0 : -1.0) * TRACK_CHANGE_CLIP_SIGMAS / sqrt(w[i]);
		}
		double wi = w[i];
		for (int a = 0; a < 3; a++)
			g[a] += wi * j[a] * ei;
		h[0] += wi * j[0] * j[0];
		h[1] += wi * j[0] * j[1];
		h[2] += wi * j[0] * j[2];
		h[3] += wi * j[1] * j[1];
		h[4] += wi * j[1] * j[2];
		h[5] += wi * j[2] * j[2];
		*inv_c += ic[i];
		used++;
	}
	return used;
}

/* The displacement H⁻¹·g; -1 when H is not positive definite. */
static int change_solve(const double g[3], const double h[6], double dq[3])
{
	double d[3], l[3], y[3];
	if (ldl3(h, g, d, l, y) < 0)
		return -1;
	dq[2] = y[2] / d[2];
	dq[1] = y[1] / d[1] - l[2] * dq[2];
	dq[0] = y[0] / d[0] - l[0] * dq[1] - l[1] * dq[2];
	return 0;
}

/* Beams farther than TRACK_CHANGE_CLIP_SIGMAS from the displacement dq. */
static int change_outside(int n, const double *e, const double (*J)[3], const double *w, const double dq[3])
{
	int out = 0;
	for (int i = 0; i < n; i++) {
		double d = e[i] - (J[i][0] * dq[0] + J[i][1] * dq[1] + J[i][2] * dq[2]);
		out += d * d * w[i] > TRACK_CHANGE_CLIP_SIGMAS * TRACK_CHANGE_CLIP_SIGMAS;
	}
	return out;
}

/* The scan's deviation from the profile (see above) into *out and its T₁
 * into *t1: 1; 0 when
 * the scan cannot be tested; 2 when it is out of consistency without a
 * displacement to show for it. */
static int change_scan(const struct tracker *t, struct track_slot *s, const struct detect_result *r,
                       struct track_tested *out, double *t1)
{
	if (!s->chg_ref_ok || !profile_geometry_same(s, r) || !(s->chg_ref[2] > 0.0))
		return 0;
	uint32_t max_arc = profile_max_arc(s);
	int k0, k1;
	profile_span(s, &k0, &k1);
	if (k0 < -s->prof_base)
		k0 = -s->prof_base;
	if (k1 > r->n_beams - 1 - s->prof_base)
		k1 = r->n_beams - 1 - s->prof_base;
	if (k1 < k0)
		return 0;
	const double cx = s->chg_ref[0], cz = s->chg_ref[1], rr = s->chg_ref[2];
	const double c2 = cx * cx + cz * cz - rr * rr;
	const double gone = TRACK_CHANGE_GONE_RADII * t->p.radius_m;
	const double var_floor = fmax(r->sigma_r_m * r->sigma_r_m, 1e-12);
	/* incidence cosine sqrt(q)/r' at least TRACK_CHANGE_MIN_COS */
	const double min_q = TRACK_CHANGE_MIN_COS * TRACK_CHANGE_MIN_COS * rr * rr;
	/* beam directions by rotation from the first (kept while the span
	 * starts there): exact to 1e-13 over the 128 beams of a profile */
	if (k0 != s->chg_k0 || !s->chg_rot_ok) {
		double th, step = s->prof_step_1e4deg * 1e-4 * (M_PI / 180.0);
		profile_point(s, k0, 1.0, &s->chg_u0[0], &s->chg_u0[1], &th);
		s->chg_rot[0] = cos(step);
		s->chg_rot[1] = sin(step);
		s->chg_k0 = k0;
		s->chg_rot_ok = 1;
	}
	const double cs = s->chg_rot[0], sn = s->chg_rot[1];
	double ux = s->chg_u0[0], uz = s->chg_u0[1];
	/* the usable beams' deviations, gradients and weights */
	double ev[TRACK_PROFILE_BEAMS], jv[TRACK_PROFILE_BEAMS][3], wv[TRACK_PROFILE_BEAMS];
	double icv[TRACK_PROFILE_BEAMS];
	double g[3] = {0, 0, 0}, h[6] = {0, 0, 0, 0, 0, 0}, inv_c = 0.0;
	int core = 0, n = 0;
	for (int k = k0; k <= k1; k++) {
		if (k > k0) {
			double nx = ux * cs - uz * sn;
			uz = uz * cs + ux * sn;
			ux = nx;
		}
		uint32_t c = s->prof_cnt[k];
		if (c < TRACK_PROFILE_CLIP_AFTER || s->prof_in_arc[k] < TRACK_PROFILE_MIN_ARC * max_arc)
			continue;
		double b = ux * cx + uz * cz, q = b * b - c2;
		if (!(b > 0.0) || !(q > 0.0))
			continue;
		if (q < min_q)
			continue;
		core++;
		double rng = r->range_m[s->prof_base + k];
		if (!(rng > 0.0))
			continue;
		double ic = 1.0 / c, m = s->prof_sum[k] * ic, e = rng - m;
		if (fabs(e) > gone)
			continue;
		double var = s->prof_sq[k] * ic - m * m;
		if (var < var_floor)
			var = var_floor;
		double isq = 1.0 / sqrt(q), w = 1.0 / var;
		double *J = jv[n];
		ev[n] = e;
		wv[n] = w;
		J[0] = ux - (b * ux - cx) * isq;
		J[1] = uz - (b * uz - cz) * isq;
		J[2] = -rr * isq;
		icv[n] = ic;
		n++;
		/* the least-squares sums over all beams (change_sums, plain) */
		for (int a = 0; a < 3; a++)
			g[a] += w * J[a] * e;
		h[0] += w * J[0] * J[0];
		h[1] += w * J[0] * J[1];
		h[2] += w * J[0] * J[2];
		h[3] += w * J[1] * J[1];
		h[4] += w * J[1] * J[2];
		h[5] += w * J[2] * J[2];
		inv_c += ic;
	}
	/* The displacement by least squares over all beams; when it leaves a
	 * beam farther off than TRACK_CHANGE_CLIP_SIGMAS (a standing sphere:
	 * 0.2 % of the scans), by Huber's M-estimate instead (deviations from
	 * the fitted displacement clipped there, a few iterations: each moves
	 * it by up to the clip), then again without the beams it leaves
	 * farther off than the clip.  A displaced sphere moves all its beams
	 * smoothly; an occluder's edge creeping over an end beam, a mixed
	 * pixel or a hand steps one or two beams, which the displacement
	 * cannot explain and the last pass leaves out (measured on the LMS511
	 * room: the recorded object in front of a sphere at 0.7 m covers one
	 * end beam more in some scans, T₁ 38 with it, 3 without).  When that
	 * leaves fewer than half the core beams, the ranges near the sphere
	 * changed in no way a displacement explains: out of consistency. */
	if (n < CFIT_MIN_POINTS || 2 * n < core)
		return 0;
	double dq[3] = {0, 0, 0};
	int used = n;
	if (change_solve(g, h, dq) < 0)
		return 0;
	if (change_outside(n, ev, jv, wv, dq) > 0) {
		memset(dq, 0, sizeof dq);
		for (int it = 0; it < TRACK_CHANGE_HUBER_ITER; it++) {
			change_sums(n, ev, jv, wv, icv, dq, CHANGE_HUBER, g, h, &inv_c);
			if (change_solve(g, h, dq) < 0)
				return 0;
		}
		used = change_sums(n, ev, jv, wv, icv, dq, CHANGE_EXCLUDE, g, h, &inv_c);
		if (used < CFIT_MIN_POINTS || 2 * used < core)
			return 2;
		if (change_solve(g, h, dq) < 0)
			return 0;
	}
	for (int a = 0; a < 3; a++)
		out->g[a] = (float)g[a];
	for (int a = 0; a < 6; a++)
		out->h[a] = (float)h[a];
	out->inv_c = (float)(inv_c / used);
	/* gᵀ·H⁻¹·g = g·dq */
	*t1 = (g[0] * dq[0] + g[1] * dq[1] + g[2] * dq[2]) / (1.0 + out->inv_c);
	return 1;
}

/* The change point: the first scan of the window suffix with the largest
 * statistic (newest scans first, sums grown one scan at a time). */
static uint64_t change_point(const struct track_slot *s)
{
	double g[3] = {0, 0, 0}, h[6] = {0, 0, 0, 0, 0, 0}, inv_c = 0.0, best = -1.0;
	uint64_t at = 0;
	for (uint32_t i = 0; i < s->n_win; i++) {
		const struct track_tested *w =
			&s->win[(s->win_head + TRACK_CHANGE_WINDOW - 1 - i) % TRACK_CHANGE_WINDOW];
		for (int a = 0; a < 3; a++)
			g[a] += w->g[a];
		for (int a = 0; a < 6; a++)
			h[a] += w->h[a];
		inv_c += w->inv_c;
		double q = quad_form(g, h) / (1.0 + inv_c);
		if (q > best) {
			best = q;
			at = w->scan_no;
		}
	}
	return at;
}

/* Tests the scan on a locked track; 1 when the sphere moved (s->chg_alarm
 * set, with the change point). */
static int change_test(const struct tracker *t, struct track_slot *s, uint64_t scan_no,
                       const struct detect_result *r)
{
	struct track_tested tt;
	double t1;
	int tested = change_scan(t, s, r, &tt, &t1);
	if (tested == 0)
		return 0;
	if (tested == 2) {
		/* out of consistency, with no displacement for the window */
		if (s->chg_run++ == 0)
			s->chg_run_scan = scan_no;
		if (s->chg_run < TRACK_CHANGE_PERSIST)
			return 0;
		s->chg_from_scan = s->chg_run_scan;
		s->chg_alarm = 1;
		return 1;
	}
	tt.scan_no = scan_no;
	/* A scan beyond the per-scan threshold enters the window as if at
	 * it: a jump is the persistence rule's to find, and two wild scans (a
	 * hand through the beams) must not carry the window. */
	if (t1 > TRACK_CHANGE_CHI2_SCAN)
		for (int a = 0; a < 3; a++)
			tt.g[a] = (float)(tt.g[a] * sqrt(TRACK_CHANGE_CHI2_SCAN / t1));
	/* the window's sums, kept running: the oldest scan out, this one in */
	if (s->n_win == TRACK_CHANGE_WINDOW) {
		const struct track_tested *old = &s->win[s->win_head];
		for (int a = 0; a < 3; a++)
			s->win_g[a] -= old->g[a];
		for (int a = 0; a < 6; a++)
			s->win_h[a] -= old->h[a];
		s->win_ic -= old->inv_c;
	} else {
		s->n_win++;
	}
	for (int a = 0; a < 3; a++)
		s->win_g[a] += tt.g[a];
	for (int a = 0; a < 6; a++)
		s->win_h[a] += tt.h[a];
	s->win_ic += tt.inv_c;
	s->win[s->win_head] = tt;
	s->win_head = (s->win_head + 1) % TRACK_CHANGE_WINDOW;
	if (t1 > TRACK_CHANGE_CHI2_SCAN) {
		if (s->chg_run++ == 0)
			s->chg_run_scan = scan_no;
	} else {
		s->chg_run = 0;
	}
	int moved = s->chg_run >= TRACK_CHANGE_PERSIST;
	if (!moved && s->n_win == TRACK_CHANGE_WINDOW) {
		double tw = quad_form(s->win_g, s->win_h);
		moved = tw / (1.0 + s->win_ic) > TRACK_CHANGE_CHI2_WINDOW;
	}
	if (!moved)
		return 0;
	s->chg_from_scan = change_point(s);
	s->chg_alarm = 1;
	return 1;
}

static int fit_usable(const struct detect_fit *f)
{
	return isfinite(f->xc_m) && isfinite(f->zc_m) && isfinite(f->r_m) && f->r_m > 0.0;
}

int track_scan(struct tracker *t, double now_s, uint64_t scan_no,
               const struct detect_result *r, struct track_event *ev, int ev_cap)
{
	int n_ev = 0;
	int match[DETECT_MAX_FITS];
	int nf = r->n_fits < DETECT_MAX_FITS ? r->n_fits : DETECT_MAX_FITS;
	if (nf < 0)
		nf = 0;
	t->sigma_r_m = r->sigma_r_m;
	/* Moves first (change_test): this scan's fits must not join a track
	 * whose sphere has left its place. */
	double moved_xz[TRACK_MAX_TRACKS][2];
	int n_moved = 0;
	for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
		struct track_slot *s = &t->slot[j];
		if (!t->used[j] || !s->locked)
			continue;
		if (!s->chg_alarm && !change_test(t, s, scan_no, r))
			continue;
		if (n_ev >= ev_cap) {
			t->n_events_deferred++;
			continue; /* the alarm stays; FINAL next scan */
		}
		moved_xz[n_moved][0] = s->chg_ref[0];
		moved_xz[n_moved][1] = s->chg_ref[1];
		n_moved++;
		hold_settle(t, s);
		estimate(t, s);
		struct track_fix f;
		make_fix(t, s, &f);
		emit(ev, &n_ev, TRACK_FINAL, TRACK_END_MOVED, &f);
		t->used[j] = 0;
		t->n_moved++;
	}
	associate(t, r, match);
	int seen[TRACK_MAX_TRACKS] = {0};
	for (int i = 0; i < nf; i++) {
		if (!fit_usable(&r->fit[i]))
			continue;
		if (match[i] >= 0) {
			slot_add(t, &t->slot[match[i]], scan_no, now_s, r, &r->fit[i]);
			seen[match[i]] = 1;
		} else if (match[i] != TRACK_FRAGMENT) {
			struct track_slot *s = slot_open(t, scan_no, now_s, r, &r->fit[i]);
			if (!s)
				continue;
			seen[s - t->slot] = 1;
			/* where a sphere just moved from: that sphere, placed */
			for (int m = 0; m < n_moved; m++)
				if (hypot(r->fit[i].xc_m - moved_xz[m][0], r->fit[i].zc_m - moved_xz[m][1]) <=
				    TRACK_CHANGE_GONE_RADII * t->p.radius_m)
					s->born_moved = 1;
		}
	}
	for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
		struct track_slot *s = &t->slot[j];
		if (!t->used[j] || seen[j] || !profile_present(s, r))
			continue;
		slot_add(t, s, scan_no, now_s, r, NULL);
	}
	/* An unlocked track fitted this scan that duplicates an older one, or
	 * a locked one of any age: a track of arc pieces that opened before
	 * the whole arc's track (which then locked) is dropped, its scans
	 * being in the locked track's profile already. */
	for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
		struct track_slot *b = &t->slot[j];
		if (!t->used[j] || b->locked || !seen[j])
			continue;
		for (int i = 0; i < TRACK_MAX_TRACKS; i++) {
			if (i == j || !t->used[i])
				continue;
			struct track_slot *a = &t->slot[i];
			int older = a->first_scan < b->first_scan || (a->first_scan == b->first_scan && a->id < b->id);
			if ((!older && !a->locked) || !profiles_same(a, b, r->sigma_r_m))
				continue;
			if (a->locked && !older) {
				t->used[j] = 0;
				t->n_merged++;
				break;
			}
			slot_merge(a, b);
			t->used[j] = 0;
			seen[i] = 1;
			t->n_merged++;
			break;
		}
	}

	for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
		struct track_slot *s = &t->slot[j];
		if (!t->used[j])
			continue;
		if (!seen[j]) {
			if (now_s - s->last_seen_s <= t->p.absent_s)
				continue;
			if (s->locked) {
				if (n_ev >= ev_cap) {
					t->n_events_deferred++;
					continue; /* keep the track; FINAL next scan */
				}
				hold_settle(t, s);
				estimate(t, s);
				struct track_fix f;
				make_fix(t, s, &f);
				emit(ev, &n_ev, TRACK_FINAL, TRACK_END_ABSENT, &f);
			}
			t->used[j] = 0;
			continue;
		}
		if (!s->locked) {
			if (fm_eval_due(&t->fm, s->n_ring, s->since_eval))
				estimate(t, s);
			if (!lockable(t, s))
				continue;
			if (n_ev >= ev_cap) {
				t->n_events_deferred++;
				continue;
			}
			s->standing_at_lock = track_is_standing(s);
			make_fix(t, s, &s->last_fix);
			s->locked = 1;
			s->last_check_s = now_s;
			emit(ev, &n_ev, TRACK_LOCKED, TRACK_END_NONE, &s->last_fix);
			continue;
		}
		if (now_s - s->last_check_s < t->p.update_interval_s)
			continue;
		if (n_ev >= ev_cap) {
			t->n_events_deferred++;
			continue;
		}
		s->last_check_s = now_s;
		estimate(t, s);
		struct track_fix f;
		make_fix(t, s, &f);
		if (changed(&f, &s->last_fix)) {
			s->last_fix = f;
			emit(ev, &n_ev, TRACK_UPDATE, TRACK_END_NONE, &f);
		}
	}
	return n_ev;
}

int track_finish(struct tracker *t, struct track_event *ev, int ev_cap)
{
	int n_ev = 0;
	for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
		struct track_slot *s = &t->slot[j];
		if (!t->used[j])
			continue;
		if (s->locked) {
			if (n_ev >= ev_cap) {
				t->n_events_deferred++;
				continue; /* stays alive: a second call ends it */
			}
			hold_settle(t, s);
			estimate(t, s);
			struct track_fix f;
			make_fix(t, s, &f);
			emit(ev, &n_ev, TRACK_FINAL, TRACK_END_SHUTDOWN, &f);
		}
		t->used[j] = 0;
	}
	return n_ev;
}

int track_peek(struct tracker *t, int i, struct track_fix *f, int *locked)
{
	if (i < 0 || i >= TRACK_MAX_TRACKS || !t->used[i])
		return 0;
	struct track_slot *s = &t->slot[i];
	estimate(t, s);
	make_fix(t, s, f);
	*locked = s->locked;
	return 1;
}

int track_count(const struct tracker *t, int *locked)
{
	int n = 0, l = 0;
	for (int j = 0; j < TRACK_MAX_TRACKS; j++) {
		if (!t->used[j])
			continue;
		n++;
		l += t->slot[j].locked != 0;
	}
	if (locked)
		*locked = l;
	return n;
}

const char *track_refusal_str(enum track_refusal r)
{
	static const char *const names[TRACK_N_REFUSALS] = {
		"none", "duty", "edges", "points", "profile", "sagitta", "radius", "dwell",
	};
	return r >= 0 && r < TRACK_N_REFUSALS ? names[r] : "unknown";
}

uint64_t track_refusals(const struct tracker *t, enum track_refusal r)
{
	return r >= 0 && r < TRACK_N_REFUSALS ? t->n_refused[r] : 0;
}

const char *track_quality_str(enum track_quality q)
{
	return q == TRACK_GOOD ? "good" : "poor";
}

const char *track_quality_reason(enum track_quality q)
{
	switch (q) {
	case TRACK_GOOD:
		return "";
	case TRACK_POOR_NEAR_DIAMETER:
		return "scan plane near the sphere's diameter (S too small): move it off centre";
	case TRACK_POOR_SHORT_ARC:
		return "arc too short (S too near R): move the sphere towards the scan plane";
	case TRACK_POOR_FEW_POINTS:
		return "too few points on the arc: move the sphere nearer";
	case TRACK_POOR_UNSTABLE:
		return "unstable: fits scatter more than the range noise explains";
	}
	return "unknown";
}
