/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_sim_scan.c — the simulator's ray casting and scan telegrams: exact
 * sphere arcs, ground ranges, second echoes (behind a glass pane too, and a
 * pane in the demo scene), the pose transform of a roof
 * scanner, header fields and counter/tick wrap, noise statistics and
 * determinism, and a scan the telegram cannot carry named as such.
 * Telegrams are checked through the real proto decoder.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "cola.h"
#include "lmd.h"
#include "sim_device.h"
#include "sim_raycast.h"
#include "sim_scan.h"
#include "sim_scene.h"

static struct sim_scene sc;
static struct sim_device dev;
static struct lmd_scan dec;
static uint8_t frame[COLA_MAX_FRAME];

static void load(const char *path)
{
	char err[512];
	int rc = sim_scene_load(path, &sc, err, sizeof err);
	if (rc)
		print_error("%s\n", err);
	assert_int_equal(rc, 0);
}

/* Next streamed scan of dev, decoded. */
static void next_decoded(void)
{
	ssize_t n = sim_dev_next_scan(&dev, 1, frame, sizeof frame);
	assert_true(n > (ssize_t)COLA_OVERHEAD);
	struct cola_deframer *d = test_malloc(sizeof *d);
	cola_deframer_init(d);
	assert_int_equal(cola_deframer_feed(d, frame, (size_t)n), (size_t)n);
	const uint8_t *p;
	size_t len;
	assert_int_equal(cola_deframer_next(d, &p, &len), 1);
	const char *why = NULL;
	int rc = lmd_decode(p, len, &dec, &why);
	if (rc)
		print_error("lmd_decode: %s\n", why);
	assert_int_equal(rc, 0);
	test_free(d);
}

static void start_streaming(uint64_t seed)
{
	sim_dev_init(&dev, &sc, seed, 0);
	dev.subscribed = 1;
}

static void test_header_fields(void **state)
{
	(void)state;
	load("tests/data/scenes/one_sphere.yaml");
	start_streaming(1);
	next_decoded();
	assert_int_equal(dec.is_poll_answer, 0);
	assert_int_equal(dec.version, 0);
	assert_int_equal(dec.device_number, 1);
	assert_int_equal(dec.serial_number, 18110550);
	assert_int_equal(dec.device_status[0], 0);
	assert_int_equal(dec.device_status[1], 0);
	assert_int_equal(dec.telegram_counter, 65530);
	assert_int_equal(dec.scan_counter, 100);
	/* the scene's first tick, give or take the device's tick jitter */
	assert_true(dec.gen_tick_us >= 4294900000u - 100u && dec.gen_tick_us <= 4294900000u + 100u);
	assert_int_equal((uint32_t)(dec.tx_tick_us - dec.gen_tick_us), 40500);
	assert_int_equal(dec.scan_freq_hz100, 2500);
	assert_int_equal(dec.meas_freq_100hz, 540);
	assert_int_equal(dec.n_encoders, 0);
	assert_int_equal(dec.n_ch16, 2);   /* DIST1, DIST2 */
	assert_int_equal(dec.n_ch8, 2);    /* RSSI1, RSSI2 */
	const struct lmd_channel *c = lmd_channel(&dec, "DIST1");
	assert_non_null(c);
	assert_true(c->scale == 1.0f && c->offset == 0.0f);
	assert_int_equal(c->start_1e4deg, -50000);
	assert_int_equal(c->step_1e4deg, 1667);
	assert_int_equal(c->count, 1141);
	assert_non_null(lmd_channel(&dec, "DIST2"));
	assert_non_null(lmd_channel(&dec, "RSSI1"));
	assert_int_equal(dec.has_time, 1);
	assert_int_equal(dec.time.year, 1970);
	assert_int_equal(dec.has_position + dec.has_name + dec.has_comment + dec.has_event, 0);
}

static void test_counter_and_tick_wrap(void **state)
{
	(void)state;
	load("tests/data/scenes/one_sphere.yaml");
	start_streaming(1);
	uint16_t tc[10], sc_[10];
	uint32_t tick[10];
	for (int i = 0; i < 10; i++) {
		next_decoded();
		tc[i] = dec.telegram_counter;
		sc_[i] = dec.scan_counter;
		tick[i] = dec.gen_tick_us;
	}
	for (int i = 1; i < 10; i++) {
		assert_int_equal((uint16_t)(tc[i] - tc[i - 1]), 1);
		assert_int_equal((uint16_t)(sc_[i] - sc_[i - 1]), 1);
		/* the period, with up to ±0.2 ms of jitter (REC-0302) */
		uint32_t step = tick[i] - tick[i - 1];
		assert_true(step >= 40000 - 200 && step <= 40000 + 200);
	}
	assert_int_equal(tc[6], 0);                      /* 65530 + 6 wraps */
	assert_true(tick[2] < tick[1]);                  /* 2^32 µs wrap */
	int32_t off = (int32_t)(tick[2] - (uint32_t)(4294900000ull + 80000ull));
	assert_true(off >= -100 && off <= 100);
}

/* Beam i of channel c as a scanner-frame point (docs/method.md §2). */
static void beam_point(const struct lmd_channel *c, unsigned i, double *x, double *z)
{
	double th = lmd_angle_deg(c, i) * M_PI / 180.0;
	double r = (c->data[i] * c->scale + c->offset) / 1000.0;
	*x = -r * cos(th);
	*z = -r * sin(th);
}

static void test_sphere_arc_on_circle(void **state)
{
	(void)state;
	load("tests/data/scenes/one_sphere.yaml");
	start_streaming(1);
	next_decoded();
	const double R = 0.075, S = 0.030, cx = 0.4, cz = -3.0;
	const double rc = sqrt(R * R - S * S);
	const struct lmd_channel *d1 = lmd_channel(&dec, "DIST1");
	const struct lmd_channel *d2 = lmd_channel(&dec, "DIST2");
	unsigned on_arc = 0;
	double worst_mm = 0;
	for (unsigned i = 0; i < d1->count; i++) {
		if (d1->data[i] == 0 || d1->data[i] > 4000)
			continue;            /* the ground is 5 m and more away */
		double x, z;
		beam_point(d1, i, &x, &z);
		double e = fabs(hypot(x - cx, z - cz) - rc) * 1000.0;
		if (e > worst_mm)
			worst_mm = e;
		on_arc++;
		/* behind the sphere: the ground, z = -5, as the second echo */
		double th = lmd_angle_deg(d2, i) * M_PI / 180.0;
		assert_true(fabs(d2->data[i] / 1000.0 - 5.0 / sin(th)) <= 0.0005 + 1e-9);
	}
	/* 1 mm range quantisation moves a point by at most 0.5 mm. */
	assert_true(worst_mm <= 0.5 + 1e-6);
	/* A cut circle of r' = 68.7 mm at 3.03 m spans 2·asin(r'/D) = 2.60°,
	 * 15.6 beams of 0.1667° (docs/method.md §4). */
	assert_true(on_arc >= 15 && on_arc <= 17);

	/* The exact cast, before quantisation: on the circle to < 0.1 µm. */
	unsigned exact = 0;
	for (unsigned i = 0; i < d1->count; i++) {
		double th_deg = lmd_angle_deg(d1, i);
		struct sim_hit h[2];
		int n = sim_ray_cast_beam(&sc, 0.0, th_deg, h, 2);
		if (n < 1 || h[0].kind != SIM_HIT_SPHERE)
			continue;
		double th = th_deg * M_PI / 180.0;
		double x = -h[0].range_m * cos(th), z = -h[0].range_m * sin(th);
		assert_true(fabs(hypot(x - cx, z - cz) - rc) < 1e-7);
		exact++;
	}
	assert_int_equal(exact, on_arc);
}

static void test_flat_ground(void **state)
{
	(void)state;
	load("tests/data/scenes/flat_ground.yaml");
	start_streaming(1);
	next_decoded();
	assert_int_equal(dec.scan_freq_hz100, 5000);
	assert_int_equal(dec.meas_freq_100hz, 360);   /* 50 Hz · 360° / 0.5° */
	assert_int_equal(dec.n_ch16, 2);              /* DIST1 + 16-bit RSSI1 */
	assert_int_equal(dec.n_ch8, 0);
	const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
	const struct lmd_channel *r = lmd_channel(&dec, "RSSI1");
	assert_non_null(r);
	assert_int_equal(d->count, 381);
	assert_int_equal(d->step_1e4deg, 5000);
	unsigned valid = 0;
	for (unsigned i = 0; i < d->count; i++) {
		double th = lmd_angle_deg(d, i) * M_PI / 180.0;
		double truth_m = sin(th) > 0 ? 2.0 / sin(th) : INFINITY;
		/* no echo within 80 m, or beyond what uint16 mm at scale 1.0 can
		 * carry (65.535 m): DIST 0 */
		if (truth_m > 65.535) {
			assert_int_equal(d->data[i], 0);
			assert_int_equal(r->data[i], 0);
			continue;
		}
		valid++;
		assert_true(fabs(d->data[i] / 1000.0 - truth_m) <= 0.0005 + 1e-9);
		assert_true(r->data[i] > 255);      /* 16-bit scale */
	}
	/* sin θ ≥ 2/65.535 <=> 1.75° <= θ <= 178.25°: 2.0° … 178.0° at 0.5°. */
	assert_int_equal(valid, 353);
}

static void test_roof_scanner_negative_side(void **state)
{
	(void)state;
	load("tests/data/scenes/roof_scanner.yaml");
	const struct sim_pose *vTs = &sc.scanner.vehicle_T_scanner;
	/* The scan plane is vertical: its normal (scanner y) is horizontal. */
	double ny[3];
	sim_pose_rotate(vTs, (const double[3]){ 0, 1, 0 }, ny);
	assert_true(fabs(ny[2]) < 1e-12);
	const double want_y_s[3] = { -0.030, -0.025, -0.040 };
	const double when_s[3] = { 5, 17, 29 };
	for (int k = 0; k < 3; k++) {
		const struct sim_sphere *sp = &sc.spheres[k];
		/* centre in the scanner frame: R^T (c - t) */
		double d[3] = { sp->centre_m[0] - vTs->t[0], sp->centre_m[1] - vTs->t[1],
		                sp->centre_m[2] - vTs->t[2] };
		double ys = vTs->R[0][1] * d[0] + vTs->R[1][1] * d[1] + vTs->R[2][1] * d[2];
		assert_true(fabs(ys - want_y_s[k]) < 2e-6);
		unsigned hits = 0;
		for (unsigned i = 0; i < 1141; i++) {
			double th = -5.0 + i * 0.1667;
			struct sim_hit h[1];
			if (sim_ray_cast_beam(&sc, when_s[k], th, h, 1) != 1 || h[0].kind != SIM_HIT_SPHERE)
				continue;
			assert_int_equal(h[0].index, k);     /* only the sphere in place */
			double p_s[3], p_v[3];
			sim_beam_dir_scanner(th, p_s);
			for (int j = 0; j < 3; j++)
				p_s[j] *= h[0].range_m;
			sim_pose_apply(vTs, p_s, p_v);
			double dist = sqrt((p_v[0] - sp->centre_m[0]) * (p_v[0] - sp->centre_m[0]) +
			                   (p_v[1] - sp->centre_m[1]) * (p_v[1] - sp->centre_m[1]) +
			                   (p_v[2] - sp->centre_m[2]) * (p_v[2] - sp->centre_m[2]));
			assert_true(fabs(dist - sp->radius_m) < 1e-9);
			hits++;
		}
		assert_true(hits >= 8);
	}
	/* Between placements no sphere is in view. */
	for (unsigned i = 0; i < 1141; i++) {
		struct sim_hit h[1];
		if (sim_ray_cast_beam(&sc, 11.0, -5.0 + i * 0.1667, h, 1) == 1)
			assert_int_not_equal(h[0].kind, SIM_HIT_SPHERE);
	}
}

static void test_range_noise_statistics(void **state)
{
	(void)state;
	load("tests/data/scenes/flat_ground.yaml");
	sc.scanner.sigma_r_m = 0.007;
	start_streaming(7);
	double sum = 0, sum2 = 0;
	unsigned n = 0;
	for (int s = 0; s < 40; s++) {
		next_decoded();
		const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
		for (unsigned i = 0; i < d->count; i++) {
			double th = lmd_angle_deg(d, i) * M_PI / 180.0;
			if (d->data[i] == 0 || sin(th) < 0.1)
				continue;
			double e = d->data[i] / 1000.0 - 2.0 / sin(th);
			sum += e;
			sum2 += e * e;
			n++;
		}
	}
	double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
	/* n ≈ 13 000: the mean is within 4σ/√n = 0.25 mm of 0; the standard
	 * deviation (with 1 mm quantisation, +0.3 %) within 4·σ/√(2n) = 2.5 %. */
	assert_true(n > 12000);
	assert_true(fabs(mean) < 4 * 0.007 / sqrt(n));
	assert_true(fabs(sd - 0.007) < 4 * 0.007 / sqrt(2.0 * n) + 0.007 * 0.003);
}

static void test_systematic_errors(void **state)
{
	(void)state;
	load("tests/data/scenes/flat_ground.yaml");
	sc.scanner.range_scale = 1.002;     /* 2 mm per metre */
	sc.scanner.range_bias_m = -0.025;   /* the data sheet's systematic ±25 mm */
	start_streaming(1);
	next_decoded();
	const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
	unsigned valid = 0;
	for (unsigned i = 0; i < d->count; i++) {
		double th = lmd_angle_deg(d, i) * M_PI / 180.0;
		if (d->data[i] == 0)
			continue;
		double want = 1.002 * (2.0 / sin(th)) - 0.025;
		assert_true(fabs(d->data[i] / 1000.0 - want) <= 0.0005 + 1e-9);
		valid++;
	}
	assert_true(valid > 300);
}

static void test_dropouts(void **state)
{
	(void)state;
	load("tests/data/scenes/flat_ground.yaml");
	sc.scanner.dropout_p = 0.3;
	start_streaming(1);
	unsigned n = 0, dropped = 0;
	for (int s = 0; s < 20; s++) {
		next_decoded();
		const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
		for (unsigned i = 0; i < d->count; i++) {
			double th = lmd_angle_deg(d, i) * M_PI / 180.0;
			if (sin(th) < 0.1)
				continue;           /* beams that always reach the ground */
			n++;
			dropped += d->data[i] == 0;
		}
	}
	double f = (double)dropped / n, sd = sqrt(0.3 * 0.7 / n);
	assert_true(fabs(f - 0.3) < 4 * sd);
}

static void test_tx_jitter(void **state)
{
	(void)state;
	load("tests/data/scenes/one_sphere.yaml");
	sc.scanner.tx_jitter_us = 400;
	start_streaming(1);
	uint32_t lo = UINT32_MAX, hi = 0;
	for (int s = 0; s < 200; s++) {
		next_decoded();
		uint32_t dt = dec.tx_tick_us - dec.gen_tick_us;
		lo = dt < lo ? dt : lo;
		hi = dt > hi ? dt : hi;
	}
	assert_true(lo >= 40100 && hi <= 40900);
	assert_true(hi - lo > 600);   /* 200 uniform draws span most of the 800 µs */
}

/* Beams of DIST1 nearer than limit_mm: first and last index, count. */
static unsigned near_beams(const struct lmd_channel *d, unsigned limit_mm, unsigned *first,
                           unsigned *last)
{
	unsigned n = 0;
	for (unsigned i = 0; i < d->count; i++)
		if (d->data[i] && d->data[i] < limit_mm) {
			if (!n)
				*first = i;
			*last = i;
			n++;
		}
	return n;
}

static void test_spot_footprint(void **state)
{
	(void)state;
	load("tests/data/scenes/one_sphere.yaml");   /* noiseless, two echoes */
	start_streaming(1);
	next_decoded();
	unsigned f0 = 0, l0 = 0, f1 = 0, l1 = 0;
	unsigned thin = near_beams(lmd_channel(&dec, "DIST1"), 4000, &f0, &l0);
	sc.scanner.spot_mrad = 5.0;                   /* the LMS511's divergence */
	start_streaming(1);
	next_decoded();
	const struct lmd_channel *d1 = lmd_channel(&dec, "DIST1");
	const struct lmd_channel *d2 = lmd_channel(&dec, "DIST2");
	const struct lmd_channel *r1 = lmd_channel(&dec, "RSSI1");
	unsigned wide = near_beams(d1, 4000, &f1, &l1);
	/* a 5 mrad spot is 15 mm wide at 3 m, 1.7 beam spacings of 8.7 mm:
	 * the arc grows by about one beam at each end */
	if (!(wide >= thin + 1 && wide <= thin + 4))
		print_error("thin %u wide %u\n", thin, wide);
	assert_true(wide >= thin + 1 && wide <= thin + 4);
	/* end beams: part of the light passes the sphere to the ground (z = -5,
	 * 2 m behind: a separate echo) and the sphere echo is dimmer */
	unsigned mid = (f1 + l1) / 2;
	assert_true(d2->data[f1] > 4900 && d2->data[l1] > 4900);
	assert_true(r1->data[f1] < r1->data[mid] && r1->data[l1] < r1->data[mid]);
	/* inside the arc the light stops at the sphere: no second echo, and
	 * the points stay on the cut circle (curvature across the footprint
	 * adds < 0.3 mm to the 0.5 mm quantisation) */
	const double rc = sqrt(0.075 * 0.075 - 0.030 * 0.030);
	for (unsigned i = f1 + 2; i + 2 <= l1; i++) {
		assert_int_equal(d2->data[i], 0);
		double x, z;
		beam_point(d1, i, &x, &z);
		assert_true(fabs(hypot(x - 0.4, z + 3.0) - rc) < 0.0008);
	}
}

static void test_spot_mixed_pixels(void **state)
{
	(void)state;
	/* A sphere 0.2 m in front of a wall: the pulse cannot separate the
	 * two at the arc ends, the device reports a range in between. */
	const char *text =
		"scanner: {pose: [0, 0, 0, 0, 0, 0], sigma_r_m: 0, spot_mrad: 5, rssi: none}\n"
		"spheres: [{id: S, centre_m: [0, 0.03, -3.0]}]\n"
		"planes: [{name: wall, point: [0, 0, -3.2], normal: [0, 0, 1]}]\n";
	char err[256];
	assert_int_equal(sim_scene_parse("mixed.yaml", text, strlen(text), &sc, err, sizeof err), 0);
	unsigned mixed = 0;
	for (int pass = 0; pass < 2; pass++) {
		sc.scanner.spot_mrad = pass ? 5.0 : 0.0;
		start_streaming(1);
		next_decoded();
		const struct lmd_channel *d = lmd_channel(&dec, "DIST1");
		unsigned between = 0;
		for (unsigned i = 0; i < d->count; i++) {
			double th_deg = lmd_angle_deg(d, i), th = th_deg * M_PI / 180.0;
			if (d->data[i] == 0 || sin(th) < 0.9)
				continue;
			double wall_m = 3.2 / sin(th);
			/* the thin beam's sphere range, if it hits the sphere */
			struct sim_hit h[1];
			sc.scanner.spot_mrad = 0.0;
			int n = sim_ray_cast_beam(&sc, 0.0, th_deg, h, 1);
			sc.scanner.spot_mrad = pass ? 5.0 : 0.0;
			double r = d->data[i] / 1000.0;
			int on_sphere = n == 1 && h[0].kind == SIM_HIT_SPHERE && fabs(r - h[0].range_m) < 0.002;
			int on_wall = fabs(r - wall_m) < 0.002;
			if (!on_sphere && !on_wall)
				between++;
		}
		if (pass == 0)
			assert_int_equal(between, 0);   /* a thin beam sees one or the other */
		else
			mixed = between;
	}
	assert_true(mixed >= 2 && mixed <= 6);    /* the end beams of the arc */
}

/* A glass pane 1.2 m below a scanner looking down at a sphere 3 m away and
 * the ground at 5 m: echo 1 is the pane on every downward beam, echo 2 the
 * sphere where the beam meets it, else the ground. */
static void glass_scene(const char *transmit)
{
	char text[512];
	snprintf(text, sizeof text,
	         "scanner: {pose: [0, 0, 0, 0, 0, 0], sigma_r_m: 0.007, spot_mrad: 5, echoes: 2,"
	         " rssi: none}\n"
	         "spheres: [{id: S, centre_m: [0, 0.03, -3.0]}]\n"
	         "planes:\n"
	         "  - {name: pane, point: [0, 0, -1.2], normal: [0, 0, 1]%s}\n"
	         "  - {name: ground, point: [0, 0, -5], normal: [0, 0, 1]}\n",
	         transmit);
	char err[256];
	int rc = sim_scene_parse("glass.yaml", text, strlen(text), &sc, err, sizeof err);
	if (rc)
		print_error("%s\n", err);
	assert_int_equal(rc, 0);
}

/* 1 when the thin beam at th_deg, with the pane taken away, meets the
 * sphere; its range in *r_m. */
static int thin_on_sphere(double th_deg, double *r_m)
{
	struct sim_hit h[SIM_MAX_ECHOES];
	int n = sim_ray_cast_beam(&sc, 0.0, th_deg, h, SIM_MAX_ECHOES);
	for (int k = 0; k < n; k++)
		if (h[k].kind == SIM_HIT_SPHERE) {
			*r_m = h[k].range_m;
			return 1;
		}
	return 0;
}

static void test_glass_pane_second_echo(void **state)
{
	(void)state;
	glass_scene(", transmit: true");
	assert_int_equal(sc.planes[0].transmit, 1);
	assert_int_equal(sc.planes[1].transmit, 0);
	start_streaming(7);
	next_decoded();
	const struct lmd_channel *d1 = lmd_channel(&dec, "DIST1");
	const struct lmd_channel *d2 = lmd_channel(&dec, "DIST2");
	assert_non_null(d1);
	assert_non_null(d2);
	/* 7 mm noise: 5 sigma on one beam plus the 0.5 mm quantisation */
	const double tol_m = 5 * 0.007 + 0.0005;
	unsigned n_pane = 0, n_sphere = 0, n_ground = 0;
	double sum_pane = 0.0, sum_sphere = 0.0;
	for (unsigned i = 0; i < d1->count; i++) {
		double th_deg = lmd_angle_deg(d1, i), th = th_deg * M_PI / 180.0;
		if (sin(th) < 0.5)
			continue;              /* the pane far out to the sides */
		double pane_m = 1.2 / sin(th);
		double e1 = d1->data[i] / 1000.0 - pane_m;
		if (fabs(e1) > tol_m)
			print_error("beam %u: DIST1 %u, pane at %.4f m\n", i, d1->data[i], pane_m);
		assert_true(fabs(e1) < tol_m);
		sum_pane += e1;
		n_pane++;
		/* the whole footprint on the sphere: this beam and both
		 * neighbours' thin beams meet it */
		double r_m, r_prev, r_next;
		if (i > 0 && i + 1 < d1->count && thin_on_sphere(th_deg, &r_m) &&
		    thin_on_sphere(lmd_angle_deg(d1, i - 1), &r_prev) &&
		    thin_on_sphere(lmd_angle_deg(d1, i + 1), &r_next)) {
			double e2 = d2->data[i] / 1000.0 - r_m;
			if (fabs(e2) > tol_m)
				print_error("beam %u: DIST2 %u, sphere at %.4f m\n", i, d2->data[i], r_m);
			assert_true(fabs(e2) < tol_m);
			sum_sphere += e2;
			n_sphere++;
		} else if (!thin_on_sphere(th_deg, &r_m) && fabs(th_deg - 90.0) > 5.0) {
			/* clear of the sphere: the ground behind the pane */
			assert_true(fabs(d2->data[i] / 1000.0 - 5.0 / sin(th)) < tol_m);
			n_ground++;
		}
	}
	/* a 0.13 m chord at 3 m is about 15 beams of 8.7 mm */
	if (n_sphere < 8)
		print_error("%u sphere beams\n", n_sphere);
	assert_true(n_sphere >= 8);
	assert_true(n_pane > 500 && n_ground > 400);
	/* no bias: the means within 4 sigma of their standard error */
	assert_true(fabs(sum_pane / n_pane) < 4 * 0.007 / sqrt(n_pane) + 0.0005);
	assert_true(fabs(sum_sphere / n_sphere) < 4 * 0.007 / sqrt(n_sphere) + 0.0005);

	/* the same pane opaque: the light stops there, no echo behind it */
	glass_scene("");
	start_streaming(7);
	next_decoded();
	d1 = lmd_channel(&dec, "DIST1");
	d2 = lmd_channel(&dec, "DIST2");
	for (unsigned i = 0; i < d1->count; i++) {
		double th = lmd_angle_deg(d1, i) * M_PI / 180.0;
		if (sin(th) < 0.5)
			continue;
		assert_true(fabs(d1->data[i] / 1000.0 - 1.2 / sin(th)) < tol_m);
		assert_int_equal(d2->data[i], 0);
	}
}

static void test_glass_key_strict(void **state)
{
	(void)state;
	const char *text =
		"scanner: {pose: [0, 0, 0, 0, 0, 0]}\n"
		"planes: [{name: pane, point: [0, 0, -1], normal: [0, 0, 1], transmit: maybe}]\n";
	char err[256];
	assert_int_equal(sim_scene_parse("bad.yaml", text, strlen(text), &sc, err, sizeof err), -1);
	assert_non_null(strstr(err, "bad.yaml:2:"));
	assert_non_null(strstr(err, "planes[].transmit: 'maybe' must be true or false"));
}

/* The demo scene with a glass pane 0.5 m below the scanner, over the road
 * and under the spheres' stands.  With the 5 mrad footprint every sample
 * ray returns from the pane and from what lies behind it; within the
 * 0.5 m merge distance both are one echo, lit by each ray once.  Every
 * echo's footprint share stays within (0, 1], every scan encodes and
 * decodes with its 8-bit RSSI at most 254 (a share of 2 used to give 8-bit
 * values above 255 and no telegram at all), for one echo and for two. */
static void test_pane_in_demo_scene(void **state)
{
	(void)state;
	for (int echoes = 1; echoes <= 2; echoes++) {
		load("etc/demo/scene.yaml");
		sc.scanner.echoes = echoes;
		struct sim_plane *pl = &sc.planes[sc.n_planes++];
		memset(pl, 0, sizeof *pl);
		snprintf(pl->name, sizeof pl->name, "pane");
		const double *t = sc.scanner.vehicle_T_scanner.t;
		pl->point_m[0] = t[0];
		pl->point_m[1] = t[1];
		pl->point_m[2] = t[2] - 0.5;
		pl->normal[2] = 1.0;
		pl->transmit = 1;
		unsigned full_pane = 0;
		for (double th = -5.0; th <= 185.0; th += 0.1667) {
			struct sim_hit h[SIM_MAX_ECHOES];
			int n = sim_ray_cast_spot(&sc, 0.0, th, 5e-3, h, SIM_MAX_ECHOES);
			for (int k = 0; k < n; k++) {
				assert_true(h[k].fraction > 0.0 && h[k].fraction <= 1.0);
				full_pane += k == 0 && h[k].kind == SIM_HIT_PLANE && h[k].fraction == 1.0;
			}
		}
		/* the pane lies under the whole downward half of the fan */
		assert_true(full_pane > 300);
		start_streaming(3);
		for (int k = 0; k < 30; k++) {
			next_decoded();
			const struct lmd_channel *r1 = lmd_channel(&dec, "RSSI1");
			assert_non_null(r1);
			for (unsigned i = 0; i < r1->count; i++)
				assert_true(r1->data[i] <= 254);
			assert_int_equal(lmd_channel(&dec, "DIST2") != NULL, echoes == 2);
		}
	}
}

/* A telegram the encoder would refuse is named: the channel, the beam
 * and its angle, the value and the width it does not fit; too many values
 * in a channel likewise.  The device reports that reason for a scan it
 * cannot send. */
static void test_unencodable_scan_named(void **state)
{
	(void)state;
	load("etc/demo/scene.yaml");
	start_streaming(4);
	next_decoded();
	char why[256] = "";
	assert_int_equal(sim_scan_check(&dev.scan, why, sizeof why), 0);
	struct lmd_channel *r1 = NULL;
	for (unsigned i = 0; i < dev.scan.n_ch8; i++)
		if (!strcmp(dev.scan.ch8[i].content, "RSSI1"))
			r1 = &dev.scan.ch8[i];
	assert_non_null(r1);
	r1->data[17] = 300;
	assert_int_equal(sim_scan_check(&dev.scan, why, sizeof why), -1);
	if (!strstr(why, "channel RSSI1 beam 17 (-2.1661 deg): value 300 does not fit its 8-bit channel"))
		print_error("why: %s\n", why);
	assert_non_null(strstr(why, "channel RSSI1 beam 17 (-2.1661 deg): value 300 does not fit its 8-bit channel"));
	r1->data[17] = 254;
	dev.scan.ch16[0].count = LMD_MAX_POINTS + 1;
	assert_int_equal(sim_scan_check(&dev.scan, why, sizeof why), -1);
	assert_non_null(strstr(why, "channel DIST1: 1142 values, a telegram carries at most 1141"));
}

static void test_deterministic_by_seed(void **state)
{
	(void)state;
	static uint8_t a[COLA_MAX_FRAME], b[COLA_MAX_FRAME];
	load("etc/demo/scene.yaml");
	start_streaming(5);
	ssize_t na = sim_dev_next_scan(&dev, 1, a, sizeof a);
	start_streaming(5);
	ssize_t nb = sim_dev_next_scan(&dev, 1, b, sizeof b);
	assert_true(na == 3553 && nb == 3553);   /* the REC-0302 frame size */
	assert_memory_equal(a, b, (size_t)na);
	start_streaming(6);
	nb = sim_dev_next_scan(&dev, 1, b, sizeof b);
	assert_int_equal(nb, na);
	assert_memory_not_equal(a, b, (size_t)na);
}

static void test_rssi_model(void **state)
{
	(void)state;
	/* brighter head-on than grazing, dimmer far away, within 1..254 */
	assert_true(sim_rssi8(3.0, 1.0) > sim_rssi8(3.0, 0.2));
	assert_true(sim_rssi8(3.0, 1.0) > sim_rssi8(60.0, 1.0));
	assert_true(sim_rssi8(0.5, 1.0) == 254);
	assert_true(sim_rssi8(80.0, 0.0) >= 1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_header_fields),
		cmocka_unit_test(test_counter_and_tick_wrap),
		cmocka_unit_test(test_sphere_arc_on_circle),
		cmocka_unit_test(test_flat_ground),
		cmocka_unit_test(test_roof_scanner_negative_side),
		cmocka_unit_test(test_range_noise_statistics),
		cmocka_unit_test(test_systematic_errors),
		cmocka_unit_test(test_dropouts),
		cmocka_unit_test(test_tx_jitter),
		cmocka_unit_test(test_spot_footprint),
		cmocka_unit_test(test_spot_mixed_pixels),
		cmocka_unit_test(test_glass_pane_second_echo),
		cmocka_unit_test(test_glass_key_strict),
		cmocka_unit_test(test_pane_in_demo_scene),
		cmocka_unit_test(test_unencodable_scan_named),
		cmocka_unit_test(test_deterministic_by_seed),
		cmocka_unit_test(test_rssi_model),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
