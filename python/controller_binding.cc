// boomsim.run(controller=f): a Python callable as the job's law, stepped where a C plug-in is
// (sim::HostLaw), once a tick of [controller] sample_period, with the GIL taken for each call.
#include <memory>
#include <string>
#include <utility>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "python/bindings.h"
#include "server/job/job_file.h"
#include "sim/controller.h"

namespace boomsim::python {
namespace {

namespace py = pybind11;

// The callable and what it raised first. Released with the GIL held, whichever thread drops the
// last reference to the law.
struct Callable {
  py::object function;
  py::object raised;  // the first exception's value, or None
  bool interrupted = false;

  ~Callable() {
    py::gil_scoped_acquire gil;
    function = py::object();
    raised = py::object();
  }
};

std::string name_of(const py::object& f) {
  const py::object module = py::getattr(f, "__module__", py::none());
  const py::object name = py::getattr(f, "__qualname__", py::getattr(f, "__name__", py::none()));
  if (name.is_none()) return "the Python callable " + py::repr(f).cast<std::string>();
  std::string out = "the Python callable ";
  if (!module.is_none()) out += module.cast<std::string>() + ".";
  return out + name.cast<std::string>();
}

// f(t, measured, reference) -> Q as numbers: 6, or 2 (Q1, Q2) where only the joints are driven.
int step(Callable& c, bool joints, double t, const double* measured, const double* reference,
         double* Q, std::string& error) {
  py::gil_scoped_acquire gil;
  try {
    py::array_t<double> m(12, measured), r(18, reference);
    const py::object result = c.function(t, m, r);
    auto q = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(result);
    if (!q || q.ndim() != 1 || !(q.size() == 6 || (joints && q.size() == 2))) {
      PyErr_Clear();
      error = "it returned " + py::repr(result).cast<std::string>() + ", not " +
              (joints ? "2 or 6 numbers (Q1, Q2: actuation = \"joints\" applies only those)"
                      : "6 numbers (Q1..Q6)");
      return 1;
    }
    for (int i = 0; i < 6; ++i) Q[i] = i < q.size() ? q.at(i) : 0.0;
    return 0;
  } catch (py::error_already_set& e) {
    if (c.raised.is_none()) c.raised = e.value();
    if (e.matches(PyExc_KeyboardInterrupt)) c.interrupted = true;
    error = std::string("it raised ") + py::str(e.type().attr("__name__")).cast<std::string>() +
            ": " + py::str(e.value()).cast<std::string>();
    return 1;
  }
}

}  // namespace

PythonLaw::PythonLaw(const server::LoadedJob& job, const py::object& function) {
  if (!PyCallable_Check(function.ptr())) {
    throw py::type_error("controller= takes a callable f(t, measured, reference) -> Q, not " +
                         py::repr(function).cast<std::string>());
  }
  const sim::SampledTiming* sampled = job.job.scenario.sampled();
  if (!sampled) {
    throw py::value_error(
        "controller=: a Python law is called once a tick, at [controller] sample_period, and " +
        job.source +
        " has none (a continuous law): give the job [controller] sample_period > 0, e.g. 0.001 "
        "(the s of one tick)");
  }
  auto callable = std::make_shared<Callable>();
  callable->function = function;
  callable->raised = py::none();
  callable_ = callable;
  with_law_ = std::make_shared<server::LoadedJob>(job);
  sim::ControllerSettings& c = with_law_->job.scenario.controller;
  const bool joints = c.actuation == sim::Actuation::joints;
  auto law = std::make_shared<sim::HostLaw>();
  law->name = name_of(function);
  law->step = [callable, joints](double t, const double* measured, const double* reference,
                                 double* Q, std::string& error) {
    return step(*callable, joints, t, measured, reference, Q, error);
  };
  c.kind = sim::ControllerKind::plugin;
  c.plugin = sim::PluginSettings{};
  c.plugin.host = std::move(law);
}

PythonLaw::~PythonLaw() = default;

py::object PythonLaw::raised() const {
  auto callable = std::static_pointer_cast<Callable>(callable_);
  if (callable->interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return callable->raised;
}

}  // namespace boomsim::python
