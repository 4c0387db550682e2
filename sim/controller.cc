// Q = M̄[−z1 − c2 z2 − c1(x2 − ṙ) + r̈] + h(x1, x2), h from the controller's model.
#include "sim/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace boomsim::sim {

TrackingErrors tracking_errors(double c1, const Vector6& x1, const Vector6& x2,
                               const ReferenceSample& ref) {
  TrackingErrors e;
  e.z1 = x1 - ref.r;
  e.z2 = x2 + c1 * e.z1 - ref.r_dot;
  return e;
}

double lyapunov_function(double c1, const Vector6& x1, const Vector6& x2,
                         const ReferenceSample& ref) {
  const TrackingErrors e = tracking_errors(c1, x1, x2, ref);
  return 0.5 * (e.z1.squaredNorm() + e.z2.squaredNorm());
}

RigidTwoLink::RigidTwoLink(const VehicleParameters& p)
    : G11((p.m1 / 3 + p.m2 + p.load) * p.l1 * p.l1),
      G22((p.m2 / 3 + p.load) * p.l2 * p.l2),
      a((0.5 * p.m2 + p.load) * p.l1 * p.l2),
      gravity1((0.5 * p.m1 + p.m2 + p.load) * p.g * p.l1),
      gravity2((0.5 * p.m2 + p.load) * p.g * p.l2) {}

Eigen::Matrix2d RigidTwoLink::mass(const Eigen::Vector2d& theta) const {
  const double c = std::cos(theta[0] - theta[1]);
  Eigen::Matrix2d M;
  M << G11, a * c, a * c, G22;
  return M;
}

// From T = ½ G11 θ̇1² + ½ G22 θ̇2² + a cos(θ1 − θ2) θ̇1 θ̇2 (absolute angles).
Eigen::Vector2d RigidTwoLink::coriolis(const Eigen::Vector2d& theta,
                                       const Eigen::Vector2d& rate) const {
  const double s = std::sin(theta[0] - theta[1]);
  return {a * s * rate[1] * rate[1], -a * s * rate[0] * rate[0]};
}

Eigen::Vector2d RigidTwoLink::gravity(const Eigen::Vector2d& theta) const {
  return {gravity1 * std::cos(theta[0]), gravity2 * std::cos(theta[1])};
}

void computed_torque_gains(ControllerSettings& c) {
  c.kp = {401, 401};
  c.kd = {40, 40};
}

void pd_gains(ControllerSettings& c, const VehicleParameters& p, const Eigen::Vector2d& theta) {
  const Eigen::Matrix2d M = RigidTwoLink(p).mass(theta);
  for (int j = 0; j < 2; ++j) {
    c.kp[j] = 401 * M(j, j);
    c.kd[j] = 40 * M(j, j);
  }
}

namespace {

// A plug-in law's own state in `plugin`, or why there is none in `fault`.
void start_plugin(const ControllerSettings& settings, std::unique_ptr<PluginInstance>& plugin,
                  std::string& fault) {
  if (settings.kind != ControllerKind::plugin) return;
  if (!settings.plugin.opened && !settings.plugin.host) {
    fault = "controller plug-in " + settings.plugin.library + ": not opened";
    return;
  }
  auto made = PluginInstance::create(settings.plugin);
  if (made) {
    plugin = std::move(*made);
  } else {
    fault = made.error();
  }
}

}  // namespace

Controller::Controller(const ControllerSettings& settings)
    : settings_(settings), model_(settings.model), rigid_(settings.model) {
  start_plugin(settings_, plugin_, plugin_fault_);
}

// A copy shares the models (their construction is not free: a clamped-free model solves for its
// modes) but not a plug-in's state.
Controller::Controller(const Controller& other)
    : settings_(other.settings_),
      model_(other.model_),
      rigid_(other.rigid_),
      integral_(other.integral_) {
  start_plugin(settings_, plugin_, plugin_fault_);
}

Controller& Controller::operator=(const Controller& other) {
  if (this != &other) {
    settings_ = other.settings_;
    model_ = other.model_;
    rigid_ = other.rigid_;
    integral_ = other.integral_;
    plugin_.reset();
    plugin_fault_.clear();
    evaluations_ = 0;
    start_plugin(settings_, plugin_, plugin_fault_);
  }
  return *this;
}

Controller::~Controller() = default;

std::string Controller::fault() const {
  if (!plugin_fault_.empty()) return plugin_fault_;
  return plugin_ ? plugin_->fault() : std::string();
}

void Controller::integrate(double period, const Vector6& x1, const ReferenceSample& ref) {
  const ControllerSettings& c = settings_;
  if (c.kind != ControllerKind::pd) return;
  for (int j = 0; j < 2; ++j) {
    if (c.ki[j] == 0) continue;
    integral_[j] += period * (ref.r[j] - x1[j]);
    if (c.integral_limit[j] > 0) {
      const double most = c.integral_limit[j] / c.ki[j];
      integral_[j] = std::clamp(integral_[j], -most, most);
    }
  }
}

Vector6 Controller::forces(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref,
                           double t) const {
  const ControllerSettings& c = settings_;
  if (c.kind == ControllerKind::none) return Vector6::Zero();
  if (c.kind == ControllerKind::plugin) {
    const Vector6 failed = Vector6::Constant(std::numeric_limits<double>::quiet_NaN());
    if (!plugin_) return failed;
    Vector6 Q;
    // A continuous law is called again with the same inputs now and then: the first evaluations,
    // then one in 256 (a sampled law is called once a tick and may keep state).
    const bool continuous = std::holds_alternative<ContinuousTiming>(c.timing);
    const long n = evaluations_++;
    const bool check_pure = continuous && (n < 16 || n % 256 == 0);
    if (!plugin_->step(t, x1, x2, ref, check_pure, Q)) return failed;
    if (c.actuation == Actuation::joints) Q.tail<4>().setZero();
    return Q;
  }
  if (c.kind == ControllerKind::pd || c.kind == ControllerKind::computed_torque) {
    const Eigen::Vector2d theta = x1.head<2>(), rate = x2.head<2>();
    const Eigen::Vector2d e = ref.r.head<2>() - theta, e_dot = ref.r_dot.head<2>() - rate;
    const Eigen::Vector2d kp(c.kp[0], c.kp[1]), kd(c.kd[0], c.kd[1]);
    Eigen::Vector2d tau;
    if (c.kind == ControllerKind::pd) {
      tau = kp.cwiseProduct(e) + kd.cwiseProduct(e_dot) +
            Eigen::Vector2d(c.ki[0], c.ki[1]).cwiseProduct(integral_);
      if (c.gravity_compensation) tau += rigid_.gravity(theta);
    } else {
      const Eigen::Vector2d v = ref.r_ddot.head<2>() + kd.cwiseProduct(e_dot) + kp.cwiseProduct(e);
      tau = rigid_.mass(theta) * v + rigid_.coriolis(theta, rate) + rigid_.gravity(theta);
    }
    Vector6 Q = Vector6::Zero();
    Q.head<2>() = tau;
    return Q;
  }
  const TrackingErrors e = tracking_errors(c.c1, x1, x2, ref);
  const Vector6 desired_acceleration = -e.z1 - c.c2 * e.z2 - c.c1 * (x2 - ref.r_dot) + ref.r_ddot;
  const BoomModel::Terms terms = model_.terms(x1, x2);
  Vector6 Q = terms.mass * desired_acceleration + terms.bias;
  if (c.actuation == Actuation::joints) Q.tail<4>().setZero();
  return Q;
}

}  // namespace boomsim::sim
