// The seeded draws of a study's random axes (study_sampling.cc), for the study parser only:
// the public face of the sampling is Study::draws and inverse_normal_cdf in study.h.
#pragma once

#include <vector>

#include "server/study/study.h"

namespace boomsim::server {

// The random axes' values, [axis][sample]: one mt19937_64 stream per axis, seeded by the study's
// seed and the axis's position; Latin hypercube strata or Monte Carlo uniforms, each through the
// axis's distribution truncated to [min, max] by the inverse CDF.
std::vector<std::vector<double>> draw_samples(const Study& study);

}  // namespace boomsim::server
