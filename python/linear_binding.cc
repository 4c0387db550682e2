// boomsim._boomsim.linearize: sim::linearize (what `boomsim linearize` writes into linear.json)
// as numpy arrays, with the GIL released while the run to T is simulated.
#include <complex>
#include <string>
#include <vector>

#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "server/job/job_file.h"
#include "sim/linearize.h"

namespace boomsim::python {
namespace {

namespace py = pybind11;

py::list signals(const std::vector<sim::Signal>& list) {
  py::list out;
  for (const sim::Signal& s : list) out.append(py::make_tuple(s.name, s.unit));
  return out;
}

// {"A", "B", "C", "D", "states", "inputs", "outputs" ((name, unit)), "poles", "modes" (rows of
// natural frequency [Hz], damped frequency [Hz], damping)}.
py::dict system(const sim::StateSpace& s) {
  py::dict d;
  d["A"] = s.A;
  d["B"] = s.B;
  d["C"] = s.C;
  d["D"] = s.D;
  d["states"] = signals(s.states);
  d["inputs"] = signals(s.inputs);
  d["outputs"] = signals(s.outputs);
  d["poles"] = sim::poles(s.A);
  Eigen::MatrixXd modes(0, 3);
  for (const sim::Mode& mode : sim::modes(s.A)) {
    modes.conservativeResize(modes.rows() + 1, 3);
    modes.row(modes.rows() - 1) << mode.natural_hz, mode.damped_hz, mode.damping;
  }
  d["modes"] = modes;
  return d;
}

// {"plant", "loop": systems, "loop_E1", "loop_E2", "t", "y", "input", "notes"}; a solver failure
// on the way to t raises RuntimeError with its message.
py::dict linearize(const std::shared_ptr<server::LoadedJob>& job, double t) {
  tl::expected<sim::Linearization, sim::SimulationError> model;
  {
    py::gil_scoped_release unlocked;
    model = sim::linearize(job->job.scenario, t);
  }
  if (!model)
    throw std::runtime_error("linearize: the run to t = " + std::to_string(t) +
                             " s failed at t = " + std::to_string(model.error().time_reached) +
                             " s: " + model.error().message);
  py::dict d;
  d["plant"] = system(model->plant);
  d["loop"] = system(model->loop);
  d["loop_E1"] = model->loop_E1;
  d["loop_E2"] = model->loop_E2;
  d["t"] = model->at.t;
  d["y"] = Eigen::VectorXd(model->at.y);
  d["input"] = model->at.input;
  d["notes"] = model->notes;
  return d;
}

}  // namespace

void bind_linear(py::module_& m) {
  m.def("linearize", &linearize, py::arg("job"), py::arg("t"));
}

}  // namespace boomsim::python
