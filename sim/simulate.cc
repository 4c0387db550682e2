// CVODE integration of the closed loop, sampled through CVODE's dense output so that the
// samples never influence the steps taken.
#include "sim/simulate.h"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "sim/model.h"
#include "sim/second_order_solver.h"

namespace boomsim::sim {
namespace {

struct ContextOwner {
  SUNContext ctx = nullptr;
  ContextOwner() {
    if (SUNContext_Create(nullptr, &ctx) != 0) ctx = nullptr;
  }
  ~ContextOwner() {
    if (ctx) SUNContext_Free(&ctx);
  }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

// What the C callbacks see; they never throw, they record what went wrong.
struct CallbackData {
  const Scenario* scenario;
  BoomModel plant;
  BacksteppingController controller;
  std::string last_error;  // CVODE's own message
  std::string rhs_error;   // why the right-hand side refused
  void* cvode = nullptr;
  long jacobian_rhs_evals = 0;

  Vector6 acceleration(const Vector6& x1, const Vector6& x2, const ReferenceSample& ref) const {
    return plant.accelerations(x1, x2, controller.forces(x1, x2, ref));
  }
};

int closed_loop_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
  auto* data = static_cast<CallbackData*>(user_data);
  const Eigen::Map<const Eigen::Matrix<double, 12, 1>> state(N_VGetArrayPointer(y));
  Eigen::Map<Eigen::Matrix<double, 12, 1>> rate(N_VGetArrayPointer(ydot));
  rate.head<6>() = state.tail<6>();
  rate.tail<6>() =
      data->acceleration(state.head<6>(), state.tail<6>(), evaluate(data->scenario->reference, t));
  if (!rate.allFinite()) {
    data->rhs_error = "the right-hand side is not finite at t = " + std::to_string(t) +
                      " s (the state or the forces overflow)";
    return 1;  // recoverable: CVODE retries with a smaller step, then reports
  }
  return 0;
}

// J = [[0, I], [∂a/∂x1, ∂a/∂x2]]: the top half exact (second_order_solver relies on it), the
// bottom by forward differences with CVODE's own increments, max(√ε |y_j|, √ε / w_j).
int closed_loop_jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix jacobian,
                         void* user_data, N_Vector weights, N_Vector, N_Vector) noexcept {
  auto* data = static_cast<CallbackData*>(user_data);
  if (CVodeGetErrWeights(data->cvode, weights) != CV_SUCCESS) return -1;
  const Eigen::Map<const Eigen::Matrix<double, 12, 1>> w(N_VGetArrayPointer(weights));
  const Eigen::Map<const Eigen::Matrix<double, 12, 1>> f(N_VGetArrayPointer(fy));
  Eigen::Matrix<double, 12, 1> state =
      Eigen::Map<const Eigen::Matrix<double, 12, 1>>(N_VGetArrayPointer(y));
  Eigen::Map<Eigen::Matrix<double, 12, 12>> J(SUNDenseMatrix_Data(jacobian));
  J.setZero();
  J.block<6, 6>(0, 6).setIdentity();
  const ReferenceSample ref = evaluate(data->scenario->reference, t);
  const double srur = std::sqrt(DBL_EPSILON);
  data->jacobian_rhs_evals += 12;
  for (int j = 0; j < 12; ++j) {
    const double saved = state[j];
    const double inc = std::copysign(std::max(srur * std::abs(saved), srur / w[j]), saved);
    state[j] = saved + inc;
    J.block<6, 1>(6, j) =
        (data->acceleration(state.head<6>(), state.tail<6>(), ref) - f.tail<6>()) /
        (state[j] - saved);
    state[j] = saved;
  }
  if (!J.allFinite()) {
    data->rhs_error = "the Jacobian is not finite at t = " + std::to_string(t) + " s";
    return 1;
  }
  return 0;
}

void record_error(int, const char* module, const char* function, char* msg, void* user_data) {
  auto* data = static_cast<CallbackData*>(user_data);
  data->last_error = std::string(module) + "/" + function + ": " + msg;
}

Sample make_sample(const CallbackData& data, double t, const Eigen::Matrix<double, 12, 1>& state) {
  const Scenario& s = *data.scenario;
  Sample out;
  out.t = t;
  out.x1 = state.head<6>();
  out.x2 = state.tail<6>();
  const ReferenceSample ref = evaluate(s.reference, t);
  out.r = ref.r;
  out.Q = data.controller.forces(out.x1, out.x2, ref);
  out.platform = platform_position(s.vehicle, out.x1[kTheta1], out.x1[kTheta2]);
  out.platform_ref = platform_position(s.vehicle, ref.r[kTheta1], ref.r[kTheta2]);
  out.energy = data.plant.kinetic_energy(out.x1, out.x2) + data.plant.potential_energy(out.x1);
  out.lyapunov = lyapunov_function(s.controller.c1, out.x1, out.x2, ref);
  return out;
}

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string out = name ? name : "unknown flag";
  std::free(name);
  return out;
}

void collect_statistics(void* mem, const CallbackData& data, SolverStatistics& st) {
  st.jacobian_rhs_evals = data.jacobian_rhs_evals;
  CVodeGetNumSteps(mem, &st.steps);
  CVodeGetNumRhsEvals(mem, &st.rhs_evals);
  CVodeGetNumJacEvals(mem, &st.jacobian_evals);
  CVodeGetNumLinSolvSetups(mem, &st.linear_setups);
  CVodeGetNumErrTestFails(mem, &st.error_test_fails);
  CVodeGetNumNonlinSolvIters(mem, &st.nonlinear_iters);
  CVodeGetNumNonlinSolvConvFails(mem, &st.nonlinear_conv_fails);
  CVodeGetLastStep(mem, &st.last_step);
}

}  // namespace

std::size_t sample_count(const SolverSettings& solver) {
  const double intervals = solver.duration / solver.sample_interval;
  auto n = static_cast<std::size_t>(std::floor(intervals + 1e-9));
  const bool ends_on_grid = std::abs(intervals - std::round(intervals)) < 1e-9;
  return n + 1 + (ends_on_grid ? 0 : 1);
}

tl::expected<Trajectory, SimulationError> simulate(const Scenario& scenario,
                                                   const ProgressFn& progress) {
  const auto started = std::chrono::steady_clock::now();
  const SolverSettings& cfg = scenario.solver;
  auto fail = [](std::string message, double t) {
    return tl::unexpected(SimulationError{std::move(message), t});
  };
  if (std::string why = check_parameters(scenario.vehicle); !why.empty()) {
    return fail("vehicle: " + why, 0);
  }
  if (std::string why = check_parameters(scenario.controller.model); !why.empty()) {
    return fail("controller.model: " + why, 0);
  }
  if (!(cfg.duration > 0) || !(cfg.sample_interval > 0) || !(cfg.rtol > 0) || !(cfg.atol > 0)) {
    return fail("solver settings must be positive", 0);
  }

  ContextOwner context;  // declared first so that it is destroyed last
  if (!context.ctx) return fail("SUNContext_Create failed", 0);
  std::unique_ptr<_generic_N_Vector, VectorDeleter> y(N_VNew_Serial(12, context.ctx));
  std::unique_ptr<_generic_SUNMatrix, MatrixDeleter> J(SUNDenseMatrix(12, 12, context.ctx));
  if (!y || !J) return fail("could not allocate the CVODE state", 0);
  std::unique_ptr<_generic_SUNLinearSolver, SolverDeleter> linear_solver(
      make_second_order_solver(context.ctx));
  const int lmm = cfg.method == IntegrationMethod::bdf ? CV_BDF : CV_ADAMS;
  std::unique_ptr<void, CvodeDeleter> mem(CVodeCreate(lmm, context.ctx));
  if (!linear_solver || !mem) return fail("could not create the CVODE solver", 0);

  Eigen::Map<Eigen::Matrix<double, 12, 1>> state(N_VGetArrayPointer(y.get()));
  state << scenario.initial.x1, scenario.initial.x2;

  CallbackData data{
      &scenario, BoomModel(scenario.vehicle), BacksteppingController(scenario.controller), {}, {},
      mem.get()};
  int flag = CVodeInit(mem.get(), closed_loop_rhs, 0.0, y.get());
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(mem.get(), &data);
  if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(mem.get(), record_error, &data);
  if (flag == CV_SUCCESS) flag = CVodeSStolerances(mem.get(), cfg.rtol, cfg.atol);
  if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(mem.get(), linear_solver.get(), J.get());
  if (flag == CV_SUCCESS) flag = CVodeSetJacFn(mem.get(), closed_loop_jacobian);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(mem.get(), cfg.duration);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(mem.get(), cfg.max_steps);
  if (flag == CV_SUCCESS && cfg.max_step > 0) flag = CVodeSetMaxStep(mem.get(), cfg.max_step);
  if (flag != CV_SUCCESS)
    return fail("CVODE set-up failed: " + flag_name(flag) + " " + data.last_error, 0);

  Trajectory out;
  out.vehicle = scenario.vehicle;
  const std::size_t n = sample_count(cfg);
  out.samples.reserve(n);
  // Room for a million steps up front: untouched pages cost nothing (the kernel maps them on
  // first write), and long undamped runs are spared copying their step record as it grows.
  out.steps.reserve(static_cast<std::size_t>(std::min<long>(cfg.max_steps, 1 << 20)));
  // Where the rate 1/Δ is a whole number, t = k / rate is the correctly rounded k·Δ, so that
  // runs at different rates share their sample times exactly (0.03 rather than
  // 0.030000000000000002).
  const double rate = 1.0 / cfg.sample_interval;
  const bool whole_rate = std::abs(rate - std::round(rate)) < 1e-9 * rate;
  auto sample_time = [&](std::size_t k) {
    if (k + 1 == n) return cfg.duration;
    return whole_rate ? static_cast<double>(k) / std::round(rate)
                      : static_cast<double>(k) * cfg.sample_interval;
  };
  out.samples.push_back(make_sample(data, 0.0, state));

  std::unique_ptr<_generic_N_Vector, VectorDeleter> dense(N_VNew_Serial(12, context.ctx));
  if (!dense) return fail("could not allocate the CVODE state", 0);
  Eigen::Map<Eigen::Matrix<double, 12, 1>> dense_state(N_VGetArrayPointer(dense.get()));
  std::size_t next = 1;
  int reported_percent = -1;
  double t = 0;
  while (next < n) {
    flag = CVode(mem.get(), cfg.duration, y.get(), &t, CV_ONE_STEP);
    if (flag < 0) {
      collect_statistics(mem.get(), data, out.stats);
      std::string message = flag_name(flag) + ": " + data.last_error;
      if (!data.rhs_error.empty()) message += "; " + data.rhs_error;
      return fail(message, t);
    }
    double h = 0;
    int order = 0;
    CVodeGetLastStep(mem.get(), &h);
    CVodeGetLastOrder(mem.get(), &order);
    out.steps.push_back({t, h, order});
    if (static_cast<long>(out.steps.size()) >= cfg.max_steps && t < cfg.duration) {
      collect_statistics(mem.get(), data, out.stats);
      return fail("more than simulation.max_steps = " + std::to_string(cfg.max_steps) +
                      " internal steps were needed",
                  t);
    }
    while (next < n && sample_time(next) <= t) {
      const double ts = sample_time(next);
      flag = CVodeGetDky(mem.get(), ts, 0, dense.get());
      if (flag != CV_SUCCESS) return fail("CVodeGetDky: " + flag_name(flag), t);
      out.samples.push_back(make_sample(data, ts, dense_state));
      ++next;
    }
    const int percent = static_cast<int>(100 * t / cfg.duration);
    if (progress && percent != reported_percent) {
      reported_percent = percent;
      progress(t / cfg.duration);
    }
  }
  collect_statistics(mem.get(), data, out.stats);
  out.stats.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace boomsim::sim
