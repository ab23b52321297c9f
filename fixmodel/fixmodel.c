/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * fixmodel.c — the lock criterion, the grading and the prediction of a
 * fix (fixmodel.h).  The tracker calls the criterion on what it measured,
 * fm_predict on what a planned sphere would give it: a change here moves
 * both.
 */
#include <math.h>
#include <string.h>
#include "circlefit.h"
#include "fixmodel.h"
#include "lms5xx.h"

void fm_sensor_default(struct fm_sensor *s)
{
	memset(s, 0, sizeof *s);   /* and so no ground */
	s->frequency_hz = lms5xx_mode_hz(lms5xx.default_mode);
	s->resolution_deg = lms5xx_mode_deg(lms5xx.default_mode);
	s->start_deg = lms5xx_fov_start_deg();
	s->stop_deg = lms5xx_fov_stop_deg();
	s->sigma_r_m = lms5xx.range_noise_m;
	s->dwell_s = FM_DWELL_S;
	s->trim_end_beams = FM_TRIM_END_BEAMS;
	s->min_points = FM_MIN_POINTS;
	s->min_range_m = FM_MIN_CANDIDATE_RANGE_M;
}

void fm_params_default(struct fm_params *p)
{
	p->radius_m = FM_RADIUS_M;
	p->lock_min_scans = FM_LOCK_MIN_SCANS;
	p->lock_sigma_m = FM_LOCK_SIGMA_M;
	p->s_max_lock_m = FM_S_MAX_LOCK_M;
	p->s_min_good_m = FM_S_MIN_GOOD_M;
	p->s_max_good_m = FM_S_MAX_GOOD_M;
	p->min_points_good = FM_MIN_POINTS_GOOD;
	p->spot_mrad = FM_SPOT_MRAD;
}

int fm_eval_due(const struct fm_params *p, unsigned n_ring, unsigned since_eval)
{
	unsigned lock_n = (unsigned)(p->lock_min_scans > 0 ? p->lock_min_scans : 1);
	unsigned dense = (unsigned)(FM_EVAL_DENSE_FACTOR * (p->lock_min_scans > 0 ? p->lock_min_scans : 0));
	return n_ring <= FM_EVAL_EARLY || (n_ring >= lock_n && n_ring <= dense) || since_eval >= FM_EVAL_EVERY;
}

enum fm_lock fm_lock_scatter(const struct fm_params *p, int n_in, double std_x_m, double std_z_m)
{
	if (n_in < p->lock_min_scans || n_in < 1)
		return FM_LOCK_FEW_SCANS;
	double sq = sqrt((double)n_in), lim = FM_LOCK_PREFILTER * p->lock_sigma_m;
	if (std_x_m / sq > lim || std_z_m / sq > lim)
		return FM_LOCK_SCATTER;
	return FM_LOCK_OK;
}

enum fm_lock fm_lock_fused(const struct fm_params *p, double r_m, double sig_x_m, double sig_z_m)
{
	double R = p->radius_m;
	if (r_m < R && sqrt(R * R - r_m * r_m) > p->s_max_lock_m)
		return FM_LOCK_SHORT_ARC;
	if (!(sig_x_m <= p->lock_sigma_m && sig_z_m <= p->lock_sigma_m))
		return FM_LOCK_SIGMA;
	return FM_LOCK_OK;
}

enum fm_grade fm_grade(const struct fm_params *p, double s_m, double points_mean)
{
	if (s_m < p->s_min_good_m)
		return FM_POOR_NEAR_DIAMETER;
	if (s_m > p->s_max_good_m)
		return FM_POOR_SHORT_ARC;
	if (points_mean < p->min_points_good)
		return FM_POOR_FEW_POINTS;
	return FM_GOOD;
}

double fm_s_of_r(double radius_m, double r_m)
{
	return r_m < radius_m ? sqrt(radius_m * radius_m - r_m * r_m) : 0.0;
}

double fm_sigma_y(double radius_m, double r_m, double sigma_r_m)
{
	double S = fm_s_of_r(radius_m, r_m);
	double cap = sqrt(2.0 * radius_m * (sigma_r_m + fmax(0.0, r_m - radius_m)));
	return S > 0.0 ? fmin(fabs(r_m) / S * sigma_r_m, cap) : cap;
}

/* Telegram angle (deg) of the in-plane direction of (x, z), in
 * [start, start + 360): (x, z) = (−r·cos θ, −r·sin θ), docs/method.md §2. */
static double telegram_angle_deg(double x, double z, double start_deg)
{
	double a = atan2(-z, -x) * (180.0 / M_PI);
	while (a < start_deg)
		a += 360.0;
	while (a >= start_deg + 360.0)
		a -= 360.0;
	return a;
}

enum fm_outcome fm_predict(const struct fm_sensor *s, const struct fm_params *p, const double p_S[3],
                           struct fm_prediction *pr)
{
	memset(pr, 0, sizeof *pr);
	const double R = p->radius_m, cx = p_S[0], cz = p_S[2];
	pr->range_m = hypot(cx, cz);
	pr->angle_deg = telegram_angle_deg(cx, cz, s->start_deg);
	pr->s_m = fabs(p_S[1]);
	pr->scans = (int)floor(s->dwell_s * s->frequency_hz + 0.5);
	if (!(pr->s_m < R))
		return pr->outcome = FM_NOT_CUT;
	pr->r_cut_m = sqrt(R * R - pr->s_m * pr->s_m);
	if (!(pr->range_m > pr->r_cut_m) || pr->range_m < s->min_range_m)
		return pr->outcome = FM_TOO_NEAR;
	const double half_deg = asin(pr->r_cut_m / pr->range_m) * (180.0 / M_PI);
	if (pr->angle_deg - half_deg < s->start_deg || pr->angle_deg + half_deg > s->stop_deg)
		return pr->outcome = FM_OUTSIDE_FAN;

	/* The beams of the fused profile (silhouette.c) and the fit
	 * track.c's profile_fit runs on them, noiseless: its covariance at σ_r
	 * is one scan's, and with the mean ranges of n scans (σ_r/sqrt(n)) it
	 * is that over n. */
	double x[FM_MAX_ARC_BEAMS], z[FM_MAX_ARC_BEAMS], th[FM_MAX_ARC_BEAMS];
	pr->beams = fm_profile_beams(s, p, p_S, x, z, th, FM_MAX_ARC_BEAMS, NULL);
	int need = s->min_points > CFIT_MIN_POINTS ? s->min_points : CFIT_MIN_POINTS;
	if (pr->beams < need)
		return pr->outcome = FM_TOO_FEW_BEAMS;
	struct cfit_circle init;
	struct cfit_beam_fit bf;
	if (cfit_hyper(x, z, pr->beams, &init, NULL) < 0 ||
	    cfit_beam(x, z, pr->beams, s->sigma_r_m, &init, 0, &bf, NULL) < 0)
		return pr->outcome = FM_NO_FIT;
	memcpy(pr->cov1, bf.cov, sizeof pr->cov1);
	const double n = pr->scans > 1 ? pr->scans : 1;
	const double sx = sqrt(bf.cov[0][0] / n), sz = sqrt(bf.cov[1][1] / n), sr = sqrt(bf.cov[2][2] / n);
	pr->sigma_stat_m[0] = sx;
	pr->sigma_stat_m[1] = fm_sigma_y(R, pr->r_cut_m, sr);
	pr->sigma_stat_m[2] = sz;
	/* The footprint term as the tracker computes it on its profile, over
	 * placements, in quadrature (track.c, make_fix: σ_y from the whole
	 * σ_r'). */
	if (p->spot_mrad > 0.0)
		fm_spot_expected(s, p, p_S, pr->spot_m);
	pr->sigma_m[0] = hypot(sx, pr->spot_m[0]);
	pr->sigma_m[1] = fm_sigma_y(R, pr->r_cut_m, hypot(sr, pr->spot_m[2]));
	pr->sigma_m[2] = hypot(sz, pr->spot_m[1]);

	/* The lock, scan by scan as the tracker decides it: one fit per scan
	 * (a sphere in free view), the estimate refreshed on the cadence, the
	 * per-line spread the one-scan σ (small-noise regime). */
	const double std_x = sqrt(bf.cov[0][0]), std_z = sqrt(bf.cov[1][1]);
	int n_in = 0;
	unsigned since_eval = 0;
	for (int k = 1; k <= pr->scans; k++) {
		since_eval++;
		if (fm_eval_due(p, (unsigned)k, since_eval)) {
			n_in = k;
			since_eval = 0;
		}
		if (fm_lock_scatter(p, n_in, std_x, std_z) != FM_LOCK_OK)
			continue;
		enum fm_lock l = fm_lock_fused(p, pr->r_cut_m, std_x / sqrt(k), std_z / sqrt(k));
		if (l == FM_LOCK_SHORT_ARC)
			return pr->outcome = FM_NO_LOCK_SHORT_ARC;
		if (l == FM_LOCK_OK) {
			pr->lock_scans = k;
			break;
		}
	}
	if (!pr->lock_scans)
		return pr->outcome = fm_lock_fused(p, pr->r_cut_m, 0.0, 0.0) == FM_LOCK_SHORT_ARC
		                             ? FM_NO_LOCK_SHORT_ARC : FM_NO_LOCK_DWELL;
	pr->grade = fm_grade(p, pr->s_m, pr->beams);
	return pr->outcome = FM_LOCKED;
}
