// SPDX-License-Identifier: BSD-2-Clause
// solver_fixture.hpp — a SolveResult filled with the worked example of
// docs/method.md §9 (the paper's rear scanner, `heading: platform`, rigid fit),
// shared by the solver's store, export, repeat and report tests.  Sigmas and
// residual components are plausible values, not outputs of a real solve.
#pragma once

#include <cmath>
#include <string>

#include "result.hpp"

static inline lmscal::Pose fixture_pose(double x, double y, double z, double a, double b, double g)
{
	lmscal::Pose p;
	p.x_m = x;
	p.y_m = y;
	p.z_m = z;
	p.alpha_deg = a;
	p.beta_deg = b;
	p.gamma_deg = g;
	return p;
}

static inline lmscal::SolveResult fixture_result(void)
{
	using namespace lmscal;
	SolveResult r;
	r.scanner = "rear";
	r.software_version = "0.1.0";
	r.time_utc = "2026-12-14T20:00:00.000000Z";
	r.vehicle_to_ts.value = fixture_pose(1.6987, 1.3792, 0.0001, -0.4158, 1.5698, 0.4917);
	r.vehicle_to_ts.sigma = fixture_pose(0.0005, 0.0005, 0.0005, 0.02, 0.02, 0.03);
	r.scanner_to_ts.value = fixture_pose(4.2048, 1.3627, -0.6133, 0.0010, 0.8925, 269.2601);
	r.scanner_to_ts.sigma = fixture_pose(0.0061, 0.0058, 0.0064, 0.25, 0.21, 0.19);
	r.extrinsics.value = fixture_pose(2.4884, 0.0000, -0.6819, 358.4226, 0.5101, 268.7934);
	r.extrinsics.sigma = fixture_pose(0.0062, 0.0059, 0.0065, 0.26, 0.22, 0.2);
	const char *ids[4] = {"201", "202", "203", "204"};
	const double norms[4] = {5.5, 7.0, 10.3, 11.5};
	const double s_pts[4][3] = {{0, -0.0630, 0}, {-1.6536, 0.0329, -0.7833},
				    {1.5443, 0.0289, -0.8418}, {2.2372, 0.0213, -0.8509}};
	const double t_pts[4][3] = {{4.2684, 1.3639, -0.6078}, {4.1908, -0.2730, -1.4255},
				    {4.1660, 2.9205, -1.4310}, {4.1458, 3.6051, -1.4314}};
	for (int i = 0; i < 4; i++) {
		Residual e;
		e.id = ids[i];
		// Split each norm over the axes in the ratio 2 : −1 : 2 (|·| = 3).
		e.dx_mm = norms[i] * 2 / 3;
		e.dy_mm = -norms[i] / 3;
		e.dz_mm = norms[i] * 2 / 3;
		e.norm_mm = norms[i];
		e.standardised = 0.4 + 0.3 * i;
		r.residuals.push_back(e);
		CommonPoint c;
		c.id = ids[i];
		for (int k = 0; k < 3; k++) {
			c.scanner[k] = s_pts[i][k];
			c.ts[k] = t_pts[i][k];
		}
		r.points.push_back(c);
	}
	r.rms_mm = 8.9;
	r.sigma0 = 1.12;
	r.redundancy = 6;
	{
		Check c;
		c.name = "empirical_range";
		c.message = "all six parameters inside the empirical range of scanner rear (vehicle file)";
		c.basis = "vehicle file";
		const double val[6] = {2.4884, 0.0, -0.6819, 358.4226, 360.5101, 268.7934};
		const double ctr[6] = {2.488, -0.005, -0.682, 358.42, 360.51, 268.9};
		const double hw[6] = {0.03, 0.025, 0.03, 2.5, 1, 1};
		const char *names[6] = {"x_m", "y_m", "z_m", "alpha_deg", "beta_deg", "gamma_deg"};
		for (int k = 0; k < 6; k++) {
			CheckItem it;
			it.name = names[k];
			it.unit = k < 3 ? "m" : "deg";
			it.value = val[k];
			it.lo = ctr[k] - hw[k];
			it.hi = ctr[k] + hw[k];
			c.items.push_back(it);
		}
		r.checks.push_back(c);
		Check o;
		o.name = "outlier";
		o.message = "largest |w| 1.30 < 3.29";
		o.basis = "Baarda w-test, alpha0 = 0.001";
		CheckItem w;
		w.name = "largest |w| (point 204)";
		w.value = 1.3;
		w.lo = 0;
		w.hi = 3.29;
		o.items.push_back(w);
		r.checks.push_back(o);
	}
	r.flagged = false;
	r.inputs.push_back({"vehicle", "etc/vehicle.yaml",
			    "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"});
	r.inputs.push_back({"points", "tests/data/paper_points.csv",
			    "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"});
	r.roof_ts["C1"] = {2.642, 0.867, 0.071};
	r.roof_ts["C2"] = {1.658, 0.882, 0.045};
	r.roof_ts["C3"] = {1.690, 1.377, 0.317};
	r.roof_ts["C4"] = {1.6755, 1.8603, 0.0511};
	r.roof_ts["C5"] = {2.6616, 1.8455, 0.0791};
	r.roof_ts["C6"] = {3.9251, 1.3620, -0.1980};
	r.settings["sigma_ts_mm"] = 2.0;
	r.settings["sigma_sphere_mm"] = 1.0;
	return r;
}
