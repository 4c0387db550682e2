// Names a reader can read on a study's figures and report: a varied job key with its meaning
// and unit (from the job key rows), a metric path as words with its unit ("platform path
// cross-track, max |·| after the first second [m]" for
// platform_path.cross_track.max_abs_after_first_second).
#pragma once

#include <string>

namespace boomsim::server {

// A varied key's meaning and unit from its job key row; both empty when no row names it.
struct KeyLabel {
  std::string meaning;  // "backstepping gains"
  std::string unit;     // "1/s"
};
KeyLabel key_label(const std::string& key);

// "controller.c1: backstepping gains [1/s]"; the key alone when no row names it.
std::string key_title(const std::string& key);

// A metric path's words and unit; the path with its underscores as spaces where it is not one
// metrics.json is known to write, with no unit.
struct MetricLabel {
  std::string name;  // "platform path cross-track, max |·| after the first second"
  std::string unit;  // "m"; empty: none known, or a number without one
  // "NAME [UNIT]", or NAME.
  std::string with_unit() const { return unit.empty() ? name : name + " [" + unit + "]"; }
};
MetricLabel metric_label(const std::string& path);

}  // namespace boomsim::server
