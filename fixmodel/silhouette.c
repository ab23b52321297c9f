/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * silhouette.c — the beams lmscald's fused profile keeps at the
 * silhouettes of a sphere (fixmodel.h, fm_profile_beams), and the
 * footprint term of the sigmas it then logs (fm_spot_expected).
 *
 * The tracker fits the per-beam mean ranges of the beams that were on the
 * detector's trimmed arc in at least FM_PROFILE_MIN_ARC of the scans
 * (track.c, profile_fit).  Inside the arc that is every beam; at a
 * silhouette it is decided, scan by scan, by what the detector does
 * (detect.c):
 *
 *  - a beam returns from the sphere when any part of its footprint meets
 *    it, its axis inside the tangent or not; rays that miss it meet the
 *    ground or nothing, and returns less than FM_ECHO_MERGE_M apart along
 *    the beam are one echo, their brightness-weighted mean (a mixed
 *    pixel: with the ground close behind the sphere, the edge beams read
 *    far);
 *  - the segment goes on from one beam to the next while their points are
 *    within the adaptive breakpoint distance, r·sin Δφ / sin(λ − Δφ) +
 *    FM_BREAK_NOISE_SIGMAS·σ_r; the grazing geometry alone makes the step
 *    at the tangent tens of millimetres, the same size as that distance,
 *    and range noise decides it scan by scan: with Gaussian noise the
 *    step's excess over the distance is Gaussian to first order, and
 *    P(join) its normal probability;
 *  - the segment's end beam on each side is dropped (trim_end_beams), so a
 *    beam is on the arc when the segment reaches trim_end_beams beyond it;
 *  - a segment that runs on into the ground is not a sphere's arc (the
 *    size gates refuse it), so that scan gives no fit and counts for no
 *    beam: the fractions are over the scans the other ends give.
 *
 * The two sides are independent, and a beam is in the profile when the
 * probability that the segment reaches past it, given a fit, is at least
 * FM_PROFILE_MIN_ARC (over hundreds of scans the fraction is that
 * probability).  With a thin beam and no ground this is the arc the beams'
 * axes meet less trim_end_beams at each end, which fm_predict took before.
 * Measured on lms511-sim's demo scene (5 mrad, the road 0.15 m below the
 * spheres' bottoms): the far silhouettes keep the beam 0.9 beams inside the
 * tangent (the one beyond it returns from the sphere and is the trimmed
 * end), the road's drop the beam 1.5 beams inside (the next one reads the
 * road's mix 96 mm farther and breaks the segment).
 */
#include <math.h>
#include <stddef.h>
#include "circlefit.h"
#include "fixmodel.h"
#include "footprint.h"

/* The echo of one beam: its range (0: none) and whether the sphere is in
 * it. */
struct echo {
	double range_m;
	int lit;
};

static void beam_echo(const struct fm_footprint *fp, const struct fm_sensor *s, double th_rad, const double c[3],
                      double R, struct echo *e)
{
	double cth = cos(th_rad), sth = sin(th_rad);
	double t[FM_SPOT_RAYS], w[FM_SPOT_RAYS], tmin = INFINITY;
	int on[FM_SPOT_RAYS];
	for (int k = 0; k < fp->n; k++) {
		double d[3], ci = 0.0, cg = 0.0;
		fm_footprint_ray(fp, k, cth, sth, d);
		double ts = fm_ray_ball(d, c, R, &ci), tg = 0.0;
		if (s->ground) {
			double nd = s->ground_n_S[0] * d[0] + s->ground_n_S[1] * d[1] + s->ground_n_S[2] * d[2];
			tg = nd != 0.0 ? s->ground_d_m / nd : 0.0;
			cg = fabs(nd);
		}
		t[k] = 0.0;
		on[k] = 0;
		if (ts > 0.0 && !(tg > 0.0 && tg < ts)) {
			t[k] = ts;
			w[k] = FM_SPOT_W_FLOOR + (1.0 - FM_SPOT_W_FLOOR) * ci;
			on[k] = 1;
		} else if (tg > 0.0) {
			t[k] = tg;
			w[k] = FM_SPOT_W_FLOOR + (1.0 - FM_SPOT_W_FLOOR) * cg;
		}
		if (t[k] > 0.0 && t[k] < tmin)
			tmin = t[k];
	}
	double sum = 0.0, wsum = 0.0;
	e->lit = 0;
	for (int k = 0; k < fp->n; k++) {
		if (!(t[k] > 0.0) || t[k] > tmin + FM_ECHO_MERGE_M)
			continue;
		sum += w[k] * t[k];
		wsum += w[k];
		e->lit |= on[k];
	}
	e->range_m = wsum > 0.0 ? sum / wsum : 0.0;
}

/* Probability that the detector's segment runs on from beam i to beam
 * i + 1 (ranges m0, m1 along unit in-plane directions u0, u1): the step
 * |p1 − p0| against m0·ratio + FM_BREAK_NOISE_SIGMAS·σ (detect.c,
 * points_and_segments), both moved by the two ranges' noise; to first
 * order the excess has σ²·((ê·u1)² + (ê·u0 + ratio)²), ê along the step. */
static double join_prob(double m0, const double u0[2], double m1, const double u1[2], double ratio, double sigma)
{
	if (!(m0 > 0.0) || !(m1 > 0.0))
		return 0.0;
	double dx = m1 * u1[0] - m0 * u0[0], dz = m1 * u1[1] - m0 * u0[1], d = hypot(dx, dz);
	double thr = m0 * ratio + FM_BREAK_NOISE_SIGMAS * sigma;
	if (!(d > 0.0))
		return 1.0;
	double ex = dx / d, ez = dz / d;
	double g1 = ex * u1[0] + ez * u1[1], g0 = ex * u0[0] + ez * u0[1] + ratio;
	double sd = sigma * sqrt(g1 * g1 + g0 * g0);
	if (!(sd > 0.0))
		return d <= thr ? 1.0 : 0.0;
	return 0.5 * erfc((d - thr) / (sd * M_SQRT2));
}

/* Beams of the window around one arc. */
#define WIN_MAX (FM_MAX_ARC_BEAMS + 16)

int fm_profile_beams(const struct fm_sensor *s, const struct fm_params *p, const double p_S[3], double *x,
                     double *z, double *th, int cap, int *first_beam)
{
	const double R = p->radius_m, cx = p_S[0], cz = p_S[2];
	const double D = hypot(cx, cz), step = s->resolution_deg * (M_PI / 180.0);
	const double start = s->start_deg * (M_PI / 180.0);
	if (first_beam)
		*first_beam = -1;
	if (!(fabs(p_S[1]) < R) || !(D > R) || !(step > 0.0))
		return 0;
	const int count = (int)floor((s->stop_deg - s->start_deg) / s->resolution_deg + 0.5) + 1;
	/* Telegram angle of the centre, and of the farthest a ray can meet the
	 * sphere: its angular radius plus the footprint's. */
	double ac = atan2(-cz, -cx);
	while (ac < start)
		ac += 2.0 * M_PI;
	while (ac >= start + 2.0 * M_PI)
		ac -= 2.0 * M_PI;
	const double half_rad = p->spot_mrad > 0.0 ? 0.5e-3 * p->spot_mrad : 0.0;
	const double reach = asin(R / D) + half_rad;
	int k0 = (int)floor((ac - reach - start) / step) - 1, k1 = (int)ceil((ac + reach - start) / step) + 1;
	int kc = (int)floor((ac - start) / step + 0.5);
	if (k0 < 0)
		k0 = 0;
	if (k1 > count - 1)
		k1 = count - 1;
	if (k1 - k0 + 1 > WIN_MAX)
		return 0;
	if (kc < k0 || kc > k1)
		return 0;

	struct fm_footprint fp;
	fm_footprint_init(&fp, half_rad);
	const double c[3] = {cx, p_S[1], cz};
	struct echo e[WIN_MAX];
	double u[WIN_MAX][2];
	for (int k = k0; k <= k1; k++) {
		double t = start + k * step;
		beam_echo(&fp, s, t, c, R, &e[k - k0]);
		u[k - k0][0] = -cos(t);
		u[k - k0][1] = -sin(t);
	}
	if (!e[kc - k0].lit)
		return 0;

	/* Each side: where the segment ends (P_end over the beams), from the
	 * join probabilities outwards from the centre beam. */
	const double lam = FM_BREAK_ANGLE_DEG * (M_PI / 180.0);
	const double ratio = lam > step ? sin(step) / sin(lam - step) : 1e9;
	const int trim = s->trim_end_beams > 0 ? s->trim_end_beams : 0;
	int lo = kc, hi = kc;
	for (int dir = -1; dir <= 1; dir += 2) {
		double p_end[WIN_MAX], reach_p = 1.0, acc = 0.0;
		int last = kc, at_edge = 0;
		for (int k = kc + dir;; k += dir) {
			if (k < k0 || k > k1) {
				/* the window's end, or the field's: the segment ends
				 * here, and at the field's edge it is not trimmed */
				p_end[last - k0] = reach_p;
				acc += reach_p;
				at_edge = k < 0 || k > count - 1;
				break;
			}
			int a = dir > 0 ? k - 1 : k, b = a + 1; /* the detector's order */
			double pj = join_prob(e[a - k0].range_m, u[a - k0], e[b - k0].range_m, u[b - k0], ratio, s->sigma_r_m);
			p_end[last - k0] = reach_p * (1.0 - pj);
			acc += p_end[last - k0];
			reach_p *= pj;
			if (!e[k - k0].lit)
				break; /* on into the ground: no arc (reach_p left out) */
			last = k;
		}
		/* Outermost beam whose chance of being on the trimmed arc, given a
		 * fit, is at least FM_PROFILE_MIN_ARC: the segment reaches trim
		 * beams beyond it (none at the field's edge). */
		double tail = 0.0;
		int kept = kc;
		for (int k = last; dir * (k - kc) >= 0; k -= dir) {
			tail += p_end[k - k0];
			int kin = k - dir * (at_edge && k == last ? 0 : trim);
			if (dir * (kin - kc) < 0)
				break;
			if (acc > 0.0 ? tail >= FM_PROFILE_MIN_ARC * acc : k == last) {
				kept = kin;
				break;
			}
		}
		if (dir < 0)
			lo = kept;
		else
			hi = kept;
	}
	int n = 0;
	for (int k = lo; k <= hi && n < cap; k++, n++) {
		double m = e[k - k0].range_m;
		x[n] = m * u[k - k0][0];
		z[n] = m * u[k - k0][1];
		th[n] = start + k * step;
	}
	if (first_beam)
		*first_beam = lo;
	return n;
}

/*
 * The footprint term lmscald logs (track.c, make_fix: fm_spot_spread on
 * its profile's beams at its fitted circle) turns on which beams the
 * profile keeps, and those on where the tangents fall between the beams.
 * Where both fall together changes with the sphere's turn about the
 * scanner, which a placement by hand does not hold to a beam (5 mm across
 * the line of sight is 0.7 beams at 2.4 m); so the expected term is the
 * root mean square over FM_SPOT_TURNS turns a fraction of the pitch apart
 * (the kept beam at the demo's sphere 202 then 0.24, 0.58 or 0.91 beams
 * inside its tangent: terms of 2.0, 1.2 and 0.6 mm in x).  How far apart
 * they fall changes with r' and the range, by a fifth of a beam for 5 mm
 * of S or 5 cm of range at 2.4 m: that stays as planned.  Each turn's
 * term is the tracker's: fm_spot_spread on its kept beams, at the circle
 * the tracker fits, which is the placement's moved by the footprint's own
 * shift (fm_spot_shift; a millimetre at such a tangent, and it moves the
 * tangent away from the beam that makes it).  Measured against lmscald on
 * lms511-sim's demo scene (100 placements within 6 mm): with the shift
 * left out the term came out 1.3 mm for sphere 202 where lmscald logs
 * 0.8; 4 turns are within 6 % of 32 for the three spheres.
 */
#define FM_SPOT_TURNS 4
void fm_spot_expected(const struct fm_sensor *s, const struct fm_params *p, const double p_S[3], double dp[3])
{
	dp[0] = dp[1] = dp[2] = 0.0;
	const double R = p->radius_m, half = 0.5e-3 * p->spot_mrad;
	const double pitch = s->resolution_deg * (M_PI / 180.0);
	const double D = hypot(p_S[0], p_S[2]), S = fabs(p_S[1]);
	if (!(half > 0.0) || !(pitch > 0.0) || !(S < R) || !(D > R))
		return;
	const double r = sqrt(R * R - S * S);
	struct fm_footprint fp;
	fm_footprint_init(&fp, half);
	double sq[3] = {0, 0, 0};
	int m = 0;
	for (int a = 0; a < FM_SPOT_TURNS; a++) {
		double phi = pitch * ((a + 0.5) / FM_SPOT_TURNS - 0.5), c = cos(phi), sn = sin(phi);
		double pm[3] = {p_S[0] * c - p_S[2] * sn, p_S[1], p_S[0] * sn + p_S[2] * c};
		double x[FM_MAX_ARC_BEAMS], z[FM_MAX_ARC_BEAMS], th[FM_MAX_ARC_BEAMS], d[3];
		int n = fm_profile_beams(s, p, pm, x, z, th, FM_MAX_ARC_BEAMS, NULL);
		if (n < CFIT_MIN_POINTS)
			continue;
		const double q[3] = {pm[0], pm[2], r};
		fm_spot_shift(x, z, th, n, q, R, &fp, d);
		const double q_fit[3] = {q[0] + d[0], q[1] + d[1], q[2] + d[2]};
		fm_spot_spread(x, z, th, n, q_fit, R, half, pitch, d);
		for (int k = 0; k < 3; k++)
			sq[k] += d[k] * d[k];
		m++;
	}
	for (int k = 0; m && k < 3; k++)
		dp[k] = sqrt(sq[k] / m);
}
