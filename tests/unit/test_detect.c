/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_detect.c — sphere arcs in one scan line (daemon/detect.c): the beam
 * mapping, range decoding rules (scale/offset, codes, echo channel),
 * segmentation against clutter (wall, ground, pole, holes, neighbours),
 * partial occlusion, the measured range noise, the background model,
 * and per-line accuracy against the fit's own covariance.  Scans come
 * from tests/support/scangen.c; the telegram is built in memory, not encoded.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "detect.h"
#include "scangen.h"

#define R_SPHERE 0.075
/* Range quantisation of the device (1 mm at scale 1) as a noise σ. */
#define SIGMA_QUANT_M (0.001 / sqrt(12.0))

static struct lmd_scan scan;
static struct detect_work work;
static struct detect_result res;

static void params_quant(struct detect_params *p)
{
	detect_params_default(p);
	p->sigma_r_m = SIGMA_QUANT_M;
}

/* Fit k of res is (x, z, r) within 4 of its own standard errors plus a
 * 0.1 mm floor (quantisation is not Gaussian). */
static void assert_fit_near(const struct detect_fit *f, double x, double z, double r)
{
	double tx = 4.0 * sqrt(f->cov[0][0]) + 1e-4;
	double tz = 4.0 * sqrt(f->cov[1][1]) + 1e-4;
	double tr = 4.0 * sqrt(f->cov[2][2]) + 1e-4;
	if (fabs(f->xc_m - x) > tx || fabs(f->zc_m - z) > tz || fabs(f->r_m - r) > tr)
		fail_msg("fit (%.5f, %.5f, %.5f) vs truth (%.5f, %.5f, %.5f), tolerances %.2g %.2g %.2g",
		         f->xc_m, f->zc_m, f->r_m, x, z, r, tx, tz, tr);
}

static int run_scene(const struct scangen_scene *sc, const struct detect_params *p)
{
	scangen_scan(sc, NULL, 1, &scan);
	return detect_scan(p, &scan, &work, &res);
}

static void test_beam_mapping(void **state)
{
	(void)state;
	double x, z;
	detect_beam_to_xz(2.0, 90.0, &x, &z); /* straight ahead: −z */
	assert_true(fabs(x) < 1e-12 && fabs(z + 2.0) < 1e-12);
	detect_beam_to_xz(2.0, 0.0, &x, &z); /* right: −x */
	assert_true(fabs(x + 2.0) < 1e-12 && fabs(z) < 1e-12);
	detect_beam_to_xz(2.0, 180.0, &x, &z);
	assert_true(fabs(x - 2.0) < 1e-12 && fabs(z) < 1e-12);
	detect_beam_to_xz(1.0, -5.0, &x, &z);
	assert_true(fabs(x + cos(5.0 * M_PI / 180)) < 1e-12 && fabs(z - sin(5.0 * M_PI / 180)) < 1e-12);
	/* Same as the generator's independent implementation. */
	for (double th = -5.0; th <= 185.0; th += 7.3) {
		double gx, gz;
		scangen_beam_point(3.7, th, &gx, &gz);
		detect_beam_to_xz(3.7, th, &x, &z);
		assert_true(fabs(x - gx) < 1e-12 && fabs(z - gz) < 1e-12);
	}
}

/* One sphere, noiseless apart from the mm quantisation, at 2–6 m, across
 * the field of view and at several plane offsets S. */
static void test_single_sphere_positions(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	const double ranges[] = {2.0, 3.0, 4.0, 5.0, 6.0};
	const double bearings_deg[] = {10.0, 60.0, 90.0, 125.0, 175.0};
	const double s_off[] = {0.0, 0.03, 0.05};
	for (unsigned a = 0; a < 5; a++)
		for (unsigned b = 0; b < 5; b++)
			for (unsigned c = 0; c < 3; c++) {
				struct scangen_scene sc;
				scangen_scene_lms511(&sc);
				double x, z;
				scangen_beam_point(ranges[a], bearings_deg[b], &x, &z);
				scangen_add_sphere(&sc, x, z, R_SPHERE, s_off[c]);
				double rp = sqrt(R_SPHERE * R_SPHERE - s_off[c] * s_off[c]);
				/* The expected beam count, 2·asin(r'/D)/Δθ, less the trimmed ends. */
				double expect = 2.0 * asin(rp / ranges[a]) / (0.1667 * M_PI / 180.0) - 2.0;
				int n = run_scene(&sc, &p);
				if (expect < p.min_points + 1.0) {
					/* At the min_points rule (6 m, r' = 0.056 m: 4.4 beams
					 * expected), found or not by where the tangents fall. */
					assert_true(n <= 1);
					if (n == 1)
						assert_true(res.fit[0].n_points >= p.min_points);
					continue;
				}
				if (n != 1)
					fail_msg("D %.1f bearing %.0f S %.2f: %d fits", ranges[a], bearings_deg[b],
					         s_off[c], n);
				assert_fit_near(&res.fit[0], x, z, rp);
				/* range_m is the distance to the centre. */
				assert_true(fabs(res.fit[0].range_m - hypot(res.fit[0].xc_m, res.fit[0].zc_m)) < 1e-12);
				assert_true(fabs(res.fit[0].n_points - expect) <= 2.0);
				assert_int_equal(res.fit[0].last_beam - res.fit[0].first_beam + 1, res.fit[0].n_points);
			}
}

static void test_scale_offset_applied(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, -0.4, -3.2, R_SPHERE, 0.02);
	assert_int_equal(run_scene(&sc, &p), 1);
	struct detect_fit ref = res.fit[0];
	/* The same ranges in 0.5 mm units with a 100 mm offset. */
	sc.scale = 0.5f;
	sc.offset = 100.0f;
	p.sigma_r_m = 0.0005 / sqrt(12.0);
	assert_int_equal(run_scene(&sc, &p), 1);
	assert_fit_near(&res.fit[0], -0.4, -3.2, sqrt(R_SPHERE * R_SPHERE - 0.02 * 0.02));
	assert_true(fabs(res.fit[0].xc_m - ref.xc_m) < 2e-3);
	/* A scale of 2 read as 1 would halve the ranges: the sphere is found
	 * only where the scale says. */
	sc.scale = 2.0f;
	sc.offset = 0.0f;
	p.sigma_r_m = 0.002 / sqrt(12.0);
	assert_int_equal(run_scene(&sc, &p), 1);
	assert_true(fabs(res.fit[0].zc_m + 3.2) < 0.01);
}

static void test_echo_channel(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, 0.2, -2.5, R_SPHERE, 0.03);
	scangen_scan(&sc, NULL, 1, &scan);
	/* Make the sphere the second echo; the first echo sees a wall. */
	struct lmd_channel sphere = scan.ch16[0];
	memcpy(sphere.content, "DIST2", 6);
	struct scangen_scene wall;
	scangen_scene_lms511(&wall);
	scangen_add_line(&wall, -5, -2.0, 5, -2.0);
	scangen_scan(&wall, NULL, 1, &scan);
	scan.ch16[1] = sphere;
	scan.n_ch16 = 2;

	p.echo = 1;
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 0);
	assert_true(res.n_valid_points > 0);
	p.echo = 2;
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 1);
	assert_fit_near(&res.fit[0], 0.2, -2.5, sqrt(R_SPHERE * R_SPHERE - 0.03 * 0.03));
	p.echo = 3; /* absent */
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 0);
	assert_int_equal(res.n_valid_points, 0);
	assert_int_equal(res.n_beams, 0);
	p.echo = 0; /* nonsense */
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 0);
	p.echo = 9;
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 0);
}

/* Codes below 16, zero, ranges out of [min, max] never become points. */
static void test_invalid_ranges(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	p.min_range_m = 0.0;
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_scan(&sc, NULL, 1, &scan); /* nothing: all 0 */
	struct lmd_channel *c = &scan.ch16[0];
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 0);
	assert_int_equal(res.n_valid_points, 0);
	for (unsigned i = 0; i < c->count; i++)
		c->data[i] = (uint16_t)(i % 16); /* 0 no echo, 1 dazzled, 4..15 reserved */
	detect_scan(&p, &scan, &work, &res);
	assert_int_equal(res.n_valid_points, 0);
	for (unsigned i = 0; i < c->count; i++)
		assert_true(res.range_m[i] == 0.0f);
	for (unsigned i = 0; i < c->count; i++)
		c->data[i] = 16;
	detect_scan(&p, &scan, &work, &res);
	assert_int_equal(res.n_valid_points, (int)c->count);
	assert_true(fabs(res.range_m[7] - 0.016) < 1e-6);
	p.min_range_m = 0.5;
	p.max_range_m = 10.0;
	for (unsigned i = 0; i < c->count; i++)
		c->data[i] = (uint16_t)(i < 400 ? 499 : i < 800 ? 5000 : 10001);
	detect_scan(&p, &scan, &work, &res);
	assert_int_equal(res.n_valid_points, 400);
	/* A NaN scale: no point, no crash. */
	c->scale = NAN;
	detect_scan(&p, &scan, &work, &res);
	assert_int_equal(res.n_valid_points, 0);
	/* No step: every beam on one angle; refused. */
	c->scale = 1.0f;
	c->step_1e4deg = 0;
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 0);
}

/* A dazzled beam inside an arc splits it: the pieces are judged alone. */
static void test_invalid_beam_breaks_segment(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, 0.0, -2.0, R_SPHERE, 0.0);
	scangen_scan(&sc, NULL, 1, &scan);
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 1);
	int mid = (res.fit[0].first_beam + res.fit[0].last_beam) / 2;
	int segs = res.n_segments;
	scan.ch16[0].data[mid] = 1;
	detect_scan(&p, &scan, &work, &res);
	assert_int_equal(res.n_segments, segs + 1);
	for (int i = 0; i < res.n_fits; i++)
		assert_true(res.fit[i].last_beam < mid || res.fit[i].first_beam > mid);
}

/* Walls and ground alone give no fit; a sphere in front of each is found
 * once and where it is. */
static void test_clutter(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;

	scangen_scene_lms511(&sc);
	scangen_add_line(&sc, -6, -4.0, 6, -4.0);  /* wall across */
	scangen_add_line(&sc, -3.0, 2, -3.0, -6);  /* wall along the side */
	assert_int_equal(run_scene(&sc, &p), 0);

	scangen_add_sphere(&sc, 0.5, -3.6, R_SPHERE, 0.03); /* 0.33 m before the wall */
	assert_int_equal(run_scene(&sc, &p), 1);
	assert_fit_near(&res.fit[0], 0.5, -3.6, sqrt(R_SPHERE * R_SPHERE - 0.03 * 0.03));

	/* Ground in a tilted scan plane: a line running away from the scanner
	 * meets the sphere's support. */
	scangen_scene_lms511(&sc);
	scangen_add_line(&sc, 2.0, 0.0, -1.5, -8.0);
	assert_int_equal(run_scene(&sc, &p), 0);
	scangen_add_sphere(&sc, 0.2, -3.0, R_SPHERE, 0.04);
	assert_int_equal(run_scene(&sc, &p), 1);
	assert_fit_near(&res.fit[0], 0.2, -3.0, sqrt(R_SPHERE * R_SPHERE - 0.04 * 0.04));
}

/* Two spheres side by side (0.25 m between centres) and a sphere with a
 * pole beside it: each its own fit. */
static void test_neighbours(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, -0.125, -3.0, R_SPHERE, 0.02);
	scangen_add_sphere(&sc, 0.125, -3.0, R_SPHERE, 0.04);
	scangen_add_line(&sc, -6, -5.0, 6, -5.0);
	assert_int_equal(run_scene(&sc, &p), 2);
	/* Beams run from −x (right) to +x: the fits come in beam order. */
	assert_fit_near(&res.fit[0], -0.125, -3.0, sqrt(R_SPHERE * R_SPHERE - 0.02 * 0.02));
	assert_fit_near(&res.fit[1], 0.125, -3.0, sqrt(R_SPHERE * R_SPHERE - 0.04 * 0.04));
}

/*
 * The pole decision (detect.c header): a 0.05 m pole is a circle of radius
 * 0.05 <= R and is reported as a fit; the tracker grades it "arc too
 * short" (S = 0.056 m > s_max_good) and the solver matches no survey point
 * to it.  A thick post (0.15 m radius, > R + tolerance) is rejected.
 */
static void test_pole(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_pole(&sc, 1.2, -3.0);
	scangen_add_line(&sc, -6, -5.0, 6, -5.0);
	assert_int_equal(run_scene(&sc, &p), 1);
	assert_fit_near(&res.fit[0], 1.2, -3.0, SCANGEN_POLE_RADIUS_M);

	scangen_scene_lms511(&sc);
	scangen_add_circle(&sc, 1.2, -3.0, 0.15);
	scangen_add_line(&sc, -6, -5.0, 6, -5.0);
	assert_int_equal(run_scene(&sc, &p), 0);
	assert_true(res.n_candidates == 0 || res.n_rejected == res.n_candidates);
}

/* A gap in a near wall shows a piece of a far wall: that piece is behind
 * its neighbours (a hole, not an object) and is no candidate; a sphere seen
 * through the gap is partly hidden and is not one either. */
static void test_hole_not_object(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_line(&sc, -4, -2.0, -0.03, -2.0); /* a 0.06 m gap: ±0.86° */
	scangen_add_line(&sc, 0.03, -2.0, 4, -2.0);
	scangen_add_line(&sc, -8, -5.0, 8, -5.0);
	assert_int_equal(run_scene(&sc, &p), 0);
	assert_int_equal(res.n_candidates, 0);
	/* A sphere behind the gap, wider than it (±1.07° at 4 m). */
	scangen_add_sphere(&sc, 0.0, -4.0, R_SPHERE, 0.0);
	assert_int_equal(run_scene(&sc, &p), 0);
	/* Brought in front of the wall, the same sphere is found. */
	sc.circle[0].z_m = -1.6;
	assert_int_equal(run_scene(&sc, &p), 1);
}

/* A sphere partly hidden by a nearer post: fitted from the beams that see
 * it, the hidden end says so, the centre is the sphere's. */
static void test_partial_occlusion(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	double S = 0.02, rp = sqrt(R_SPHERE * R_SPHERE - S * S);
	scangen_add_sphere(&sc, 0.0, -3.0, R_SPHERE, S);
	/* a 20 mm post 0.4 m nearer, over the sphere's −x half (beams run from
	 * −x to +x, so it hides the arc's first end) */
	scangen_add_circle(&sc, -0.04, -2.6, 0.02);
	scangen_add_line(&sc, -6, -5.0, 6, -5.0);
	detect_work_init(&work);
	assert_int_equal(run_scene(&sc, &p), 1);
	const struct detect_fit *f = &res.fit[0];
	assert_fit_near(f, 0.0, -3.0, rp);
	assert_int_equal(f->occl_first, 1);
	assert_int_equal(f->occl_last, 0);
	/* fewer beams than the whole arc (2·asin(r'/D) = 2.7° = 16 beams) */
	assert_true(f->n_points < 12);
	/* a sphere between two posts, both ends hidden: no candidate */
	scangen_add_circle(&sc, 0.05, -2.6, 0.02);
	assert_int_equal(run_scene(&sc, &p), 0);
}

/* σ_r is measured from the stream (median |Δr| of every beam between
 * consecutive scans) and replaces the configured value in the gates. */
static void test_measured_noise(void **state)
{
	(void)state;
	struct detect_params p;
	detect_params_default(&p);        /* assumes 7 mm */
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	sc.sigma_r_m = 0.004;
	scangen_add_line(&sc, -6, -5.0, 6, -5.0);
	scangen_add_line(&sc, -10, 0.8, -3.0, -8.0);
	scangen_add_sphere(&sc, 0.3, -3.0, R_SPHERE, 0.03);
	struct scangen_rng g;
	scangen_rng_seed(&g, 3);
	detect_work_init(&work);
	for (int k = 0; k < 40; k++) {
		scangen_scan(&sc, &g, (uint16_t)k, &scan);
		detect_scan(&p, &scan, &work, &res);
		if (k < 31)
			assert_int_equal(res.noise_measured, 0);   /* the first estimate at 32 scans */
	}
	assert_int_equal(res.noise_measured, 1);
	/* the Gaussian noise plus the 1 mm rounding of each reading */
	double want = sqrt(0.004 * 0.004 + 1e-6 / 12.0);
	if (fabs(res.sigma_r_m / want - 1.0) > 0.05)
		fail_msg("measured sigma_r %.2f mm, want %.2f mm", res.sigma_r_m * 1e3, want * 1e3);
	assert_int_equal(res.n_fits, 1);
	/* switched off, the configured value stays */
	p.measure_noise = 0;
	detect_scan(&p, &scan, &work, &res);
	assert_true(res.sigma_r_m == 0.007 && res.noise_measured == 0);
}

/* The background: a sphere put in front of a room seen before is
 * foreground in every beam; one there from the first scan is not. */
static void test_background(void **state)
{
	(void)state;
	struct detect_params p;
	detect_params_default(&p);
	struct scangen_scene room, placed;
	scangen_scene_lms511(&room);
	room.sigma_r_m = 0.005;
	scangen_add_line(&room, -6, -5.0, 6, -5.0);
	placed = room;
	scangen_add_sphere(&placed, 0.3, -3.0, R_SPHERE, 0.03);
	struct scangen_rng g;
	scangen_rng_seed(&g, 4);
	detect_work_init(&work);
	for (int k = 0; k < 5; k++) {
		scangen_scan(&room, &g, (uint16_t)k, &scan);
		detect_scan(&p, &scan, &work, &res);
	}
	for (int k = 5; k < 60; k++) {
		scangen_scan(&placed, &g, (uint16_t)k, &scan);
		detect_scan(&p, &scan, &work, &res);
		assert_int_equal(res.n_fits, 1);
		assert_true(res.fit[0].fg_frac == 1.0);
	}
	/* a new stream with the sphere already there */
	detect_work_init(&work);
	for (int k = 0; k < 60; k++) {
		scangen_scan(&placed, &g, (uint16_t)k, &scan);
		detect_scan(&p, &scan, &work, &res);
		assert_int_equal(res.n_fits, 1);
		assert_true(res.fit[0].fg_frac < 0.2);
	}
	/* it goes, the wall behind it is seen again (for three updates of each
	 * beam: 12 scans); put back, it is in front */
	for (int k = 60; k < 75; k++) {
		scangen_scan(&room, &g, (uint16_t)k, &scan);
		detect_scan(&p, &scan, &work, &res);
	}
	scangen_scan(&placed, &g, 75, &scan);
	detect_scan(&p, &scan, &work, &res);
	assert_int_equal(res.n_fits, 1);
	assert_true(res.fit[0].fg_frac == 1.0);
}

/* Alternating telegram geometries: the cached beam table follows. */
static void test_table_cache(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene a, b;
	scangen_scene_lms511(&a);
	scangen_add_sphere(&a, 0.3, -3.0, R_SPHERE, 0.02);
	b = a;
	b.start_1e4deg = -45000; /* 0.5° later, interlaced-style shift */
	b.step_1e4deg = 3333;
	b.count = 571;
	detect_work_init(&work);
	for (int k = 0; k < 4; k++) {
		const struct scangen_scene *sc = (k % 2) ? &b : &a;
		struct detect_params q = p;
		assert_int_equal(run_scene(sc, &q), 1);
		assert_fit_near(&res.fit[0], 0.3, -3.0, sqrt(R_SPHERE * R_SPHERE - 0.02 * 0.02));
		assert_int_equal(res.n_beams, sc->count);
		assert_int_equal(res.start_1e4deg, sc->start_1e4deg);
	}
	/* Garbage in the work area is never taken for a table. */
	memset(&work, 0xA5, sizeof work);
	assert_int_equal(run_scene(&a, &p), 1);
	assert_fit_near(&res.fit[0], 0.3, -3.0, sqrt(R_SPHERE * R_SPHERE - 0.02 * 0.02));
}

/*
 * With the LMS511's σ_r = 7 mm one line's fit is noisy; what must hold is
 * that the detector finds the sphere in nearly every line and that the
 * per-line errors are what the fit's covariance says.  500 lines at 3 m:
 * ≥ 98 % detected; the central 90 % of x errors within ±1.645·σ·1.3
 * (a 30 % allowance for the nonlinearity of a 7 mm noise on a 69 mm arc).
 */
static void test_noisy_lines(void **state)
{
	(void)state;
	struct detect_params p;
	detect_params_default(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, 0.4, -3.0, R_SPHERE, 0.03);
	scangen_add_line(&sc, -6, -4.0, 6, -4.0);
	struct scangen_rng g;
	scangen_rng_seed(&g, 7);
	enum { LINES = 500 };
	int found = 0, inside = 0, spurious = 0;
	for (int k = 0; k < LINES; k++) {
		scangen_scan(&sc, &g, (uint16_t)k, &scan);
		int n = detect_scan(&p, &scan, &work, &res);
		for (int i = 0; i < n; i++) {
			const struct detect_fit *f = &res.fit[i];
			if (hypot(f->xc_m - 0.4, f->zc_m + 3.0) > 0.1) {
				spurious++;
				continue;
			}
			found++;
			if (fabs(f->xc_m - 0.4) <= 1.645 * 1.3 * sqrt(f->cov[0][0]))
				inside++;
		}
	}
	assert_true(found >= 0.98 * LINES);
	assert_int_equal(spurious, 0);
	assert_true(inside >= 0.9 * found);
}

/* Mixed pixels: the end beams of an arc read between the sphere and what
 * is behind it.  Trimmed (default), the fit is unaffected; fitted, they
 * pull it off by millimetres — the test would see an untrimmed arc. */
static void test_mixed_end_pixels(void **state)
{
	(void)state;
	struct detect_params p;
	params_quant(&p);
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	scangen_add_sphere(&sc, 0.3, -2.5, R_SPHERE, 0.03);
	scangen_add_line(&sc, -6, -2.9, 6, -2.9);
	double rp = sqrt(R_SPHERE * R_SPHERE - 0.03 * 0.03);
	scangen_scan(&sc, NULL, 1, &scan);
	/* The sphere's beams: nearer than the wall. */
	int b0 = -1, b1 = -1;
	for (int i = 0; i < scan.ch16[0].count; i++) {
		double th = scangen_theta_deg(&sc, (unsigned)i);
		double x, z;
		scangen_beam_point(scan.ch16[0].data[i] / 1000.0, th, &x, &z);
		if (scan.ch16[0].data[i] > 0 && z > -2.85) {
			if (b0 < 0)
				b0 = i;
			b1 = i;
		}
	}
	assert_true(b0 > 0 && b1 - b0 > 8);
	scan.ch16[0].data[b0] += 20; /* 20 mm behind: stays in the segment */
	scan.ch16[0].data[b1] += 20;
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 1);
	assert_fit_near(&res.fit[0], 0.3, -2.5, rp);
	assert_true(res.fit[0].first_beam > b0 && res.fit[0].last_beam < b1);
	p.trim_end_beams = 0;
	p.rms_factor = 1e3; /* let the distorted fit through, to see it */
	assert_int_equal(detect_scan(&p, &scan, &work, &res), 1);
	assert_int_equal(res.fit[0].first_beam, b0);
	assert_int_equal(res.fit[0].last_beam, b1);
	assert_true(fabs(res.fit[0].r_m - rp) > 0.002 || fabs(res.fit[0].zc_m + 2.5) > 0.002);
}

/* Garbage telegrams (random values, scales, offsets, geometry, counts
 * beyond capacity): no crash, every fit finite and inside the gates. */
static void test_garbage(void **state)
{
	(void)state;
	struct detect_params p;
	detect_params_default(&p);
	struct scangen_rng g;
	scangen_rng_seed(&g, 2024);
	const float scales[] = {1.0f, 0.1f, 2.0f, -1.0f, 0.0f, 1e30f, NAN, INFINITY};
	for (int k = 0; k < 400; k++) {
		memset(&scan, 0, sizeof scan);
		scan.n_ch16 = (uint16_t)(k % 7 == 0 ? 60000 : 1 + k % 3); /* absurd counts too */
		for (int c = 0; c < LMD_MAX_CH16; c++) {
			struct lmd_channel *ch = &scan.ch16[c];
			memcpy(ch->content, c == 0 ? "DIST1" : "RSSI1", 6);
			ch->scale = scales[(k + c) % 8];
			ch->offset = (float)((scangen_uniform(&g) - 0.5) * 2000.0);
			ch->start_1e4deg = (int32_t)((scangen_uniform(&g) - 0.5) * 7.2e6);
			ch->step_1e4deg = (uint16_t)(scangen_uniform(&g) * 65535.0);
			ch->count = (uint16_t)(scangen_uniform(&g) * 65535.0);
			int mode = k % 4;
			for (int i = 0; i < LMD_MAX_POINTS; i++) {
				double u = scangen_uniform(&g);
				ch->data[i] = mode == 0 ? (uint16_t)(u * 65535.0)
				              : mode == 1 ? (uint16_t)(3000 + 20.0 * scangen_gauss(&g))
				              : mode == 2 ? (uint16_t)(i % 2 ? 3000 : 3200)
				                          : (uint16_t)(2000 + 30.0 * sin(i * 0.3) + u * 10.0);
			}
		}
		int n = detect_scan(&p, &scan, &work, &res);
		assert_true(n >= 0 && n <= DETECT_MAX_FITS);
		assert_int_equal(n, res.n_fits);
		assert_true(res.n_beams >= 0 && res.n_beams <= LMD_MAX_POINTS);
		for (int i = 0; i < n; i++) {
			const struct detect_fit *f = &res.fit[i];
			assert_true(isfinite(f->xc_m) && isfinite(f->zc_m) && isfinite(f->r_m));
			assert_true(f->r_m > 0.0 && f->r_m < 0.2);
			assert_true(f->n_points >= p.min_points);
			assert_true(f->first_beam >= 0 && f->last_beam < res.n_beams);
			assert_true(isfinite(f->cov[0][0]) && f->cov[0][0] >= 0.0);
		}
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_beam_mapping),
		cmocka_unit_test(test_single_sphere_positions),
		cmocka_unit_test(test_scale_offset_applied),
		cmocka_unit_test(test_echo_channel),
		cmocka_unit_test(test_invalid_ranges),
		cmocka_unit_test(test_invalid_beam_breaks_segment),
		cmocka_unit_test(test_clutter),
		cmocka_unit_test(test_neighbours),
		cmocka_unit_test(test_pole),
		cmocka_unit_test(test_hole_not_object),
		cmocka_unit_test(test_partial_occlusion),
		cmocka_unit_test(test_measured_noise),
		cmocka_unit_test(test_background),
		cmocka_unit_test(test_table_cache),
		cmocka_unit_test(test_noisy_lines),
		cmocka_unit_test(test_mixed_end_pixels),
		cmocka_unit_test(test_garbage),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
