// SPDX-License-Identifier: BSD-2-Clause
// landxml.hpp — LandXML <CgPoint> survey points (docs/survey-formats.md).
// Each <CgPoint name="…"> holds "northing easting elevation" (the LandXML 1.2
// order) unless the file's <CoordinateSystem ogcWktCode="…"> gives its axes
// as east before north; <Units> linearUnit meter, foot or USSurveyFoot; a
// point with pntRef takes the referenced point's coordinates; a 2D point has
// no height and is unusable.  A small scanner of its own reads the XML
// (elements, attributes, the five entities and character references,
// comments, CDATA); a DOCTYPE with declarations is refused.  Bytes in,
// points out; errors name FILE:LINE: field.
#pragma once

#include <string>
#include <vector>

#include "survey.hpp"

namespace lmscal {

// Whether text looks like LandXML (an XML document whose root is LandXML).
bool landxml_looks_like(const std::string &text);

std::vector<SurveyPoint> landxml_parse(const std::string &file, const std::string &text);

}  // namespace lmscal
