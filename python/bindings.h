// The Python package's extension module, boomsim._boomsim: one binder per part of the package
// (a run, the linear model, a study); the pure-Python side (python/boomsim/) wraps what they give.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace boomsim::server {
struct LoadedJob;
}

namespace boomsim::python {

// boomsim._boomsim.Job (a validated job), load_job, run, column_units.
void bind_run(pybind11::module_& m);
// boomsim._boomsim.linearize.
void bind_linear(pybind11::module_& m);
// boomsim._boomsim.study.
void bind_study(pybind11::module_& m);

// run(controller=f): the job with the Python callable f as its law (kind "plugin" with a
// sim::HostLaw), for a sampled controller only (a TypeError or ValueError otherwise).
class PythonLaw {
 public:
  PythonLaw(const server::LoadedJob& job, const pybind11::object& function);
  ~PythonLaw();
  const std::shared_ptr<server::LoadedJob>& job() const { return with_law_; }
  // What f raised first (None if nothing); raises KeyboardInterrupt if that was it.
  pybind11::object raised() const;

 private:
  std::shared_ptr<server::LoadedJob> with_law_;
  std::shared_ptr<void> callable_;
};

// A table for pandas: {"columns": names, "units": units, "data": rows x columns array}.
pybind11::dict table(const std::vector<std::string>& columns, const std::vector<std::string>& units,
                     pybind11::array_t<double> data);

}  // namespace boomsim::python
