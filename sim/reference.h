// Reference trajectories r(t), ṙ(t), r̈(t) for the six coordinates (the modal ones are zero).
#pragma once

#include <numbers>
#include <variant>
#include <vector>

#include "sim/enum_names.h"
#include "sim/parameters.h"
#include "sim/path.h"

namespace boomsim::sim {

using boomsim::to_string;

enum class ReferenceKind {
  paper_ramp,     // the paper's r = [2π/3, πt/180, 0, 0, 0, 0]
  ramp,           // θj(t) = θj(0) + rate_j t
  quintic,        // rest-to-rest move θj_start → θj_end between start_time and end_time
  platform_path,  // the platform along straight segments, through the inverse kinematics
};

// Input shapers: the reference convolved with impulses that cancel a mode's residual vibration
// (Singer and Seering's ZV and ZVD; EI for a 5 % vibration tolerance, its undamped amplitudes).
enum class Shaper { none, zv, zvd, ei };

struct ShaperImpulse {
  double t = 0;  // [s] after the reference's own time
  double a = 0;  // the amplitudes sum to 1
};

// A shaper and the mode it cancels: its frequency [Hz] and damping ratio.
struct Shaping {
  Shaper shaper = Shaper::none;
  double frequency = 1.0;
  double damping = 0.0;

  bool operator==(const Shaping&) const = default;
};

// One struct a kind, each with its own fields and their defaults (the paper's): a field of
// another kind is not there to be read or written. Only the kinds a shaper applies to carry a
// Shaping, so a ramp cannot be given a shaper that nothing would apply. Members are `= {}` where
// their type has no default of its own, so that a designated initializer may leave them out.
struct PaperRamp {
  bool operator==(const PaperRamp&) const = default;
};

struct Ramp {
  double theta1 = 2 * std::numbers::pi / 3;
  double theta2 = 0.0;
  double theta1_rate = 0.0;
  double theta2_rate = std::numbers::pi / 180;

  bool operator==(const Ramp&) const = default;
};

struct Quintic {
  double theta1_start = 2 * std::numbers::pi / 3;
  double theta1_end = 2 * std::numbers::pi / 3;
  double theta2_start = 0.52;
  double theta2_end = 0.8;
  double start_time = 0.0;
  double end_time = 10.0;
  Shaping shaping = {};  // in the joints' space

  bool operator==(const Quintic&) const = default;
};

struct PathReference {
  PlatformPath path = {};  // with its own start_time
  Shaping shaping = {};    // in the platform's space

  bool operator==(const PathReference&) const = default;
};

struct Reference {
  // In ReferenceKind's order (reference.cc checks it), so that kind() is the index.
  std::variant<PaperRamp, Ramp, Quintic, PathReference> form;

  ReferenceKind kind() const { return static_cast<ReferenceKind>(form.index()); }
  // The job reader names the kind before its keys: a kind other than the present one starts
  // from its defaults; the same kind keeps its values. Out of line, and the way to change the
  // kind of a Reference in place: g++ 12 takes the variant's reset, inlined, for a read of
  // uninitialized vectors (a -Wmaybe-uninitialized false positive).
  void set_kind(ReferenceKind kind);

  // The platform path, or the shaping; null for a kind without one.
  const PlatformPath* path() const;
  PlatformPath* path();
  const Shaping* shaping() const;
  Shaping* shaping();

  bool operator==(const Reference&) const = default;
};

struct ReferenceSample {
  Vector6 r = Vector6::Zero();
  Vector6 r_dot = Vector6::Zero();
  Vector6 r_ddot = Vector6::Zero();
};

ReferenceSample evaluate(const Reference& reference, double t);

// The shaper's impulses (one of amplitude 1 at 0 for none); the last one's time is the delay the
// shaper adds to the move.
std::vector<ShaperImpulse> shaper_impulses(Shaper shaper, double frequency_hz, double damping);

// The times in (0, end) where r(t) is not smooth (a quintic's start and end, where its third
// derivative jumps), in order: the integrators stop there and restart, never stepping across.
std::vector<double> breakpoints(const Reference& reference, double end);

}  // namespace boomsim::sim

namespace boomsim {

template <>
struct EnumNames<sim::Shaper> {
  static constexpr std::array<std::pair<sim::Shaper, const char*>, 4> names = {{
      {sim::Shaper::none, "none"},
      {sim::Shaper::zv, "zv"},
      {sim::Shaper::zvd, "zvd"},
      {sim::Shaper::ei, "ei"},
  }};
};

template <>
struct EnumNames<sim::ReferenceKind> {
  static constexpr std::array<std::pair<sim::ReferenceKind, const char*>, 4> names = {{
      {sim::ReferenceKind::paper_ramp, "paper-ramp"},
      {sim::ReferenceKind::ramp, "ramp"},
      {sim::ReferenceKind::quintic, "quintic"},
      {sim::ReferenceKind::platform_path, "platform-path"},
  }};
};

}  // namespace boomsim
