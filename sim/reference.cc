// Evaluation of the reference kinds with their first two derivatives.
#include "sim/reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <utility>

namespace boomsim::sim {

// Reference::kind() is the index of the form's alternative: one a kind, in the enum's order.
using Form = decltype(Reference::form);
template <ReferenceKind K>
using Alternative = std::variant_alternative_t<static_cast<std::size_t>(K), Form>;
static_assert(std::is_same_v<Alternative<ReferenceKind::paper_ramp>, PaperRamp>);
static_assert(std::is_same_v<Alternative<ReferenceKind::ramp>, Ramp>);
static_assert(std::is_same_v<Alternative<ReferenceKind::quintic>, Quintic>);
static_assert(std::is_same_v<Alternative<ReferenceKind::platform_path>, PathReference>);
static_assert(std::variant_size_v<Form> == EnumNames<ReferenceKind>::names.size());

namespace {

// Value and derivatives of a rest-to-rest quintic from a to b over [t0, t1].
void quintic(double a, double b, double t0, double t1, double t, double& x, double& v,
             double& acc) {
  double s = 0;
  quintic_profile(b - a, t1 - t0, t - t0, s, v, acc);
  x = a + s;
}

std::vector<ShaperImpulse> impulses(const Shaping& s) {
  return shaper_impulses(s.shaper, s.frequency, s.damping);
}

// Each kind's r(t), shaped where it takes a shaper.
ReferenceSample sample(const PaperRamp&, double t) {
  ReferenceSample s;
  s.r[kTheta1] = 2 * std::numbers::pi / 3;
  s.r[kTheta2] = std::numbers::pi * t / 180;
  s.r_dot[kTheta2] = std::numbers::pi / 180;
  return s;
}

ReferenceSample sample(const Ramp& ramp, double t) {
  ReferenceSample s;
  s.r[kTheta1] = ramp.theta1 + ramp.theta1_rate * t;
  s.r[kTheta2] = ramp.theta2 + ramp.theta2_rate * t;
  s.r_dot[kTheta1] = ramp.theta1_rate;
  s.r_dot[kTheta2] = ramp.theta2_rate;
  return s;
}

ReferenceSample unshaped(const Quintic& q, double t) {
  ReferenceSample s;
  quintic(q.theta1_start, q.theta1_end, q.start_time, q.end_time, t, s.r[kTheta1], s.r_dot[kTheta1],
          s.r_ddot[kTheta1]);
  quintic(q.theta2_start, q.theta2_end, q.start_time, q.end_time, t, s.r[kTheta2], s.r_dot[kTheta2],
          s.r_ddot[kTheta2]);
  return s;
}

ReferenceSample sample(const Quintic& q, double t) {
  if (q.shaping.shaper == Shaper::none) return unshaped(q, t);
  ReferenceSample out;
  for (const ShaperImpulse& i : impulses(q.shaping)) {
    const ReferenceSample s = unshaped(q, t - i.t);
    out.r += i.a * s.r;
    out.r_dot += i.a * s.r_dot;
    out.r_ddot += i.a * s.r_ddot;
  }
  return out;
}

// Shaped in the platform's space: a convex combination of points of a segment stays on it.
ReferenceSample sample(const PathReference& ref, double t) {
  ReferenceSample s;
  Eigen::Vector2d p = Eigen::Vector2d::Zero(), v = p, a = p;
  for (const ShaperImpulse& i : impulses(ref.shaping)) {
    Eigen::Vector2d pi, vi, ai;
    platform_reference(ref.path, t - i.t, pi, vi, ai);
    p += i.a * pi, v += i.a * vi, a += i.a * ai;
  }
  const PlatformPath& path = ref.path;
  // Validation keeps the path inside the reach annulus and away from singular poses.
  if (auto pose = inverse_kinematics(path.l1, path.l2, path.elbow, p, v, a)) {
    s.r.head<2>() = pose->theta;
    s.r_dot.head<2>() = pose->rate;
    s.r_ddot.head<2>() = pose->acceleration;
  }
  return s;
}

std::vector<double> unshaped_breakpoints(const Reference& ref, double end) {
  std::vector<double> out;
  if (const PathReference* p = std::get_if<PathReference>(&ref.form)) {
    for (double t : path_breakpoints(p->path.plan))
      if (t > 0 && t < end) out.push_back(t);
    return out;
  }
  const Quintic* q = std::get_if<Quintic>(&ref.form);
  if (!q) return out;
  for (double t : {q->start_time, q->end_time}) {
    if (t > 0 && t < end && (out.empty() || t > out.back())) out.push_back(t);
  }
  return out;
}

// The form's alternative at `index` (the kind's), from its defaults.
template <std::size_t... I>
void emplace_at(Form& form, std::size_t index, std::index_sequence<I...>) {
  ((index == I ? (void)form.emplace<I>() : void()), ...);
}

}  // namespace

void Reference::set_kind(ReferenceKind kind) {
  if (kind == this->kind()) return;
  emplace_at(form, static_cast<std::size_t>(kind),
             std::make_index_sequence<std::variant_size_v<Form>>());
}

const PlatformPath* Reference::path() const {
  const PathReference* p = std::get_if<PathReference>(&form);
  return p ? &p->path : nullptr;
}

PlatformPath* Reference::path() {
  return const_cast<PlatformPath*>(std::as_const(*this).path());
}

const Shaping* Reference::shaping() const {
  if (const Quintic* q = std::get_if<Quintic>(&form)) return &q->shaping;
  if (const PathReference* p = std::get_if<PathReference>(&form)) return &p->shaping;
  return nullptr;
}

Shaping* Reference::shaping() {
  return const_cast<Shaping*>(std::as_const(*this).shaping());
}

std::vector<ShaperImpulse> shaper_impulses(Shaper shaper, double frequency_hz, double damping) {
  if (shaper == Shaper::none || !(frequency_hz > 0)) return {{0.0, 1.0}};
  const double z = std::clamp(damping, 0.0, 0.99);
  const double wd = 2 * std::numbers::pi * frequency_hz * std::sqrt(1 - z * z);
  const double half = std::numbers::pi / wd;  // half the damped period
  const double K = std::exp(-z * std::numbers::pi / std::sqrt(1 - z * z));
  switch (shaper) {
    case Shaper::zv:
      return {{0.0, 1 / (1 + K)}, {half, K / (1 + K)}};
    case Shaper::zvd: {
      const double d = (1 + K) * (1 + K);
      return {{0.0, 1 / d}, {half, 2 * K / d}, {2 * half, K * K / d}};
    }
    case Shaper::ei: {
      constexpr double V = 0.05;  // the residual vibration tolerated at the design frequency
      return {{0.0, (1 + V) / 4}, {half, (1 - V) / 2}, {2 * half, (1 + V) / 4}};
    }
    case Shaper::none:
      break;
  }
  return {{0.0, 1.0}};
}

ReferenceSample evaluate(const Reference& ref, double t) {
  return std::visit([t](const auto& kind) { return sample(kind, t); }, ref.form);
}

std::vector<double> breakpoints(const Reference& ref, double end) {
  std::vector<double> out;
  const Shaping* shaping = ref.shaping();
  if (!shaping) return out;  // the ramps: smooth, and never shaped
  for (const ShaperImpulse& i : impulses(*shaping)) {
    for (double b : unshaped_breakpoints(ref, end)) {
      if (b + i.t > 0 && b + i.t < end) out.push_back(b + i.t);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace boomsim::sim
