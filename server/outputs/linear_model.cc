// linear.json, the summary and the Bode data of a sim::Linearization (see linear_model.h).
#include "server/outputs/linear_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "server/base/number_format.h"

namespace boomsim::server {
namespace {

using nlohmann::json;

json signals_json(const std::vector<sim::Signal>& signals) {
  json out = json::array();
  for (const sim::Signal& s : signals) out.push_back({{"name", s.name}, {"unit", s.unit}});
  return out;
}

json matrix_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

json system_json(const sim::StateSpace& s) {
  json poles = json::array(), modes = json::array();
  for (const std::complex<double> l : sim::poles(s.A)) poles.push_back({l.real(), l.imag()});
  for (const sim::Mode& m : sim::modes(s.A)) modes.push_back(mode_json(m));
  return {{"states", signals_json(s.states)},
          {"inputs", signals_json(s.inputs)},
          {"outputs", signals_json(s.outputs)},
          {"A", matrix_json(s.A)},
          {"B", matrix_json(s.B)},
          {"C", matrix_json(s.C)},
          {"D", matrix_json(s.D)},
          {"poles", poles},
          {"modes", modes}};
}

json named_values(const std::vector<sim::Signal>& names, const Eigen::VectorXd& v) {
  json out = json::object();
  for (std::size_t i = 0; i < names.size(); ++i) out[names[i].name] = v[static_cast<int>(i)];
  return out;
}

json vector_json(const sim::Vector6& v) {
  return std::vector<double>(v.data(), v.data() + 6);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v + 0.0);  // −0 as 0
  return buf;
}

void summarise(std::ostringstream& out, const char* title, const sim::StateSpace& s) {
  out << title << ": " << s.states.size() << " states, " << s.inputs.size() << " inputs, "
      << s.outputs.size() << " outputs; poles (of a pair, the half with Im > 0):\n";
  out << "  pole [1/s]                      natural [Hz]  damped [Hz]  damping ratio\n";
  for (const sim::Mode& m : sim::modes(s.A)) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-13s %s %-15s %-13s %-12s %s\n",
                  number(m.pole.real()).c_str(), m.pole.imag() > 0 ? "±" : " ",
                  (number(m.pole.imag()) + "i").c_str(), number(m.natural_hz).c_str(),
                  number(m.damped_hz).c_str(), number(m.damping).c_str());
    out << line;
  }
}

// MathGL TeX for a signal's name, with its unit.
std::string tex(const sim::Signal& s) {
  static const std::map<std::string, std::string> names = {
      {"theta1", "\\theta_1"}, {"theta2", "\\theta_2"}, {"q11", "q_{11}"},    {"q12", "q_{12}"},
      {"q21", "q_{21}"},       {"q22", "q_{22}"},       {"platform_x", "x"},  {"platform_y", "y"},
      {"sway_x", "x_{sway}"},  {"sway_y", "y_{sway}"},  {"tip1", "w_1(l_1)"}, {"tip2", "w_2(l_2)"}};
  std::string name = s.name;
  if (const auto it = names.find(name); it != names.end()) {
    name = it->second;
  } else if (name.rfind("r_", 0) == 0 && names.contains(name.substr(2))) {
    name = "r(" + names.at(name.substr(2)) + ")";
  } else if (name.size() == 2) {
    name = name.substr(0, 1) + "_" + name.substr(1);  // U1 → U_1, Q3 → Q_3
  }
  return name + " [" + s.unit + "]";
}

// Log-spaced frequencies from a decade below the slowest mode to a decade above the fastest.
std::vector<double> frequencies(const sim::Linearization& model) {
  double lo = INFINITY, hi = 0;
  for (const sim::StateSpace* s : {&model.plant, &model.loop}) {
    for (const sim::Mode& m : sim::modes(s->A)) {
      if (!(m.natural_hz > 1e-6)) continue;
      lo = std::min(lo, m.natural_hz);
      hi = std::max(hi, m.natural_hz);
    }
  }
  if (!(hi > 0)) lo = hi = 1;
  const double first = std::floor(std::log10(lo)) - 1, last = std::ceil(std::log10(hi)) + 1;
  constexpr int kPerDecade = 50;
  const int n = static_cast<int>((last - first) * kPerDecade);
  std::vector<double> out;
  for (int i = 0; i <= n; ++i) out.push_back(std::pow(10.0, first + i / double(kPerDecade)));
  return out;
}

render::BodeSystem bode_system(const sim::StateSpace& s, const std::string& name,
                               const std::string& title, const std::vector<double>& hz) {
  render::BodeSystem out{name, title, {}, {}, {}, hz, {}};
  for (const sim::Signal& in : s.inputs) {
    out.inputs.push_back(tex(in));
    out.input_stems.push_back(in.name);
  }
  for (const sim::Signal& o : s.outputs) out.outputs.push_back(tex(o));
  const std::vector<Eigen::MatrixXcd> h = sim::frequency_response(s, hz);
  out.response.assign(s.inputs.size(), std::vector<std::vector<std::complex<double>>>(
                                           s.outputs.size(), std::vector<std::complex<double>>()));
  for (const Eigen::MatrixXcd& at : h) {
    for (std::size_t i = 0; i < s.inputs.size(); ++i) {
      for (std::size_t o = 0; o < s.outputs.size(); ++o)
        out.response[i][o].push_back(at(static_cast<int>(o), static_cast<int>(i)));
    }
  }
  return out;
}

}  // namespace

json mode_json(const sim::Mode& m) {
  return {{"frequency_hz", m.natural_hz},
          {"damped_frequency_hz", m.damped_hz},
          {"damping", m.damping},
          {"eigenvalue", {m.pole.real(), m.pole.imag()}}};
}

json linear_json(const sim::Linearization& model, const std::string& job) {
  const sim::OperatingPoint& at = model.at;
  json closed = system_json(model.loop);
  closed["E1"] = matrix_json(model.loop_E1);
  closed["E2"] = matrix_json(model.loop_E2);
  closed["state_definition"] =
      "xi = y - E1 r - E2 r_dot (y the 12 states, r the inputs): the outputs' response to a "
      "smooth r(t), r_dot and r_ddot included, is exact; xi = y where E1 = E2 = 0";
  return {{"job", job},
          {"at", at.t},
          {"scheme", sim::kDifferenceScheme},
          {"matrix_units",
           "A[i][j] in (unit of state i)/(s unit of state j), B[i][j] in (unit of state i)/(s "
           "unit of input j), C[i][j] and D[i][j] in (unit of output i)/(unit of state or input "
           "j)"},
          {"notes", model.notes},
          {"operating_point",
           {{"t", at.t},
            {"state", named_values(model.plant.states, at.y)},
            {"input", named_values(model.plant.inputs, at.input)},
            {"reference",
             {{"r", vector_json(at.reference.r)},
              {"r_dot", vector_json(at.reference.r_dot)},
              {"r_ddot", vector_json(at.reference.r_ddot)}}}}},
          {"plant", system_json(model.plant)},
          {"closed_loop", closed}};
}

std::string linear_summary(const sim::Linearization& model, const std::string& job) {
  std::ostringstream out;
  out << job << " linearised at t = " << format_number(model.at.t) << " s ("
      << sim::kDifferenceScheme << ")\n";
  for (const std::string& note : model.notes) out << "note: " << note << "\n";
  summarise(out, "plant (from the joint commands)", model.plant);
  summarise(out, "closed loop (from the reference)", model.loop);
  return out.str();
}

render::BodeFigureData bode_data(const sim::Linearization& model, const render::FigureSpec& spec) {
  const std::vector<double> hz = frequencies(model);
  render::BodeFigureData out;
  out.spec = spec;
  out.systems.push_back(bode_system(model.plant, "plant", "plant", hz));
  if (!model.loop.inputs.empty())
    out.systems.push_back(bode_system(model.loop, "loop", "closed loop", hz));
  return out;
}

}  // namespace boomsim::server
