// report_text.cpp — fixed-width text tables of a SolveResult.
#include "report_text.hpp"

#include <cstdio>
#include <string>

namespace lmscal {

namespace {

std::string fmt(const char *f, double a, double b)
{
	char buf[64];
	std::snprintf(buf, sizeof buf, f, a, b);
	return buf;
}

}  // namespace

void report_text_write(std::ostream &out, const SolveResult &r)
{
	out << "lmscal solve: scanner " << r.scanner;
	if (!r.software_version.empty())
		out << " (lmscal " << r.software_version << ")";
	if (!r.time_utc.empty())
		out << " " << r.time_utc;
	out << "\n\n";
	out << "                  vehicle -> TS           scanner -> TS           scanner -> vehicle\n";
	out << "                  value       sigma       value       sigma       value       sigma\n";
	const PoseEstimate *pe[3] = {&r.vehicle_to_ts, &r.scanner_to_ts, &r.extrinsics};
	static const char *const names[6] = {"x (m)", "y (m)", "z (m)", "alpha (deg)", "beta (deg)",
					     "gamma (deg)"};
	for (int k = 0; k < 6; ++k) {
		char buf[32];
		std::snprintf(buf, sizeof buf, "%-14s", names[k]);
		out << buf;
		for (int c = 0; c < 3; ++c) {
			const Pose &v = pe[c]->value, &s = pe[c]->sigma;
			double val = 0, sig = 0;
			switch (k) {
			case 0: val = v.x_m; sig = s.x_m; break;
			case 1: val = v.y_m; sig = s.y_m; break;
			case 2: val = v.z_m; sig = s.z_m; break;
			case 3: val = v.alpha_deg; sig = s.alpha_deg; break;
			case 4: val = v.beta_deg; sig = s.beta_deg; break;
			default: val = v.gamma_deg; sig = s.gamma_deg; break;
			}
			out << fmt(k < 3 ? " %10.4f  %10.4f" : " %10.4f  %10.4f", val, sig);
		}
		out << "\n";
	}
	if (r.scale_estimated) {
		auto it = r.settings.find("scale_sigma");
		double ss = it == r.settings.end() ? 0 : it->second;
		char buf[120];
		std::snprintf(buf, sizeof buf, "scale (scanner -> TS, estimated): %.6f ± %.6f\n", r.scale, ss);
		out << buf;
	} else {
		out << "scale: 1 (rigid fit)\n";
	}
	{
		auto it = r.settings.find("covariance_a_posteriori");
		const bool post = it != r.settings.end() && it->second != 0;
		out << "sigmas: " << (post ? "a posteriori (sigma0^2 N^-1)" : "a priori (N^-1, the stated precisions)")
		    << ", propagated to the extrinsics from the roof points and the scanner -> TS fit\n";
	}
	out << "\nresiduals, observed - fitted in the TS frame (mm)\n";
	out << "id              dx       dy       dz      |v|        w\n";
	for (const auto &res : r.residuals) {
		char buf[160];
		std::snprintf(buf, sizeof buf, "%-12s %7.1f  %7.1f  %7.1f  %7.1f  %7.2f\n", res.id.c_str(),
			      res.dx_mm, res.dy_mm, res.dz_mm, res.norm_mm, res.standardised);
		out << buf;
	}
	{
		char buf[160];
		std::snprintf(buf, sizeof buf, "RMS %.1f mm (3D), sigma0 %.3f, redundancy %d\n", r.rms_mm,
			      r.sigma0, r.redundancy);
		out << buf;
	}
	out << "\nchecks\n";
	for (const auto &c : r.checks)
		out << (c.ok ? "  ok    " : "  FAIL  ") << c.name << ": " << c.message << "\n";
	out << "\nresult: " << (r.flagged ? "FLAGGED (exit 3)" : "accepted") << "\n";
	if (r.version > 0) {
		out << "stored as version " << r.version;
		if (r.supersedes > 0)
			out << ", superseding version " << r.supersedes;
		out << (r.flagged ? " (flagged: not made current)" : "") << "\n";
	}
}

}  // namespace lmscal
