// boomsim._boomsim's jobs and runs: a job's text validated as `boomsim validate` does, run through
// the same pipeline as `boomsim run` (server/run), in memory or into a folder, with the GIL
// released while it simulates; the trajectory's columns as server/outputs' CSV defines them.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "server/job/job_file.h"
#include "server/job/outputs.h"
#include "server/outputs/trajectory_csv.h"
#include "server/outputs/trajectory_csv_derived.h"
#include "server/run/run.h"
#include "sim/enum_names.h"

namespace boomsim::python {
namespace {

namespace py = pybind11;
using server::LoadedJob;

// (file, line, column, key, message) of each warning.
py::list warning_tuples(const std::vector<server::JobWarning>& warnings) {
  py::list out;
  for (const server::JobWarning& w : warnings)
    out.append(py::make_tuple(w.file, w.line, w.column, w.key, w.message));
  return out;
}

// (job or None, the problems as the CLI prints them).
py::tuple load_job(std::string text, std::string source) {
  auto loaded = server::load_job_text(std::move(text), std::move(source));
  if (!loaded) return py::make_tuple(py::none(), loaded.error().problems);
  return py::make_tuple(std::make_shared<LoadedJob>(std::move(*loaded)), py::list());
}

server::OutputSet output_set(const std::vector<std::string>& names) {
  server::OutputSet set;
  for (const std::string& name : names) {
    auto output = enum_from_name<server::Output>(name);
    if (!output) {
      std::string accepted;
      for (server::Output o : server::kEveryOutput)
        accepted += (accepted.empty() ? "" : ", ") + std::string(to_string(o));
      throw py::value_error("outputs: unknown output '" + name + "'; accepted: " + accepted);
    }
    set.insert(*output);
  }
  return set;
}

py::dict trajectory_table(const LoadedJob& job, const sim::Trajectory& trajectory) {
  const auto columns = server::trajectory_csv_columns(job.job.scenario, job.job.csv_columns);
  std::vector<std::string> names, units;
  for (const server::CsvColumn& c : columns) {
    names.push_back(c.name);
    units.push_back(c.unit);
  }
  py::array_t<double> data({trajectory.samples.size(), columns.size()});
  auto cell = data.mutable_unchecked<2>();
  for (std::size_t i = 0; i < trajectory.samples.size(); ++i)
    for (std::size_t j = 0; j < columns.size(); ++j)
      cell(i, j) = columns[j].get(trajectory.samples[i]);
  return table(names, units, std::move(data));
}

// measured.csv's columns (t and x1, x2 as the controller saw them), named and in units as the
// trajectory's.
py::object measured_table(const sim::Trajectory& trajectory) {
  if (trajectory.measured.empty()) return py::none();
  std::map<std::string, std::string> unit_of;
  for (const server::CsvColumn& c : server::trajectory_columns()) unit_of[c.name] = c.unit;
  std::vector<std::string> names = {"t"};
  for (const char* name : sim::kCoordinateNames) names.emplace_back(name);
  for (const char* name : sim::kCoordinateNames) names.push_back(std::string(name) + "_dot");
  std::vector<std::string> units;
  for (const std::string& name : names) units.push_back(unit_of.at(name));
  py::array_t<double> data({trajectory.measured.size(), names.size()});
  auto cell = data.mutable_unchecked<2>();
  for (std::size_t i = 0; i < trajectory.measured.size(); ++i) {
    const sim::MeasuredSample& m = trajectory.measured[i];
    cell(i, 0) = m.t;
    for (int k = 0; k < 6; ++k) {
      cell(i, 1 + k) = m.x1[k];
      cell(i, 7 + k) = m.x2[k];
    }
  }
  return table(names, units, std::move(data));
}

py::dict steps_table(const sim::Trajectory& trajectory) {
  py::array_t<double> data({trajectory.steps.size(), std::size_t{3}});
  auto cell = data.mutable_unchecked<2>();
  for (std::size_t i = 0; i < trajectory.steps.size(); ++i) {
    cell(i, 0) = trajectory.steps[i].t;
    cell(i, 1) = trajectory.steps[i].h;
    cell(i, 2) = trajectory.steps[i].order;
  }
  return table({"t", "h", "order"}, {"s", "s", ""}, std::move(data));
}

// {"trajectory", "measured", "steps": tables, "metrics", "manifest": JSON text, "left_envelope"},
// or {"exit_code": what `boomsim run` would exit with, "message"}.
py::dict run(std::shared_ptr<LoadedJob> job, const std::vector<std::string>& outputs,
             std::optional<std::string> out, bool force, const py::object& controller) {
  const server::OutputSet set = output_set(outputs);
  std::optional<PythonLaw> law;
  if (!controller.is_none()) {
    law.emplace(*job, controller);
    job = law->job();
  }
  if (!out && !(set == server::OutputSet{} || set == server::OutputSet{server::Output::csv}))
    throw py::value_error("outputs other than csv are files: give out= a folder to write them");
  tl::expected<server::RunResult, server::RunFailure> result;
  {
    py::gil_scoped_release unlocked;
    server::ProgressLine quiet{server::ProgressLine::Quiet{}};
    if (!out) {
      result = server::run_in_memory(*job, quiet);
    } else {
      server::RunResult kept;
      server::RunSettings settings;
      settings.keep = &kept;
      auto end = server::run_job(*job, *out, set, quiet,
                                 force ? server::Replace::anything : server::Replace::earlier_run,
                                 settings);
      if (end)
        result = std::move(kept);
      else
        result = tl::unexpected(end.error());
    }
  }
  py::dict d;
  if (!result) {
    d["exit_code"] = server::exit_code_of(result.error().kind);
    d["message"] = result.error().message;
    if (law) d["raised"] = law->raised();
    return d;
  }
  d["trajectory"] = trajectory_table(*job, result->trajectory);
  d["measured"] = measured_table(result->trajectory);
  d["steps"] = steps_table(result->trajectory);
  d["metrics"] = result->metrics.dump();
  d["manifest"] = result->manifest.dump();
  d["left_envelope"] = result->left_envelope();
  return d;
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<LoadedJob, std::shared_ptr<LoadedJob>>(m, "Job", "a validated job (load_job)")
      .def_property_readonly("name", [](const LoadedJob& j) { return j.job.name; })
      .def_property_readonly("source", [](const LoadedJob& j) { return j.source; })
      .def_property_readonly("duration",
                             [](const LoadedJob& j) { return j.job.scenario.solver.duration; })
      .def_property_readonly("warnings",
                             [](const LoadedJob& j) { return warning_tuples(j.warnings); })
      .def_property_readonly("resolved_toml",
                             [](const LoadedJob& j) { return server::resolved_job_toml(j.job); });
  m.def("load_job", &load_job, py::arg("text"), py::arg("source"),
        "(Job, []) for a valid job's text, (None, problems) for an invalid one");
  m.def("run", &run, py::arg("job"), py::arg("outputs"), py::arg("out"), py::arg("force"),
        py::arg("controller"));
  m.def("default_job_text", [] { return std::string(server::default_job_text()); });
  m.def("column_units", [] {
    std::map<std::string, std::string> units;
    for (const server::CsvColumn& c : server::trajectory_columns(~0u)) units[c.name] = c.unit;
    return units;
  });
}

}  // namespace boomsim::python
