// What a varied key and a metric path are called on a study's figures (see study_labels.h).
#include "server/study/study_labels.h"

#include <algorithm>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "server/job/job_keys.h"

namespace boomsim::server {
namespace {

// The statistics metrics.json gives per coordinate (docs/MODEL.md), as words.
const std::vector<std::pair<std::string_view, std::string_view>> kStatistics = {
    {"settling_time", "settling time"},
    {"overshoot_percent", "overshoot"},
    {"rms_after_settle", "RMS error after settling"},
    {"max_abs_after_settle", "max |error| after settling"},
    {"rms", "RMS error"},
    {"max_abs", "max |error|"},
    {"final", "final error"},
    {"initial", "initial error"},
};

// A coordinate's words and the unit of its error.
std::pair<std::string, std::string> coordinate(std::string_view c) {
  if (c == "theta1" || c == "theta2") return {"θ" + std::string(c.substr(5)), "rad"};
  if (c == "x" || c == "y") return {"platform " + std::string(c), "m"};
  if (c == "platform") return {"platform distance", "m"};
  if (c.size() == 3 && c[0] == 'q') return {std::string(c), "m"};
  return {std::string(c), ""};
}

// platform_path.cross_track.max_abs_after_first_second and its kin.
std::string path_statistic(std::string_view s) {
  if (s == "max_abs_after_first_second") return "max |·| after the first second";
  if (s == "max_abs") return "max |·|";
  if (s == "rms") return "RMS";
  return std::string(s);
}

std::vector<std::string> parts(const std::string& path) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1)
    out.push_back(path.substr(start, dot - start));
  out.push_back(path.substr(start));
  return out;
}

std::string spaced(std::string s) {
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

}  // namespace

KeyLabel key_label(const std::string& key) {
  const std::size_t dot = key.rfind('.');
  if (dot == std::string::npos) return {};
  try {
    const JobKey& row = job_key(key.substr(0, dot), key.substr(dot + 1));
    std::string meaning(row.meaning);
    meaning.erase(std::remove(meaning.begin(), meaning.end(), '`'), meaning.end());
    return {meaning, std::string(row.unit)};
  } catch (const std::logic_error&) {
    return {};
  }
}

std::string key_title(const std::string& key) {
  const KeyLabel label = key_label(key);
  std::string out = key + (label.meaning.empty() ? "" : ": " + label.meaning);
  if (!label.unit.empty()) out += " [" + label.unit + "]";
  return out;
}

MetricLabel metric_label(const std::string& path) {
  const std::vector<std::string> p = parts(path);
  for (const auto& [stat, words] : kStatistics) {
    if (p.size() == 2 && p[0] == stat) {
      const auto [name, unit] = coordinate(p[1]);
      if (stat == "overshoot_percent") return {name + " overshoot", "%"};
      return {name + ", " + std::string(words), stat == "settling_time" ? "s" : unit};
    }
  }
  if (p.size() == 3 && p[0] == "platform_path" && (p[1] == "cross_track" || p[1] == "along_track"))
    return {"platform path " + std::string(p[1] == "cross_track" ? "cross-track" : "along-track") +
                ", " + path_statistic(p[2]),
            "m"};
  if (p.size() == 2 && (p[0] == "peak_joint_torque" || p[0] == "peak_abs_Q")) {
    const bool joint = p[1] == "Q1" || p[1] == "Q2";
    return {(p[0] == "peak_joint_torque" ? "peak joint torque " : "peak |") + p[1] +
                (p[0] == "peak_abs_Q" ? "|" : ""),
            joint ? "N·m" : "N"};
  }
  if (p.size() == 3 && p[0] == "peak_deflection" && p[2] == "value")
    return {"peak deflection of " + spaced(p[1]), "m"};
  if (p.size() == 3 && p[0] == "disturbance_response")
    return {p[1] + " response, " + spaced(p[2]),
            p[2] == "recovery_time" || p[2] == "peak_at_t" ? "s" : "m"};
  return {spaced(path), ""};
}

}  // namespace boomsim::server
