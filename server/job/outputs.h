// What `boomsim run` can write besides metrics.json and manifest.json (always written): one enum,
// its names (the job's `outputs`, `--only`), and a set of them for the run pipeline.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <utility>
#include <vector>

#include "sim/enum_names.h"

namespace boomsim::server {

enum class Output { csv, figures, video, report };

// Every output, in the order of the job's default `outputs`.
inline constexpr std::array<Output, 4> kEveryOutput = {Output::csv, Output::figures, Output::video,
                                                       Output::report};

class OutputSet {
 public:
  OutputSet() = default;
  OutputSet(std::initializer_list<Output> outputs) {
    for (Output o : outputs) insert(o);
  }
  template <class Range>
  static OutputSet of(const Range& outputs) {
    OutputSet set;
    for (Output o : outputs) set.insert(o);
    return set;
  }

  void insert(Output o) { bits_ |= bit(o); }
  bool has(Output o) const { return (bits_ & bit(o)) != 0; }
  bool empty() const { return bits_ == 0; }
  // Whether these outputs need the render module.
  bool draws() const { return has(Output::figures) || has(Output::video); }
  bool operator==(const OutputSet&) const = default;

 private:
  static std::uint8_t bit(Output o) { return static_cast<std::uint8_t>(1u << static_cast<int>(o)); }
  std::uint8_t bits_ = 0;
};

// The columns a job may add to trajectory.csv (`[csv] columns`), each computed from the model's
// values at the sample (server/outputs/trajectory_csv_derived.h), never by differences of samples.
enum class DerivedColumn {
  cross_track,     // the platform's distance from its path (platform-path references)
  along_track,     // its closest point's arc on the path less the reference's
  platform_speed,  // |J(x1) x1'|
  platform_accel,  // |J x1'' + J' x1'|
  platform_vx,
  platform_vy,
  platform_ax,
  platform_ay,
  platform_error,  // |platform - its reference|
  joint2,          // theta2 - theta1
  sway_x,          // already there with clamped-free booms; zero for pinned-pinned ones
  sway_y,
};

}  // namespace boomsim::server

namespace boomsim {
template <>
struct EnumNames<server::Output> {
  static constexpr std::array<std::pair<server::Output, const char*>, 4> names = {{
      {server::Output::csv, "csv"},
      {server::Output::figures, "figures"},
      {server::Output::video, "video"},
      {server::Output::report, "report"},
  }};
};
template <>
struct EnumNames<server::DerivedColumn> {
  using C = server::DerivedColumn;
  static constexpr std::array<std::pair<C, const char*>, 12> names = {{
      {C::cross_track, "cross_track"},
      {C::along_track, "along_track"},
      {C::platform_speed, "platform_speed"},
      {C::platform_accel, "platform_accel"},
      {C::platform_vx, "platform_vx"},
      {C::platform_vy, "platform_vy"},
      {C::platform_ax, "platform_ax"},
      {C::platform_ay, "platform_ay"},
      {C::platform_error, "platform_error"},
      {C::joint2, "joint2"},
      {C::sway_x, "sway_x"},
      {C::sway_y, "sway_y"},
  }};
};
}  // namespace boomsim
