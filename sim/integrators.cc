// CVODE (BDF, Adams) and ARKODE ERKStep behind sim/integrators.h. The C callbacks never throw;
// they record what went wrong and return a recoverable failure, so that the solver retries with a
// smaller step and then reports.
#include "sim/integrators.h"

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

#include <arkode/arkode_butcher_erk.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "sim/second_order_solver.h"

namespace boomsim::sim {

ClosedLoop::ClosedLoop(const Scenario& s) : scenario(&s), controller(s.controller) {
  plants.emplace_back(s.vehicle);
  VehicleParameters p = s.vehicle;
  for (const PayloadStep& step : s.disturbance.payload_steps) {
    p.load = step.load;
    plants.emplace_back(p);
  }
  for (int j = 0; j < 2; ++j)
    drives[j] = Drive(s.actuators.bandwidth[j], s.actuators.rate_limit[j]);
}

Vector6 ClosedLoop::commanded(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref,
                              double t) const {
  if (scenario->sensors.joint_angle == JointAngle::root_tangent) {
    Vector6 m1 = x1, m2 = x2;
    root_tangent(scenario->vehicle, m1, m2);
    return controller.forces(m1, m2, ref, t);
  }
  return controller.forces(x1, x2, ref, t);
}

Vector6 ClosedLoop::applied(double t, const Vector6& x1, const Vector6& x2,
                            const ReferenceSample& ref) const {
  if (!scenario->sampled()) return delivered(x1, commanded(x1, x2, ref, t));
  Vector6 Q = command;
  for (int j = 0; j < 2; ++j) Q[j] = drives[j].value(t);
  return to_pins(x1, Q);
}

Vector6 ClosedLoop::delivered(const Vector6& x1, const Vector6& command_now) const {
  Vector6 Q = command_now;
  for (int j = 0; j < 2; ++j) Q[j] = saturate(Q[j], scenario->actuators.torque_limit[j]);
  return to_pins(x1, Q);
}

Vector6 ClosedLoop::to_pins(const Vector6& x1, Vector6 Q) const {
  // Joints-only commands as motor torques at the pins: τ2 = U2, τ1 = U1 + U2 (so that the
  // joint angles' own forces are still U1, U2); the drives and limits act on U.
  const ControllerSettings& c = scenario->controller;
  if (c.actuation == Actuation::joints && c.torque_map == TorqueMap::pins)
    Q = pin_forces(plant().parameters(), x1, Q[0] + Q[1], Q[1]);
  for (int j = 0; j < 2; ++j) peak_applied[j] = std::max(peak_applied[j], std::abs(Q[j]));
  return Q;
}

std::uint8_t ClosedLoop::limits(double t, const Eigen::Vector2d& command_now) const {
  std::uint8_t out = 0;
  for (int j = 0; j < 2; ++j) {
    const double limit = scenario->actuators.torque_limit[j];
    if (limit > 0 && std::abs(command_now[j]) > limit) out |= kSaturated[j];
    if (scenario->sampled() && drives[j].slewing(t)) out |= kRateLimited[j];
  }
  return out;
}

void ClosedLoop::apply(double t, const Vector6& new_command) {
  for (int j = 0; j < 2; ++j) {
    drives[j].start(t, drives[j].value(t),
                    saturate(new_command[j], scenario->actuators.torque_limit[j]));
  }
  command = new_command;
}

Vector6 ClosedLoop::acceleration(double t, const Vector6& x1, const Vector6& x2,
                                 const ReferenceSample& ref) const {
  return plant_acceleration(t, x1, x2, applied(t, x1, x2, ref));
}

Vector6 ClosedLoop::plant_acceleration(double t, const Vector6& x1, const Vector6& x2,
                                       Vector6 Q) const {
  if (scenario->disturbance.windy())
    Q += wind_forces(scenario->disturbance, scenario->vehicle, t, x1, x2);
  return plant().accelerations(x1, x2, Q);
}

State ClosedLoop::initial_state() {
  State y(size());
  y.head<6>() = scenario->initial.x1;
  y.segment<6>(6) = scenario->initial.x2;
  if (!hydraulic()) return y;
  const HydraulicSettings& h = scenario->actuators.hydraulic;
  y.segment<4>(12) = holding_pressures(plant().parameters(), h, scenario->initial.x1);
  y.tail<2>().setZero();
  // The spools start at their first command, as if the loop had been running before t = 0.
  y.tail<2>() = hydraulics(0.0, y.data()).spool_command;
  return y;
}

HydraulicsNow ClosedLoop::hydraulics(double t, const double* y) const {
  return hydraulics(t, y, nullptr, nullptr);
}

HydraulicsNow ClosedLoop::hydraulics(double t, const double* y, const ReferenceSample* ref,
                                     const Vector6* command_in) const {
  const Eigen::Map<const Eigen::Matrix<double, 12 + kHydraulicStates, 1>> state(y);
  const Vector6 x1 = state.head<6>(), x2 = state.segment<6>(6);
  const HydraulicSettings& h = scenario->actuators.hydraulic;
  HydraulicsNow now;
  now.state.pressures = state.segment<4>(12);
  now.state.spool = state.tail<2>();
  if (scenario->sampled() && !ref && !command_in) {
    now.spool_command = spool_command;
    now.joint_command = command.head<2>();
  } else {
    const ReferenceSample reference = ref ? *ref : evaluate(scenario->reference, t);
    now.joint_command = command_in ? Eigen::Vector2d(command_in->head<2>())
                                   : commanded(x1, x2, reference, t).head<2>();
    now.spool_command = spool_commands(plant().parameters(), h, x1, now.joint_command,
                                       now.state.pressures, reference);
  }
  now.forces = hydraulic_forces(plant().parameters(), h, x1, x2, now.state);
  return now;
}

void ClosedLoop::update_spools(double t, const State& y) {
  const ReferenceSample ref = evaluate(scenario->reference, t);
  spool_command = spool_commands(plant().parameters(), scenario->actuators.hydraulic, y.head<6>(),
                                 command.head<2>(), y.segment<4>(12), ref);
}

bool ClosedLoop::rate(double t, const double* y, const ReferenceSample* ref,
                      const Vector6* command_in, double* ydot) {
  const Eigen::Map<const Vector12> state(y);
  Eigen::Map<Vector12> out(ydot);
  out.head<6>() = state.tail<6>();
  if (hydraulic()) {
    const HydraulicsNow now = hydraulics(t, y, ref, command_in);
    for (int j = 0; j < 2; ++j)
      peak_applied[j] = std::max(peak_applied[j], std::abs(now.forces.Q[j]));
    out.tail<6>() = plant_acceleration(t, state.head<6>(), state.tail<6>(), now.forces.Q);
    Eigen::Map<Eigen::Matrix<double, kHydraulicStates, 1>> rest(ydot + 12);
    const double spool_rate =
        2 * std::numbers::pi * scenario->actuators.hydraulic.supply.valve_bandwidth;
    rest.head<4>() = now.forces.pressure_rate;
    rest.tail<2>() = spool_rate * (now.spool_command - now.state.spool);
    if (out.allFinite() && rest.allFinite()) return true;
  } else {
    const Vector6 x1 = state.head<6>(), x2 = state.tail<6>();
    if (command_in) {
      out.tail<6>() = plant_acceleration(t, x1, x2, delivered(x1, *command_in));
    } else {
      // A sampled law is evaluated at its ticks only: between them nothing needs the reference.
      const ReferenceSample reference = ref                   ? *ref
                                        : scenario->sampled() ? ReferenceSample{}
                                                              : evaluate(scenario->reference, t);
      out.tail<6>() = acceleration(t, x1, x2, reference);
    }
    if (out.allFinite()) return true;
  }
  if (std::string fault = controller.fault(); !fault.empty()) {
    rhs_error = std::move(fault);
    return false;
  }
  rhs_error = "the right-hand side is not finite at t = " + std::to_string(t) +
              " s (the state or the forces overflow)";
  return false;
}

Matrix12 ClosedLoop::jacobian(double t, const Vector12& y, const Vector12& ydot,
                              const Vector12& w) const {
  Matrix12 J = Matrix12::Zero();
  J.block<6, 6>(0, 6).setIdentity();
  const ReferenceSample ref = evaluate(scenario->reference, t);
  const double srur = std::sqrt(DBL_EPSILON);
  Vector12 state = y;
  for (int j = 0; j < 12; ++j) {
    const double saved = state[j];
    const double inc = std::copysign(std::max(srur * std::abs(saved), srur / w[j]), saved);
    state[j] = saved + inc;
    J.block<6, 1>(6, j) =
        (acceleration(t, state.head<6>(), state.tail<6>(), ref) - ydot.tail<6>()) /
        (state[j] - saved);
    state[j] = saved;
  }
  return J;
}

namespace {

struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
using VectorPtr = std::unique_ptr<_generic_N_Vector, VectorDeleter>;

// One SUNContext per integrator, destroyed after everything made with it.
struct Context {
  SUNContext ctx = nullptr;
  Context() {
    if (SUNContext_Create(nullptr, &ctx) != 0) ctx = nullptr;
  }
  ~Context() {
    if (ctx) SUNContext_Free(&ctx);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

// What a solver's error handler and the callbacks share.
struct Callbacks {
  ClosedLoop* loop;
  void* mem = nullptr;
  std::string last_error;  // the solver's own message
  long jacobian_rhs_evals = 0;
};

void record_error(int, const char* module, const char* function, char* msg, void* user_data) {
  auto* data = static_cast<Callbacks*>(user_data);
  data->last_error = std::string(module) + "/" + function + ": " + msg;
}

int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
  auto* data = static_cast<Callbacks*>(user_data);
  if (data->loop->rate(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot))) return 0;
  // A plug-in's fault is for good: no smaller step will help.
  return data->loop->controller.fault().empty() ? 1 : -1;
}

std::string with_cause(std::string message, const Callbacks& data) {
  if (!data.last_error.empty()) message += ": " + data.last_error;
  if (!data.loop->rhs_error.empty()) message += "; " + data.loop->rhs_error;
  return message;
}

std::string owned_name(char* name) {
  std::string out = name ? name : "unknown flag";
  std::free(name);  // both solvers return a malloc'd string
  return out;
}

// ---- CVODE: BDF and Adams ----

int cvode_jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix jacobian, void* user_data,
                   N_Vector weights, N_Vector, N_Vector) noexcept {
  auto* data = static_cast<Callbacks*>(user_data);
  if (CVodeGetErrWeights(data->mem, weights) != CV_SUCCESS) return -1;
  Eigen::Map<Matrix12> J(SUNDenseMatrix_Data(jacobian));
  J = data->loop->jacobian(t, Eigen::Map<const Vector12>(N_VGetArrayPointer(y)),
                           Eigen::Map<const Vector12>(N_VGetArrayPointer(fy)),
                           Eigen::Map<const Vector12>(N_VGetArrayPointer(weights)));
  data->jacobian_rhs_evals += 12;
  if (!J.allFinite()) {
    data->loop->rhs_error = "the Jacobian is not finite at t = " + std::to_string(t) + " s";
    return data->loop->controller.fault().empty() ? 1 : -1;
  }
  return 0;
}

class Cvode final : public Integrator {
 public:
  static tl::expected<std::unique_ptr<Integrator>, std::string> create(const MethodUsed& method,
                                                                       const SolverSettings& cfg,
                                                                       ClosedLoop& loop,
                                                                       const State& y0,
                                                                       double first_stop) {
    std::unique_ptr<Cvode> c(new Cvode(loop));
    if (!c->context_.ctx) return tl::unexpected(std::string("SUNContext_Create failed"));
    // The 12 states of the booms alone: the Newton systems as 6x6 ones (second_order_solver.h);
    // with the hydraulics' states, CVODE's dense solver on its own difference-quotient Jacobian.
    const auto n = static_cast<sunindextype>(y0.size());
    const bool second_order = n == 12;
    c->second_order_ = second_order;
    c->y_.reset(N_VNew_Serial(n, c->context_.ctx));
    c->dense_.reset(N_VNew_Serial(n, c->context_.ctx));
    c->J_.reset(SUNDenseMatrix(n, n, c->context_.ctx));
    if (second_order) {
      c->solver_.reset(make_second_order_solver(c->context_.ctx));
    } else if (c->y_ && c->J_) {
      c->solver_.reset(SUNLinSol_Dense(c->y_.get(), c->J_.get(), c->context_.ctx));
    }
    c->mem_ =
        CVodeCreate(method.method == IntegrationMethod::bdf ? CV_BDF : CV_ADAMS, c->context_.ctx);
    if (!c->y_ || !c->dense_ || !c->J_ || !c->solver_ || !c->mem_)
      return tl::unexpected(std::string("could not create the CVODE solver"));
    c->data_.mem = c->mem_;
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(c->y_.get()), n) = y0;
    void* mem = c->mem_;
    int flag = CVodeInit(mem, rhs, 0.0, c->y_.get());
    if (flag == CV_SUCCESS) flag = CVodeSetUserData(mem, &c->data_);
    if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(mem, record_error, &c->data_);
    if (flag == CV_SUCCESS) flag = CVodeSStolerances(mem, cfg.rtol, cfg.atol);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxOrd(mem, method.max_order);
    if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(mem, c->solver_.get(), c->J_.get());
    if (flag == CV_SUCCESS && second_order) flag = CVodeSetJacFn(mem, cvode_jacobian);
    if (flag == CV_SUCCESS) flag = CVodeSetStopTime(mem, first_stop);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(mem, cfg.max_steps);
    if (flag == CV_SUCCESS && cfg.max_step > 0) flag = CVodeSetMaxStep(mem, cfg.max_step);
    if (flag != CV_SUCCESS)
      return tl::unexpected(with_cause("CVODE set-up failed: " + name(flag), c->data_));
    c->end_ = first_stop;
    return c;
  }

  ~Cvode() override {
    if (mem_) CVodeFree(&mem_);
  }

  tl::expected<StepTaken, std::string> step() override {
    StepTaken s;
    const int flag = CVode(mem_, end_, y_.get(), &s.t, CV_ONE_STEP);
    if (flag < 0) return tl::unexpected(with_cause(name(flag), data_));
    CVodeGetLastStep(mem_, &s.h);
    CVodeGetLastOrder(mem_, &s.order);
    return s;
  }

  tl::expected<void, std::string> restart(double next_stop, const State* replaced) override {
    if (replaced)
      Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(y_.get()), N_VGetLength(y_.get())) = *replaced;
    realtype t = 0;
    CVodeGetCurrentTime(mem_, &t);
    // CVodeReInit zeroes the counters: keep what the segments so far did.
    SolverStatistics now;
    statistics(now);
    carried_ = now;
    int flag = CVodeReInit(mem_, t, y_.get());
    if (flag == CV_SUCCESS) flag = CVodeSetStopTime(mem_, next_stop);
    if (flag != CV_SUCCESS) return tl::unexpected(with_cause("CVodeReInit: " + name(flag), data_));
    end_ = next_stop;
    return {};
  }

  tl::expected<void, std::string> dense(double t, State& y) override {
    const int flag = CVodeGetDky(mem_, t, 0, dense_.get());
    if (flag != CV_SUCCESS) return tl::unexpected("CVodeGetDky: " + name(flag));
    y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(dense_.get()),
                                          N_VGetLength(dense_.get()));
    return {};
  }

  void statistics(SolverStatistics& st) const override {
    long steps = 0, rhs = 0, jacobians = 0, setups = 0, test_fails = 0, iters = 0, conv_fails = 0;
    CVodeGetNumSteps(mem_, &steps);
    CVodeGetNumRhsEvals(mem_, &rhs);
    CVodeGetNumJacEvals(mem_, &jacobians);
    CVodeGetNumLinSolvSetups(mem_, &setups);
    CVodeGetNumErrTestFails(mem_, &test_fails);
    CVodeGetNumNonlinSolvIters(mem_, &iters);
    CVodeGetNumNonlinSolvConvFails(mem_, &conv_fails);
    st.steps = carried_.steps + steps;
    st.rhs_evals = carried_.rhs_evals + rhs;
    st.jacobian_evals = carried_.jacobian_evals + jacobians;
    st.linear_setups = carried_.linear_setups + setups;
    st.error_test_fails = carried_.error_test_fails + test_fails;
    st.nonlinear_iters = carried_.nonlinear_iters + iters;
    st.nonlinear_conv_fails = carried_.nonlinear_conv_fails + conv_fails;
    st.jacobian_rhs_evals = data_.jacobian_rhs_evals;
    if (!second_order_) {  // CVODE's own difference quotients
      long dq = 0;
      CVodeGetNumLinRhsEvals(mem_, &dq);
      st.jacobian_rhs_evals = carried_.jacobian_rhs_evals + dq;
    }
    double last = 0;
    st.last_step =
        CVodeGetLastStep(mem_, &last) == CV_SUCCESS && last != 0 ? last : carried_.last_step;
  }

 private:
  explicit Cvode(ClosedLoop& loop) : data_{&loop, nullptr, {}, 0} {}
  static std::string name(int flag) { return owned_name(CVodeGetReturnFlagName(flag)); }

  Context context_;  // first: destroyed last
  VectorPtr y_, dense_;
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> J_;
  std::unique_ptr<_generic_SUNLinearSolver, SolverDeleter> solver_;
  void* mem_ = nullptr;
  Callbacks data_;
  double end_ = 0;
  bool second_order_ = true;  // the 6x6 Newton solve and our Jacobian (12 states)
  SolverStatistics carried_;  // the counters of the segments before the last restart
};

// ---- Explicit embedded Runge-Kutta: ARKODE's tables, a fixed-size stepper ----
// ARKODE's ERKStep spends about 60 % of its time in N_Vector calls on this 12-element state
// (measured on the joints-only job: 873-1035 ms where this stepper takes the same table through
// 20 s in under 200 ms), so the tables are ARKODE's and the stepping is here, in Eigen.

ARKODE_ERKTableID table_id(ErkTable table) {
  switch (table) {
    case ErkTable::dormand_prince_7_4_5:
      return ARKODE_DORMAND_PRINCE_7_4_5;
    case ErkTable::verner_8_5_6:
      return ARKODE_VERNER_8_5_6;
    case ErkTable::fehlberg_13_7_8:
      return ARKODE_FEHLBERG_13_7_8;
  }
  return ARKODE_FEHLBERG_13_7_8;
}

struct TableDeleter {
  void operator()(ARKodeButcherTableMem* t) const { ARKodeButcherTable_Free(t); }
};

template <int N>
class ExplicitRungeKutta final : public Integrator {
  using Vec = Eigen::Matrix<double, N, 1>;

 public:
  static constexpr int kMaxStages = 13;

  static tl::expected<std::unique_ptr<Integrator>, std::string> create(const MethodUsed& method,
                                                                       const SolverSettings& cfg,
                                                                       ClosedLoop& loop,
                                                                       const State& y0,
                                                                       double first_stop) {
    std::unique_ptr<ARKodeButcherTableMem, TableDeleter> table(
        ARKodeButcherTable_LoadERK(table_id(method.erk_table)));
    if (!table || table->stages > kMaxStages || !table->d)
      return tl::unexpected(std::string("ARKODE has no embedded table ") +
                            to_string(method.erk_table));
    std::unique_ptr<ExplicitRungeKutta> e(new ExplicitRungeKutta(cfg, loop, *table));
    e->end_ = first_stop;
    e->y_ = y0;
    if (!loop.rate(0.0, e->y_.data(), e->f_.data()))
      return tl::unexpected("the right-hand side is not finite at the initial state: " +
                            loop.rhs_error);
    e->rhs_evals_ = 1;
    e->h_ = cfg.max_step > 0 ? std::min(cfg.max_step, e->initial_step()) : e->initial_step();
    return e;
  }

  tl::expected<StepTaken, std::string> step() override {
    int refusals = 0;
    while (true) {
      if (t_ >= end_) return tl::unexpected(std::string("stepped past the end of the run"));
      double h = std::min(h_, end_ - t_);
      // Less than a few ulps of t: no step can be taken any more.
      if (h < 16 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t_)))
        return tl::unexpected(fail_message("the step size fell below the resolution of t"));
      Vec y_new, error;
      if (!attempt(t_, y_, f_, h, y_new, &error)) {
        // A right-hand side that is not finite: retry with a quarter of the step, a few times.
        ++error_test_fails_;
        if (++refusals > 20) return tl::unexpected(fail_message("the right-hand side refused"));
        h_ = h / 4;
        continue;
      }
      const double e = error_norm(error, y_, y_new);
      if (!(e <= 1.0)) {
        ++error_test_fails_;
        if (++refusals > 50)
          return tl::unexpected(fail_message("the error test failed 50 times in a row"));
        h_ = h * std::max(0.2, kSafety * std::pow(std::isfinite(e) ? e : 1e10, -1.0 / (p_ + 1)));
        continue;
      }
      Vec f_new;
      if (fsal_) {
        f_new = k_[stages_ - 1];
      } else {
        if (!loop_->rate(t_ + h, y_new.data(), f_new.data())) {
          ++error_test_fails_;
          if (++refusals > 20) return tl::unexpected(fail_message("the right-hand side refused"));
          h_ = h / 4;
          continue;
        }
        ++rhs_evals_;
      }
      // Accepted: keep the step's start for the samples inside it.
      t_previous_ = t_;
      y_previous_ = y_;
      f_previous_ = f_;
      t_ = (h == end_ - t_) ? end_ : t_ + h;
      y_ = y_new;
      f_ = f_new;
      last_h_ = h;
      ++steps_;
      // A PI step controller (Gustafsson): the exponents 0.7 and 0.4 over p + 1.
      const double e_used = std::max(e, 1e-10);
      double factor =
          kSafety * std::pow(e_used, -0.7 / (p_ + 1)) * std::pow(previous_error_, 0.4 / (p_ + 1));
      factor = std::clamp(factor, 0.2, refusals > 0 ? 1.0 : 5.0);
      previous_error_ = e_used;
      h_ = h * factor;
      if (max_step_ > 0) h_ = std::min(h_, max_step_);
      return StepTaken{t_, h, q_};
    }
  }

  tl::expected<void, std::string> restart(double next_stop, const State* replaced) override {
    if (replaced) y_ = *replaced;
    // f at the stop is f of the new segment: the right-hand side may jump there.
    if (!loop_->rate(t_, y_.data(), f_.data()))
      return tl::unexpected(fail_message("the right-hand side refused at a breakpoint"));
    ++rhs_evals_;
    previous_error_ = 1e-4;
    end_ = next_stop;
    return {};
  }

  // The state at t inside the last step: a step of the same method from the step's start, so the
  // samples are as accurate as the steps and never change them.
  tl::expected<void, std::string> dense(double t, State& y) override {
    y.resize(N);
    if (t == t_) {
      y = y_;
      return {};
    }
    if (t < t_previous_ || t > t_) return tl::unexpected(std::string("sample outside the step"));
    if (t == t_previous_) {
      y = y_previous_;
      return {};
    }
    Vec at;
    if (!attempt(t_previous_, y_previous_, f_previous_, t - t_previous_, at, nullptr))
      return tl::unexpected(fail_message("the right-hand side refused at a sample"));
    y = at;
    return {};
  }

  void statistics(SolverStatistics& st) const override {
    st.steps = steps_;
    st.rhs_evals = rhs_evals_;
    st.error_test_fails = error_test_fails_;
    st.last_step = last_h_;
  }

 private:
  static constexpr double kSafety = 0.9;

  ExplicitRungeKutta(const SolverSettings& cfg, ClosedLoop& loop, const ARKodeButcherTableMem& t)
      : loop_(&loop),
        rtol_(cfg.rtol),
        atol_(cfg.atol),
        max_step_(cfg.max_step),
        stages_(t.stages),
        q_(t.q),
        p_(t.p) {
    for (int i = 0; i < stages_; ++i) {
      for (int j = 0; j < stages_; ++j) a_[i][j] = t.A[i][j];
      b_[i] = t.b[i];
      c_[i] = t.c[i];
      e_[i] = t.b[i] - t.d[i];
    }
    // First same as last: the last stage is f at the new state (Dormand-Prince).
    fsal_ = c_[stages_ - 1] == 1.0;
    for (int j = 0; j < stages_ && fsal_; ++j) fsal_ = a_[stages_ - 1][j] == b_[j];
  }

  // One step of size h from (t, y) with f = ẏ there; `error` (if asked) the embedded difference.
  bool attempt(double t, const Vec& y, const Vec& f, double h, Vec& y_new, Vec* error) {
    k_[0] = f;
    for (int i = 1; i < stages_; ++i) {
      Vec yi = y;
      for (int j = 0; j < i; ++j) {
        if (a_[i][j] != 0) yi.noalias() += (h * a_[i][j]) * k_[j];
      }
      ++rhs_evals_;
      if (!loop_->rate(t + c_[i] * h, yi.data(), k_[i].data())) return false;
    }
    y_new = y;
    for (int i = 0; i < stages_; ++i) {
      if (b_[i] != 0) y_new.noalias() += (h * b_[i]) * k_[i];
    }
    if (error) {
      error->setZero();
      for (int i = 0; i < stages_; ++i) {
        if (e_[i] != 0) error->noalias() += (h * e_[i]) * k_[i];
      }
    }
    return y_new.allFinite();
  }

  // The weighted RMS norm of CVODE and ARKODE, weights 1 / (rtol max(|y|, |y_new|) + atol).
  double error_norm(const Vec& error, const Vec& y, const Vec& y_new) const {
    const Vec scale = (rtol_ * y.cwiseAbs().cwiseMax(y_new.cwiseAbs()).array() + atol_);
    return std::sqrt(error.cwiseQuotient(scale).squaredNorm() / N);
  }

  // The usual starting step: h0 from |y| and |ẏ|, then checked against the second derivative.
  double initial_step() {
    const Vec scale = rtol_ * y_.cwiseAbs().array() + atol_;
    const double d0 = std::sqrt(y_.cwiseQuotient(scale).squaredNorm() / N);
    const double d1 = std::sqrt(f_.cwiseQuotient(scale).squaredNorm() / N);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, end_);
    const Vec y1 = y_ + h0 * f_;
    Vec f1;
    ++rhs_evals_;
    if (!loop_->rate(h0, y1.data(), f1.data())) return h0 * 1e-3;
    const double d2 = std::sqrt((f1 - f_).cwiseQuotient(scale).squaredNorm() / N) / h0;
    const double h1 = std::max(d1, d2) <= 1e-15 ? std::max(1e-6, h0 * 1e-3)
                                                : std::pow(0.01 / std::max(d1, d2), 1.0 / (q_ + 1));
    return std::min({100 * h0, h1, end_});
  }

  std::string fail_message(const std::string& why) const {
    std::string out = "ERK: at t = " + std::to_string(t_) + " s, " + why;
    if (!loop_->rhs_error.empty()) out += "; " + loop_->rhs_error;
    return out;
  }

  ClosedLoop* loop_;
  double rtol_, atol_, max_step_, end_ = 0;
  int stages_, q_, p_;
  double a_[kMaxStages][kMaxStages] = {}, b_[kMaxStages] = {}, c_[kMaxStages] = {},
         e_[kMaxStages] = {};
  bool fsal_ = false;
  Vec k_[kMaxStages];
  double t_ = 0, h_ = 0, last_h_ = 0, previous_error_ = 1e-4;
  Vec y_ = Vec::Zero(), f_ = Vec::Zero();
  double t_previous_ = 0;
  Vec y_previous_ = Vec::Zero(), f_previous_ = Vec::Zero();
  long steps_ = 0, rhs_evals_ = 0, error_test_fails_ = 0;
};

}  // namespace

tl::expected<std::unique_ptr<Integrator>, std::string> make_integrator(
    const MethodUsed& method, const SolverSettings& settings, ClosedLoop& loop, const State& y0,
    double first_stop) {
  if (y0.size() != loop.size())
    return tl::unexpected(std::string("the initial state does not have the loop's size"));
  if (method.method == IntegrationMethod::erk) {
    if (y0.size() == 12)
      return ExplicitRungeKutta<12>::create(method, settings, loop, y0, first_stop);
    return ExplicitRungeKutta<kMaxStates>::create(method, settings, loop, y0, first_stop);
  }
  return Cvode::create(method, settings, loop, y0, first_stop);
}

}  // namespace boomsim::sim
