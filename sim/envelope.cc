// The envelope's checks at each sample: the lowest point of the bent booms, the joint ranges and
// the platform's true speed and acceleration.
#include "sim/envelope.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/model.h"

namespace boomsim::sim {
namespace {

constexpr int kPointsPerBoom = 64;

std::string where_on(const LowestPoint& low, const VehicleParameters& p) {
  char text[96];
  if (low.boom == 2 && low.s == p.l2) return "the platform";
  std::snprintf(text, sizeof text, "boom %d at %.3g m from its root", low.boom, low.s);
  return text;
}

}  // namespace

LowestPoint lowest_point(const VehicleParameters& p, const Vector6& x1) {
  LowestPoint low;
  low.y = INFINITY;
  for (int boom = 1; boom <= 2; ++boom) {
    const double l = boom == 1 ? p.l1 : p.l2;
    for (int k = 0; k <= kPointsPerBoom + 1; ++k) {
      const double s = l * k / (kPointsPerBoom + 1);
      const double y = boom_point(p, boom, x1, s).y();
      if (y < low.y) low = {y, boom, s};
    }
  }
  return low;
}

void EnvelopeMonitor::check(const Sample& s, double interval, const char* key, const char* what,
                            const char* unit, double value, std::optional<double> lo,
                            std::optional<double> hi, const std::string& where) {
  for (bool below : {true, false}) {
    const std::optional<double>& bound = below ? lo : hi;
    if (!bound) continue;
    const bool outside = below ? value < *bound : value > *bound;
    if (!outside) continue;
    outside_now_ = true;
    auto it =
        std::find_if(outcome_.violations.begin(), outcome_.violations.end(),
                     [&](const EnvelopeViolation& v) { return v.key == key && v.below == below; });
    if (it == outcome_.violations.end()) {
      EnvelopeViolation v;
      v.key = key;
      v.what = what;
      v.unit = unit;
      v.limit = *bound;
      v.below = below;
      v.first_time = s.t;
      v.first_where = where;
      v.worst_value = value;
      v.worst_time = s.t;
      outcome_.violations.push_back(v);
      it = outcome_.violations.end() - 1;
    } else if (below ? value < it->worst_value : value > it->worst_value) {
      it->worst_value = value;
      it->worst_time = s.t;
    }
    it->time_outside += interval;
  }
}

bool EnvelopeMonitor::observe(const Sample& s, double interval) {
  outside_now_ = false;
  vehicle_.load = s.load;  // the modal coordinates are in the modes of the load in force
  const LowestPoint low = lowest_point(vehicle_, s.x1);
  if (outcome_.lowest.boom == 0 || low.y < outcome_.lowest.y) {
    outcome_.lowest = low;
    outcome_.lowest_t = s.t;
  }
  check(s, interval, "envelope.ground", "lowest point", "m", low.y, envelope_.ground, std::nullopt,
        where_on(low, vehicle_));
  auto range = [&](const char* key, const char* what, double value,
                   const std::optional<std::array<double, 2>>& r) {
    if (r) check(s, interval, key, what, "rad", value, (*r)[0], (*r)[1], "");
  };
  range("vehicle.theta1_range", "theta1", s.x1[kTheta1], ranges_.theta1);
  range("vehicle.theta2_range", "theta2", s.x1[kTheta2], ranges_.theta2);
  range("vehicle.joint2_range", "joint 2 (theta2 - theta1)", s.x1[kTheta2] - s.x1[kTheta1],
        ranges_.joint2);
  auto limit = [](double v) { return v > 0 ? std::optional<double>(v) : std::nullopt; };
  check(s, interval, "envelope.platform_speed", "platform speed", "m/s", s.platform_velocity.norm(),
        std::nullopt, limit(envelope_.platform_speed), "");
  check(s, interval, "envelope.platform_accel", "platform acceleration", "m/s^2",
        s.platform_acceleration.norm(), std::nullopt, limit(envelope_.platform_accel), "");
  if (chassis_) {
    check(s, interval, "envelope.min_stability_margin", "stability margin", "", s.stability_margin,
          envelope_.min_stability_margin, std::nullopt,
          s.supports[0] < s.supports[1] ? "the rear pad lifts: tipping over the front"
                                        : "the front pad lifts: tipping over the rear");
  }
  if (outside_now_ && envelope_.on_violation == OnViolation::stop && !outcome_.stopped) {
    outcome_.stopped = true;
    outcome_.stopped_at = s.t;
  }
  return outcome_.stopped;
}

}  // namespace boomsim::sim
