// SPDX-License-Identifier: BSD-2-Clause
// report_network.hpp — the survey network of a solve (result.hpp's
// NetworkSummary, docs/method.md §5) as the text and HTML reports show it:
// the set-ups with their stations and orientations, σ0 and the variance
// component of each kind of reading, the rejected readings named by
// FILE:LINE, the largest normalised residuals; in HTML also a plan view
// (stations, rays, points with error ellipses) and the table of every
// reading.
#pragma once

#include <string>

#include "result.hpp"

namespace lmscal {

// The text section, or "" without a network.
std::string report_network_text(const NetworkSummary &n);
// The HTML sections (headed <h2>), or "" without a network.
std::string report_network_html(const NetworkSummary &n);

}  // namespace lmscal
