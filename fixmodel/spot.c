/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * spot.c — the footprint term of a fix's sigmas (fixmodel.h,
 * fm_spot_spread): what the beam's spot does to the fused fit near the
 * silhouettes, from the fitted sphere itself.  The tracker adds it to the
 * sigmas it logs (track.c, make_fix), fm_predict to the ones it predicts.
 */
#include <math.h>
#include "circlefit.h"
#include "fixmodel.h"

/*
 * Mixed pixels.  A beam is a cone: with a spot of divergence w its return
 * is a range average over a footprint w·D wide, in the scan plane and
 * across it.  Inside the arc that average is the axis range to second
 * order; near a silhouette the footprint is partly off the sphere, and out
 * of the plane it meets the sphere's cuts at S ± w·D/2, whose radii differ
 * by (S/r')·w·D — at S = 60 mm, 1.3 m and 5 mrad, ±4 mm.  The rays on the
 * pole side miss first, so the beams next to each silhouette read near by
 * millimetres; the mean ranges keep that while their noise averages away.
 * Beyond the tangent, a beam whose axis misses the sphere still returns
 * from it while part of its footprint meets it: up to the in-plane
 * half-width w·D/2 plus the widening of the nearer cut (at S = 60 mm,
 * 2.2 m: 0.86 + 1.3 beams), so the detector's one trimmed beam does not
 * always remove it, and its point lies outside the circle.
 * The shift this gives the fused fit is computed from the fitted sphere
 * itself: each profile beam's footprint is sampled by FM_SPOT_RAYS rays
 * of equal area (a centre ray and rings of 6, 12 and 18 at the radii that
 * halve their annuli), cast at the sphere (xc, S, zc) of radius R; the
 * mean of the hits, each weighted by its brightness, puts the beam's
 * point, and its distance from the circle less r' goes through the
 * weighted fit's normal equations (spot_shift_at); that is taken over
 * where the tangents fall between beams (fm_spot_spread).  Brightness:
 * FM_SPOT_W_FLOOR plus the rest times the cosine of the incidence (a
 * matte target; the law lms511-sim gives its surfaces).  The far
 * background takes no part in this echo; a near one would blend into the
 * edge beams with the other sign, so the shift sizes an uncertainty,
 * added in quadrature to the fix's sigmas (track.c, make_fix), and is not
 * subtracted.  The lock's standard-error test stays on the statistical
 * part: this term does not shrink with scans.  Measured (bench_placements:
 * the free-standing grid of test_placements, 0.7–2.2 m, S 10–60 mm, per
 * range): RMS(error/σ) per axis up to 1.45 / 1.07 / 1.54 / 1.29 / 1.55 /
 * 2.35 / 1.85 at 0.7 / 0.8 / 0.9 / 1.0 / 1.3 / 1.8 / 2.2 m with the range
 * bias times the cosine of the incidence at the fitted sphere alone (the
 * model said about half the bias at 1.8 m), 1.04 / 0.77 / 1.06 / 0.84 /
 * 0.84 / 1.00 / 1.07 with the point's distance over the tangents' phases;
 * bench_rooms (5 mrad spot, 84 fixes) 0.69 / 0.74 / 0.75 in x / y / z
 * (0.83 / 0.93 / 0.86 before).
 */
#include "footprint.h"

void fm_footprint_init(struct fm_footprint *f, double half_rad)
{
	static const int ring_n[4] = {1, 6, 12, 18};
	static const double ring_area[4] = {0.5, 4.0, 13.0, 28.0}; /* radius² × FM_SPOT_RAYS */
	if (!(half_rad > 0.0)) {
		f->n = 1;
		f->a[0] = f->b[0] = 0.0;
		f->inv_len[0] = 1.0;
		return;
	}
	int n = 0;
	for (int k = 0; k < 4; k++) {
		double rr = k ? sqrt(ring_area[k] / FM_SPOT_RAYS) * half_rad : 0.0;
		for (int j = 0; j < ring_n[k]; j++, n++) {
			double phi = 2.0 * M_PI * j / ring_n[k] + (k & 1 ? 0.0 : M_PI / ring_n[k]);
			f->a[n] = rr * cos(phi);
			f->b[n] = rr * sin(phi);
			f->inv_len[n] = 1.0 / sqrt(1.0 + rr * rr); /* u and ŷ are normal to the axis */
		}
	}
	f->n = n;
}

double fm_ray_ball(const double d[3], const double c[3], double R, double *cos_inc)
{
	double b = d[0] * c[0] + d[1] * c[1] + d[2] * c[2];
	double q = b * b - (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) + R * R;
	if (!(q >= 0.0 && b > 0.0))
		return 0.0;
	*cos_inc = sqrt(q) / R;
	return b - sqrt(q);
}

/* Mean range of the footprint of the beam at telegram angle th_rad on the
 * ball (c, R): the brightness-weighted mean over the rays that meet it,
 * whether or not the beam's axis does; 0 when none does. */
static double spot_range(const struct fm_footprint *fp, double th_rad, const double c[3], double R)
{
	double cth = cos(th_rad), sth = sin(th_rad);
	double sum = 0.0, wsum = 0.0;
	for (int k = 0; k < fp->n; k++) {
		double d[3], ci;
		fm_footprint_ray(fp, k, cth, sth, d);
		double t = fm_ray_ball(d, c, R, &ci);
		if (t > 0.0) {
			double w = FM_SPOT_W_FLOOR + (1.0 - FM_SPOT_W_FLOOR) * ci;
			sum += w * t;
			wsum += w;
		}
	}
	return wsum > 0.0 ? sum / wsum : 0.0;
}

/* The fused fit's shift from the beams' footprints: δq = H⁻¹·Σ wᵢ (uᵢ, vᵢ, 1)·eᵢ,
 * with cfit_beam's weights and normal matrix at q (circlefit.c) and eᵢ
 * the distance from the circle q of the point the footprint's mean range
 * puts on beam i, less r'.  That distance, not the range bias times the
 * cosine of the incidence: at the silhouette the footprint pulls the
 * reading near by d, millimetres, along a beam almost tangent to the
 * circle, which moves the point off it by about d²/(2r'), as much there
 * as the linear term d·cosψ; and a beam whose axis passes outside
 * the circle while its footprint meets the sphere (up to the in-plane
 * half-width plus the widening of the nearer cut beyond the tangent) has
 * no range bias at all, only a point outside the circle.  th holds the
 * beams' telegram angles. */
void fm_spot_shift(const double *x, const double *z, const double *th, int n, const double q[3],
                          double R, const struct fm_footprint *fp, double dp[3])
{
	dp[0] = dp[1] = dp[2] = 0.0;
	if (!(q[2] > 0.0) || q[2] > R)
		return;
	double c[3] = {q[0], sqrt(R * R - q[2] * q[2]), q[1]};
	double H[3][3] = {{0}}, g[3] = {0, 0, 0};
	for (int i = 0; i < n; i++) {
		double dx = x[i] - q[0], dz = z[i] - q[1];
		double rho = hypot(dx, dz), pr = hypot(x[i], z[i]);
		if (!(rho > 0.0) || !(pr > 0.0))
			return;
		double uu = dx / rho, vv = dz / rho;
		double cs = (x[i] * uu + z[i] * vv) / pr;
		double w = 1.0 / (cs * cs + CFIT_FLOOR_FRAC * CFIT_FLOOR_FRAC);
		double J[3] = {uu, vv, 1.0};
		double m = spot_range(fp, th[i], c, R), e = 0.0;
		if (m > 0.0)
			e = hypot(-m * cos(th[i]) - q[0], -m * sin(th[i]) - q[1]) - q[2];
		for (int a = 0; a < 3; a++) {
			g[a] += w * J[a] * e;
			for (int b = 0; b < 3; b++)
				H[a][b] += w * J[a] * J[b];
		}
	}
	double s[3];
	if (cfit_solve3(H, g, s) == 0)
		for (int a = 0; a < 3; a++)
			dp[a] = s[a];
}

/*
 * Which beams' footprints straddle a silhouette, and by how much, turns on
 * where the tangent falls between two beams, and the fit cannot tell that:
 * the shift moves the fitted tangent by a good part of a beam.  Turned by
 * less than half a beam, a far sphere's shift changes by millimetres (at
 * 1.8 m and S 45 mm, 0.07°: from +1.7 to +0.1 mm along the line of
 * sight).  So the term is the RMS of spot_shift_at over the phases of
 * both tangents: the model sphere turned about the scanner by
 * FM_SPOT_PHASES fractions of the beam pitch (both tangents move
 * together) and its r' changed by as many (they move apart).
 */
#define FM_SPOT_PHASES 3
void fm_spot_spread(const double *x, const double *z, const double *th, int n, const double q[3],
                    double R, double half_rad, double pitch_rad, double dp[3])
{
	dp[0] = dp[1] = dp[2] = 0.0;
	double D = hypot(q[0], q[1]);
	if (!(half_rad > 0.0) || !(pitch_rad > 0.0) || !(D > q[2]) || !(q[2] > 0.0) || q[2] > R)
		return;
	/* r' that moves each tangent by one beam */
	double dr_beam = pitch_rad * sqrt(D * D - q[2] * q[2]);
	struct fm_footprint fp;
	fm_footprint_init(&fp, half_rad);
	double sq[3] = {0, 0, 0};
	int m = 0;
	for (int a = 0; a < FM_SPOT_PHASES; a++) {
		double phi = pitch_rad * ((a + 0.5) / FM_SPOT_PHASES - 0.5);
		for (int b = 0; b < FM_SPOT_PHASES; b++) {
			double qm[3] = {q[0] * cos(phi) - q[1] * sin(phi), q[0] * sin(phi) + q[1] * cos(phi),
			                q[2] + dr_beam * ((b + 0.5) / FM_SPOT_PHASES - 0.5)};
			if (!(qm[2] > 0.0) || qm[2] > R)
				continue;
			double d[3];
			fm_spot_shift(x, z, th, n, qm, R, &fp, d);
			for (int k = 0; k < 3; k++)
				sq[k] += d[k] * d[k];
			m++;
		}
	}
	for (int k = 0; m && k < 3; k++)
		dp[k] = sqrt(sq[k] / m);
}
