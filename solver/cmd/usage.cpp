// SPDX-License-Identifier: BSD-2-Clause
// usage.cpp — the usage of `lmscal` and its exit codes, for --help.
#include "commands.hpp"

namespace lmscal {

const char kLmscalHelp[] =
	"usage:\n"
	"  lmscal solve --vehicle FILE [--scanner NAME] --survey FILE [--survey FILE...]\n"
	"               (--spheres LOG | --points FILE) [--match TSID=SPHEREID,...] [--scale]\n"
	"               [--store DIR] [--report FILE.html [--recording FILE]] [--json]\n"
	"               [--csv-delimiter comma|semicolon|tab] [--csv-decimal point|comma]\n"
	"  lmscal history|show|diff|export --store DIR --scanner NAME ...\n"
	"  lmscal repeat (--store DIR --scanner NAME V1 V2 ... | --runs FILE.csv) [--json]\n"
	"  lmscal plan --vehicle FILE --scanner NAME [--spheres FILE.csv] ... (see its --help)\n"
	"  lmscal cloud ...   lmscal ground ...   (see their --help)\n"
	"  lmscal --help | --version\n"
	"\n"
	"solve computes the extrinsics (scanner -> vehicle) of one scanner from the\n"
	"total-station survey (CSV with a header naming the columns, id,x,y,z or\n"
	"Name,Easting,Northing,Elevation; polar CSV; Leica GSI-8/16; LandXML CgPoint;\n"
	"docs/survey-formats.md) and either the daemon's results log (--spheres,\n"
	"spheres matched to TS points automatically by pairwise distances unless\n"
	"--match is given) or scanner-frame points\n"
	"(--points, CSV id,x,y,z, paired with the survey by id).  --scale also\n"
	"estimates a scale (7-parameter similarity).  --json prints one JSON object,\n"
	"otherwise a text report.  --store saves the result as a new version,\n"
	"--report writes an HTML report; with --recording (the scanner's raw\n"
	"device->host CoLa-B recording of a parked van) the report also draws the\n"
	"ground that recording shows, mapped with the extrinsics just computed.\n"
	"--csv-delimiter and --csv-decimal force the dialect of the survey CSV files,\n"
	"otherwise taken from each header line (a decimal comma allowed when the\n"
	"delimiter is not ',').  Without --scanner every scanner of the vehicle file\n"
	"with fixes in the --spheres log is solved in one run against the one survey,\n"
	"each stored as its own version with the run's id, and their joint covariance\n"
	"(the correlations through the shared vehicle frame and survey) is reported.\n"
	"\n"
	"exit codes:\n"
	"  0  accepted\n"
	"  1  bad input or usage (the message names file, line and field), or refused\n"
	"     geometry (fewer than 3 common points, nearly collinear points, ambiguous\n"
	"     sphere matching)\n"
	"  3  computed but flagged: outside the scanner's empirical range (from the\n"
	"     store's accepted history once it has 10 versions, else the vehicle file),\n"
	"     an outlier among the common points (Baarda w-test, 3.29), sigma0 outside\n"
	"     its 99% chi-square interval, or a roof that differs from the vehicle\n"
	"     file's roof_geometry; the reasons are printed under 'checks'\n";

}  // namespace lmscal
