/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * test_lockmodel.c — one lock model (fixmodel/fixmodel.h): the tracker's
 * decisions and fm_predict, which lmscal plan's fix prediction is, come
 * from the same criterion and cannot drift apart.
 *
 * The daemon's defaults are the model's; a planned sphere's beams with
 * range noise, through detect and track over many scans, lock where
 * fm_predict says and end with the sigmas it predicts; a changed
 * criterion (lock_sigma_m, lock_min_scans, s_max_lock_m, the grade's
 * s_max_good_m) moves the tracker's decision and the prediction together;
 * with the 5 mrad spot the footprint term of both sigmas agrees.
 * Scans from tests/support/scangen.c (thin beams, Gaussian noise, 1 mm
 * quantisation); at the silhouettes, where the footprints matter, from
 * lms511-sim's scan model (fm_profile_beams and fm_spot_expected against
 * the tracker's profile and term).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "detect.h"
#include "fixmodel.h"
#include "scangen.h"
#include "sim_scan.h"
#include "sim_scene.h"
#include "track.h"

#define DT_S 0.04          /* 25 Hz */
#define SIGMA_R_M 0.007    /* the LMS511's range noise, as the plan assumes it */

static struct lmd_scan scan;
static struct detect_work work;
static struct detect_result det;
static struct tracker trk;

/* What one run of the tracker gave: the scan count at its lock (0: none)
 * and the final fix. */
struct run {
	int lock_scans;
	int n_final;
	struct track_fix fin;
};

/* The planned sphere p_S (scanner frame) in front of a wall at 7 m, seen
 * for `scans` scans after two of the room alone (the sphere is placed, not
 * standing), through detect and track with tp; the fixes at the end. */
static void run_tracker(const double p_S[3], const struct track_params *tp, int scans, uint64_t seed,
                        struct run *out)
{
	struct detect_params dp;
	detect_params_default(&dp);
	dp.sigma_r_m = SIGMA_R_M;
	struct scangen_scene sc, room;
	scangen_scene_lms511(&sc);
	sc.sigma_r_m = SIGMA_R_M;
	scangen_add_line(&sc, -8, -7.0, 8, -7.0);
	room = sc;
	assert_int_equal(scangen_add_sphere(&sc, p_S[0], p_S[2], tp->radius_m, fabs(p_S[1])), 0);
	struct track_params p = *tp;
	p.side = p_S[1] < 0 ? -1 : 1;
	track_init(&trk, &p, 1);
	detect_work_init(&work);
	for (int k = 0; k < 2; k++) {
		scangen_scan(&room, NULL, (uint16_t)k, &scan);
		detect_scan(&dp, &scan, &work, &det);
	}
	struct scangen_rng g;
	scangen_rng_seed(&g, seed);
	memset(out, 0, sizeof *out);
	struct track_event ev[TRACK_MAX_EVENTS];
	for (int k = 0; k < scans; k++) {
		scangen_scan(&sc, &g, (uint16_t)(k + 2), &scan);
		detect_scan(&dp, &scan, &work, &det);
		int ne = track_scan(&trk, (k + 2) * DT_S, (uint64_t)(k + 2), &det, ev, TRACK_MAX_EVENTS);
		for (int i = 0; i < ne; i++)
			if (ev[i].kind == TRACK_LOCKED && !out->lock_scans)
				out->lock_scans = k + 1;
	}
	int ne = track_finish(&trk, ev, TRACK_MAX_EVENTS);
	out->n_final = ne;
	if (ne >= 1)
		out->fin = ev[0].fix;
}

/* The sensor the plan assumes for scangen's LMS511 scene at `scans` scans. */
static void sensor_for(int scans, struct fm_sensor *s)
{
	struct scangen_scene sc;
	scangen_scene_lms511(&sc);
	struct detect_params dp;
	detect_params_default(&dp);
	s->frequency_hz = 1.0 / DT_S;
	s->resolution_deg = sc.step_1e4deg * 1e-4;
	s->start_deg = sc.start_1e4deg * 1e-4;
	s->stop_deg = s->start_deg + (sc.count - 1) * s->resolution_deg;
	s->sigma_r_m = SIGMA_R_M;
	s->dwell_s = scans * DT_S;
	s->trim_end_beams = dp.trim_end_beams;
	s->min_points = dp.min_points;
	s->min_range_m = 0.5;
	s->ground = 0;
}

static void predict(const double p_S[3], const struct track_params *tp, int scans, struct fm_prediction *pr)
{
	struct fm_sensor s;
	struct fm_params m;
	sensor_for(scans, &s);
	track_lock_model(tp, &m);
	fm_predict(&s, &m, p_S, pr);
}

/* The daemon's defaults are the fix model's: the tracker's, the
 * detector's, and what the tracker hands the model. */
static void test_defaults_are_the_model(void **state)
{
	(void)state;
	struct fm_params d, m;
	fm_params_default(&d);
	struct track_params tp;
	track_params_default(&tp);
	track_lock_model(&tp, &m);
	assert_true(m.radius_m == d.radius_m && m.lock_min_scans == d.lock_min_scans &&
	            m.lock_sigma_m == d.lock_sigma_m && m.s_max_lock_m == d.s_max_lock_m &&
	            m.s_min_good_m == d.s_min_good_m && m.s_max_good_m == d.s_max_good_m &&
	            m.min_points_good == d.min_points_good && m.spot_mrad == d.spot_mrad);
	struct detect_params dp;
	detect_params_default(&dp);
	assert_true(dp.radius_m == FM_RADIUS_M);
	assert_int_equal(dp.trim_end_beams, FM_TRIM_END_BEAMS);
	assert_int_equal(dp.min_points, FM_MIN_POINTS);
	/* every field of the model is taken from the tracker's: a changed
	 * one shows (a field the copy forgot keeps the default) */
	tp.radius_m = 0.1;
	tp.lock_min_scans = 3;
	tp.lock_sigma_m = 0.5;
	tp.s_max_lock_m = 0.01;
	tp.s_min_good_m = 0.02;
	tp.s_max_good_m = 0.03;
	tp.min_points_good = 4;
	tp.spot_mrad = 2.0;
	track_lock_model(&tp, &m);
	assert_true(m.radius_m == 0.1 && m.lock_min_scans == 3 && m.lock_sigma_m == 0.5 &&
	            m.s_max_lock_m == 0.01 && m.s_min_good_m == 0.02 && m.s_max_good_m == 0.03 &&
	            m.min_points_good == 4 && m.spot_mrad == 2.0);
}

/* Seeds per comparison: the mean of 16 per-run ratios has a quarter of
 * their spread, the median about a third. */
#define SEEDS 16

static int cmp_int(const void *a, const void *b)
{
	int x = *(const int *)a, y = *(const int *)b;
	return (x > y) - (x < y);
}

/* Runs SEEDS seeds of p_S under tp for `scans` scans: the median lock scan
 * (0 when half or more never locked), and per axis the mean and the
 * sample standard deviation of the final sigma over the predicted one. */
struct seeds {
	int median_lock;
	int locked, finals;
	double mean[3], sd[3];
	int quality_poor_short;  /* finals graded "arc too short" */
};

static void run_seeds(const double p_S[3], const struct track_params *tp, int scans, const double pred_sig[3],
                      struct seeds *out)
{
	int locks[SEEDS];
	double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
	memset(out, 0, sizeof *out);
	for (int seed = 0; seed < SEEDS; seed++) {
		struct run r;
		run_tracker(p_S, tp, scans, 1000 + (uint64_t)seed, &r);
		locks[seed] = r.lock_scans ? r.lock_scans : scans + 1000;
		out->locked += r.lock_scans > 0;
		if (r.n_final < 1)
			continue;
		out->finals++;
		out->quality_poor_short += r.fin.quality == TRACK_POOR_SHORT_ARC;
		const double got[3] = {r.fin.sigma_x_m, r.fin.sigma_y_m, r.fin.sigma_z_m};
		for (int a = 0; a < 3; a++) {
			double q = got[a] / pred_sig[a];
			sum[a] += q;
			sq[a] += q * q;
		}
	}
	qsort(locks, SEEDS, sizeof locks[0], cmp_int);
	int med = (locks[SEEDS / 2 - 1] + locks[SEEDS / 2]) / 2;
	out->median_lock = med > scans ? 0 : med;
	for (int a = 0; a < 3 && out->finals > 1; a++) {
		int n = out->finals;
		out->mean[a] = sum[a] / n;
		out->sd[a] = sqrt(fmax(sq[a] - n * out->mean[a] * out->mean[a], 0.0) / (n - 1));
	}
}

/*
 * The tracker's lock against the prediction.  The tracker locks on the
 * first scan k whose fused standard error, from the observed per-beam
 * scatter at the fitted circle, is at most lock_sigma_m; that error
 * estimate scatters from run to run by about 4 % (measured here: x and z
 * sigmas 0.96–1.08 of the prediction), so k ∝ σ̂² by about 8 %, and a
 * first passage adds the scan-to-scan wobble of the estimate.  The median
 * of 16 runs then has about a third of that: 15 % of the predicted scans
 * is over 4 of its standard deviations.  Two scans more cover the fits
 * the trimming window sets aside before lock_min_scans are in (track.c).
 */
static void assert_lock_near(const struct seeds *sd, int pred, const char *what)
{
	if (pred == 0 || sd->median_lock == 0) {
		if (pred != sd->median_lock)
			fail_msg("%s: predicted lock at scan %d, the tracker's median %d", what, pred, sd->median_lock);
		return;
	}
	if (fabs((double)(sd->median_lock - pred)) > 0.15 * pred + 2)
		fail_msg("%s: predicted lock at scan %d, the tracker's median %d", what, pred, sd->median_lock);
}

/*
 * The final sigmas against the prediction: per run the ratio scatters by
 * sd (the estimate at a noisy fitted circle: ~4 % in x and z, ~10 % in y,
 * whose r'/S factor moves with the fitted r'); the mean of SEEDS runs
 * within 4 sd/sqrt(SEEDS) of 1, and never more than cap_xz off in x and z
 * (6 % without a spot: a beam more or less on the arc moves them by
 * ~5 %) or 12 % in y.  With the spot, the footprint term is computed at
 * the fitted circle, whose tangents' phases move with the fit: the ratio
 * scatters by 5–12 % per run (measured), and 10 % is 4 of its means' sd.
 */
static void assert_sigmas_near(const struct seeds *sd, double cap_xz, const char *what)
{
	static const char *const ax = "xyz";
	assert_int_equal(sd->finals, SEEDS);
	for (int a = 0; a < 3; a++) {
		double tol = 4.0 * sd->sd[a] / sqrt(SEEDS), cap = a == 1 ? 0.12 : cap_xz;
		if (fabs(sd->mean[a] - 1.0) > fmin(fmax(tol, 0.01), cap))
			fail_msg("%s: sigma_%c of the final fix %.3f (sd %.3f) of the predicted", what, ax[a],
			         sd->mean[a], sd->sd[a]);
	}
}

/* Planned spheres: the demo's (1.8 and 2.4 m, 23 and 19 beams), one at
 * 2.1 m whose lock the standard error decides, one near whose lock
 * lock_min_scans decides, and one at 4.1 m that locks late. */
static const double kNear[3] = {-1.0, 0.04, -0.5};
static const double kDemo202[3] = {-1.65, 0.033, -0.78};
static const double kDemo204[3] = {2.24, 0.021, -0.85};
static const double kMid[3] = {0.5, 0.03, -2.0};
static const double kFar[3] = {0.8, 0.04, -4.0};

static void check_sphere(const double p_S[3], const struct track_params *tp, int scans, const char *what,
                         struct fm_prediction *pr, struct seeds *sd)
{
	predict(p_S, tp, scans, pr);
	run_seeds(p_S, tp, scans, pr->sigma_m, sd);
	assert_lock_near(sd, pr->lock_scans, what);
	if (pr->outcome == FM_LOCKED)
		assert_sigmas_near(sd, tp->spot_mrad > 0.0 ? 0.10 : 0.06, what);
}

/* The beams of planned spheres with noise, through detect and track:
 * lock scan and final sigmas as fm_predict has them (the footprint term
 * off: scangen's beams are thin, and the term is a model of the geometry
 * the comparison would only carry along). */
static void test_tracker_as_predicted(void **state)
{
	(void)state;
	struct track_params tp;
	track_params_default(&tp);
	tp.spot_mrad = 0.0;
	const struct {
		const double *p;
		int scans;
		const char *what;
	} cases[] = {
		{kNear, 250, "near (lock_min_scans)"},
		{kDemo202, 250, "demo 202"},
		{kDemo204, 250, "demo 204"},
		{kMid, 250, "2.1 m"},
		{kFar, 375, "4.1 m"},
	};
	for (unsigned i = 0; i < sizeof cases / sizeof *cases; i++) {
		struct fm_prediction pr;
		struct seeds sd;
		check_sphere(cases[i].p, &tp, cases[i].scans, cases[i].what, &pr, &sd);
		assert_int_equal(pr.outcome, FM_LOCKED);
		assert_int_equal(sd.locked, SEEDS);
	}
}

/*
 * The silhouettes as the tracker meets them, on beams that have
 * footprints: the simulator's scan model (sim_scan.c: 19 rays per 5 mrad
 * beam, returns less than 0.5 m apart one echo), two spheres at 1.9 m in
 * front of a wall at 7 m, one 0.175 m above a ground plane that its lower
 * silhouette's beams meet just behind it (as the demo's road), the other
 * with nothing near behind.  Each run turns both by up to half a beam
 * about the scanner (where the tangents fall between the beams, which
 * fm_spot_expected averages over).  Checked:
 *  - the beams of the tracker's fused profile (on the trimmed arc in at
 *    least FM_PROFILE_MIN_ARC of the scans) are fm_profile_beams' at the
 *    turned sphere: measured 84 of 90 placements alike in the demo scene,
 *    the rest one beam apart at one end, where a beam's chance is near one
 *    half; at most a quarter of the runs may differ (the binomial count at
 *    10 % over 32 runs is 3.2 ± 1.7);
 *  - the footprint term the tracker computed for its fix (fm_spot_spread
 *    on those beams at its fitted circle): the mean over runs of
 *    (tracker's / fm_spot_expected)² within 4 standard errors of 1 (the
 *    term changes by a factor of 3 from one placement to the next, so this
 *    is the sample size's part) plus 0.15 for the 4 turns the expectation
 *    takes (within 6 % of 32 turns in σ);
 *  - the final fix's sigmas against fm_predict's (the statistical part on
 *    the same beams, the term in quadrature) the same way.
 */
#define FP_SEEDS 16
#define FP_SCANS 200
static const double kFpFree[3] = {0.30, 0.035, -1.90};
static const double kFpGround[3] = {-0.55, 0.030, -1.85};
#define FP_GROUND_X_M (-0.80)

static void test_silhouettes_as_tracked(void **state)
{
	(void)state;
	static struct sim_scene scene;
	char yaml[1024], err[256];
	const double *pts[2] = {kFpFree, kFpGround};
	struct fm_sensor sn;
	sensor_for(FP_SCANS, &sn);
	sn.start_deg = 65.0;
	sn.stop_deg = 105.0;
	sn.ground = 1;
	sn.ground_n_S[0] = 1.0;
	sn.ground_n_S[1] = sn.ground_n_S[2] = 0.0;
	sn.ground_d_m = FP_GROUND_X_M;
	struct track_params tp;
	track_params_default(&tp);
	struct fm_params m;
	track_lock_model(&tp, &m);
	const double pitch = sn.resolution_deg * (M_PI / 180.0);
	double expect[2][3];
	double q2[2][3] = {{0}}, q4[2][3] = {{0}}, f2[2][3] = {{0}}, f4[2][3] = {{0}};
	int nterm[2] = {0, 0}, nfix[2] = {0, 0}, differ = 0, runs = 0;
	struct fm_prediction pr[2];
	for (int i = 0; i < 2; i++) {
		assert_int_equal(fm_predict(&sn, &m, pts[i], &pr[i]), FM_LOCKED);
		fm_spot_expected(&sn, &m, pts[i], expect[i]);
		for (int a = 0; a < 3; a++)
			assert_true(expect[i][a] > 0.0);
	}
	for (int seed = 0; seed < FP_SEEDS; seed++) {
		struct scangen_rng g;
		scangen_rng_seed(&g, 500 + (uint64_t)seed);
		double p[2][3];
		for (int i = 0; i < 2; i++) {
			double phi = pitch * (scangen_uniform(&g) - 0.5), c = cos(phi), sn_ = sin(phi);
			p[i][0] = pts[i][0] * c - pts[i][2] * sn_;
			p[i][1] = pts[i][1];
			p[i][2] = pts[i][0] * sn_ + pts[i][2] * c;
		}
		/* scan plane = the scanner frame's x-z (pose zero); the sphere's
		 * y is its S on the +y side */
		snprintf(yaml, sizeof yaml,
		         "scanner: {pose: [0, 0, 0, 0, 0, 0], start_deg: %g, stop_deg: %g, spot_mrad: %g, sigma_r_m: %g}\n"
		         "spheres:\n"
		         "  - {id: A, centre_m: [%.6f, %.6f, %.6f], radius_m: %g, appear_s: 0.08}\n"
		         "  - {id: B, centre_m: [%.6f, %.6f, %.6f], radius_m: %g, appear_s: 0.08}\n"
		         "planes:\n"
		         "  - {name: wall, point: [0, 0, -7], normal: [0, 0, 1]}\n"
		         "  - {name: ground, point: [%g, 0, 0], normal: [1, 0, 0]}\n",
		         sn.start_deg, sn.stop_deg, m.spot_mrad, SIGMA_R_M, p[0][0], p[0][1], p[0][2], m.radius_m,
		         p[1][0], p[1][1], p[1][2], m.radius_m, FP_GROUND_X_M);
		if (sim_scene_parse("silhouettes", yaml, strlen(yaml), &scene, err, sizeof err) < 0)
			fail_msg("scene: %s", err);
		struct sim_output out;
		sim_output_default(&scene, &out);
		struct sim_rng rng;
		sim_rng_seed(&rng, 900 + (uint64_t)seed, 7);
		struct detect_params dp;
		detect_params_default(&dp);
		track_init(&trk, &tp, 1);
		detect_work_init(&work);
		struct track_event ev[TRACK_MAX_EVENTS];
		for (int k = 0; k < FP_SCANS + 2; k++) {
			double t = k * DT_S;
			struct sim_scan_meta meta = {(uint16_t)k, (uint16_t)k, (uint64_t)(t * 1e6), 40500};
			sim_scan_make(&scene, &out, t, &meta, &rng, &scan);
			detect_scan(&dp, &scan, &work, &det);
			track_scan(&trk, t, (uint64_t)k, &det, ev, TRACK_MAX_EVENTS);
		}
		/* the profiles' beams and the tracker's term, before the tracks end */
		for (int s = 0; s < TRACK_MAX_TRACKS; s++) {
			if (!trk.used[s])
				continue;
			const struct track_slot *sl = &trk.slot[s];
			uint32_t max_arc = 0;
			int lo = -1, hi = -1;
			for (int q = 0; q < TRACK_PROFILE_BEAMS; q++)
				if (sl->prof_in_arc[q] > max_arc)
					max_arc = sl->prof_in_arc[q];
			for (int q = 0; q < TRACK_PROFILE_BEAMS; q++)
				if (sl->prof_cnt[q] >= 2 && sl->prof_in_arc[q] >= FM_PROFILE_MIN_ARC * max_arc) {
					if (lo < 0)
						lo = sl->prof_base + q;
					hi = sl->prof_base + q;
				}
			for (int i = 0; i < 2; i++) {
				if (hypot(sl->est.mean[0] - p[i][0], sl->est.mean[1] - p[i][2]) > 0.03)
					continue;
				double x[FM_MAX_ARC_BEAMS], z[FM_MAX_ARC_BEAMS], th[FM_MAX_ARC_BEAMS];
				int first, n = fm_profile_beams(&sn, &m, p[i], x, z, th, FM_MAX_ARC_BEAMS, &first);
				runs++;
				differ += first != lo || first + n - 1 != hi;
				if (!sl->locked || !sl->spot_valid)
					continue;
				for (int a = 0; a < 3; a++) {
					double r2 = sl->spot_dp[a] * sl->spot_dp[a] / (expect[i][a] * expect[i][a]);
					q2[i][a] += r2;
					q4[i][a] += r2 * r2;
				}
				nterm[i]++;
			}
		}
		int ne = track_finish(&trk, ev, TRACK_MAX_EVENTS);
		for (int e = 0; e < ne; e++)
			for (int i = 0; i < 2; i++) {
				const struct track_fix *f = &ev[e].fix;
				if (ev[e].kind != TRACK_FINAL || hypot(f->x_m - p[i][0], f->z_m - p[i][2]) > 0.03)
					continue;
				const double sg[3] = {f->sigma_x_m, f->sigma_y_m, f->sigma_z_m};
				for (int a = 0; a < 3; a++) {
					double r2 = sg[a] * sg[a] / (pr[i].sigma_m[a] * pr[i].sigma_m[a]);
					f2[i][a] += r2;
					f4[i][a] += r2 * r2;
				}
				nfix[i]++;
			}
	}
	if (differ > runs / 4)
		fail_msg("the tracker's profile beams differ from fm_profile_beams' in %d of %d runs", differ, runs);
	static const char *const ax[3] = {"x", "z", "r'"};
	for (int i = 0; i < 2; i++) {
		assert_int_equal(nterm[i], FP_SEEDS);
		for (int a = 0; a < 3; a++) {
			double n = nterm[i], mean = q2[i][a] / n;
			double sd = sqrt(fmax(q4[i][a] - n * mean * mean, 0.0) / (n - 1));
			double tol = 4.0 * sd / sqrt(n) + 0.15;
			print_message("%s sphere: (the tracker's term in %s / expected %.3f mm)^2 %.3f (sd %.3f, tolerance %.3f); "
			              "profile beams differ in %d of %d runs\n",
			              i ? "near-ground" : "free", ax[a], expect[i][a] * 1e3, mean, sd, tol, differ, runs);
			if (fabs(mean - 1.0) > tol)
				fail_msg("%s sphere: (the tracker's term in %s / expected)^2 %.3f, tolerance %.3f",
				         i ? "near-ground" : "free", ax[a], mean, tol);
		}
		assert_int_equal(nfix[i], FP_SEEDS);
		for (int a = 0; a < 3; a++) {
			double n = nfix[i], mean = f2[i][a] / n;
			double sd = sqrt(fmax(f4[i][a] - n * mean * mean, 0.0) / (n - 1));
			double tol = 4.0 * sd / sqrt(n) + 0.15;
			print_message("%s sphere: (final sigma_%c / fm_predict's %.3f mm)^2 %.3f (sd %.3f, tolerance %.3f)\n",
			              i ? "near-ground" : "free", "xyz"[a], pr[i].sigma_m[a] * 1e3, mean, sd, tol);
			if (fabs(mean - 1.0) > tol)
				fail_msg("%s sphere: (final sigma_%c / predicted)^2 %.3f, tolerance %.3f", i ? "near-ground" : "free",
				         "xyz"[a], mean, tol);
		}
	}
}

/* A changed criterion moves the tracker's decision and the prediction
 * together: each change below moves the prediction by more than the
 * tolerance, and the tracker follows. */
static void test_criterion_moves_both(void **state)
{
	(void)state;
	struct track_params base;
	track_params_default(&base);
	base.spot_mrad = 0.0;
	struct fm_prediction p0, p1;
	struct seeds s0, s1;

	/* a tighter standard error: the 2.1 m sphere locks ~1/0.75² later */
	struct track_params tp = base;
	check_sphere(kMid, &tp, 250, "lock_sigma 1 mm", &p0, &s0);
	tp.lock_sigma_m = 0.00075;
	check_sphere(kMid, &tp, 250, "lock_sigma 0.75 mm", &p1, &s1);
	assert_true(p1.lock_scans > 1.5 * p0.lock_scans);

	/* more scans before a lock: the near sphere waits for them */
	tp = base;
	check_sphere(kNear, &tp, 250, "lock_min_scans default", &p0, &s0);
	tp.lock_min_scans = base.lock_min_scans + 35;
	check_sphere(kNear, &tp, 250, "lock_min_scans default + 35", &p1, &s1);
	assert_int_equal(p1.lock_scans, base.lock_min_scans + 35);
	assert_true(p0.lock_scans <= base.lock_min_scans + 1);

	/* s_max_lock below the sphere's S (33 mm): neither locks.  13 mm
	 * below, as S fused over the first lock_min_scans scans scatters by ~2 mm and a
	 * tracker that met the limit once would lock. */
	tp = base;
	tp.s_max_lock_m = 0.020;
	check_sphere(kDemo202, &tp, 250, "s_max_lock 20 mm", &p1, &s1);
	assert_int_equal(p1.outcome, FM_NO_LOCK_SHORT_ARC);
	assert_int_equal(s1.locked, 0);

	/* s_max_good below the sphere's S (the final S ±0.7 mm): both grade
	 * it "arc too short" */
	tp = base;
	tp.s_max_good_m = 0.025;
	check_sphere(kDemo202, &tp, 250, "s_max_good 25 mm", &p1, &s1);
	assert_int_equal(p1.outcome, FM_LOCKED);
	assert_int_equal(p1.grade, FM_POOR_SHORT_ARC);
	assert_int_equal(s1.quality_poor_short, SEEDS);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_are_the_model),
		cmocka_unit_test(test_tracker_as_predicted),
		cmocka_unit_test(test_silhouettes_as_tracked),
		cmocka_unit_test(test_criterion_moves_both),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
