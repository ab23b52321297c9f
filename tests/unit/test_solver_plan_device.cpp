// SPDX-License-Identifier: BSD-2-Clause
// test_solver_plan_device.cpp — the device `lmscal plan` assumes by default
// is the one the daemon drives: PlanSensor's defaults (solver/core/plan.hpp,
// which may not include proto/, takes them from the fix model's
// fm_sensor_default, which reads the table) against the LMS5xx table
// (proto/lms5xx.h) that the daemon, the simulator and the test generator
// read.  A default written anywhere on the way fails here.
#include "plan.hpp"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
extern "C" {
#include "lms5xx.h"
}
#pragma GCC diagnostic pop

// cmocka last: its macros (fail, …) must not meet the C++ headers.
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
extern "C" {
#include <cmocka.h>
}

using namespace lmscal;

namespace {

void test_defaults_are_the_device(void **)
{
	const PlanSensor p;
	// The same numbers, not close ones: both are written as the wire has them.
	assert_true(p.frequency_hz == lms5xx_mode_hz(lms5xx.default_mode));
	assert_true(p.resolution_deg == lms5xx_mode_deg(lms5xx.default_mode));
	assert_true(p.start_deg == lms5xx_fov_start_deg());
	assert_true(p.stop_deg == lms5xx_fov_stop_deg());
	assert_true(p.sigma_r_m == lms5xx.range_noise_m);
	// and a scan configuration the device accepts
	assert_true(lms5xx_config_accepted(p.frequency_hz, p.resolution_deg));
}

}  // namespace

int main()
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_are_the_device),
	};
	return cmocka_run_group_tests(tests, nullptr, nullptr);
}
