// What `boomsim linearize`'s Bode figures are drawn from (passed to the render module; plain
// data, no drawing): each linear system's frequency response, output by input.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "render/figure_spec.h"

namespace boomsim::render {

struct BodeSystem {
  std::string name;                      // the files' stem part: "plant", "loop"
  std::string title;                     // e.g. "plant", "closed loop"
  std::vector<std::string> inputs;       // MathGL TeX with the unit: "U_1 [N m]"
  std::vector<std::string> input_stems;  // the files' input part: "U1"
  std::vector<std::string> outputs;      // MathGL TeX with the unit: "\\theta_1 [rad]"
  std::vector<double> hz;                // the frequencies, ascending [Hz]
  std::vector<std::vector<std::vector<std::complex<double>>>> response;  // [input][output][f]
};

struct BodeFigureData {
  std::vector<BodeSystem> systems;
  FigureSpec spec;  // formats and canvas
};

}  // namespace boomsim::render
