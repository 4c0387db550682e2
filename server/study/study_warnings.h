// A study's warnings: an axis whose every value gives a variant a warning on the axis's own key
// (controller.sample_period = [1, 2, 5]: all in ms), at the axis's place in the study file.
#pragma once

#include <vector>

#include "server/job/warnings.h"
#include "server/study/study.h"

namespace boomsim::server {

// Of every grid axis (each value, or 100 spread evenly over a longer axis) and every random
// axis (its smallest and largest draws), in the file's order.
std::vector<JobWarning> study_warnings(const Study& study);

}  // namespace boomsim::server
