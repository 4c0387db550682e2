// boomsim._boomsim.study: a study file run as `boomsim study run` runs it (server/study: the
// folder, the variants on worker threads with the GIL released, the summary, video_for, the
// report); pandas reads the summary (python/boomsim/_study.py).
#include <filesystem>
#include <string>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "server/study/study.h"
#include "server/study/study_report.h"
#include "server/study/study_run.h"

namespace boomsim::python {
namespace {

namespace py = pybind11;
namespace fs = std::filesystem;

// The study's problems (as the CLI prints them; nothing run), or {} once DIR holds the study
// with its summary and report, "completed", "failed", "missing" counted; what stopped the study
// raises RuntimeError.
py::dict study(const std::string& text, const std::string& path, const std::string& out, int jobs) {
  py::dict d;
  auto parsed = server::parse_study(text, path);
  if (!parsed) {
    d["problems"] = parsed.error().problems;
    return d;
  }
  std::string error;
  server::VariantCounts counts;
  {
    py::gil_scoped_release unlocked;
    auto folder = server::open_study_folder(*parsed, text, out);
    if (!folder) {
      error = folder.error();
    } else {
      const auto todo = server::variants_to_run(*folder, /*include_failed=*/true);
      auto outcome = server::run_variants(*folder, todo, jobs, /*progress=*/false);
      auto summary = outcome ? server::write_summary(*folder)
                             : tl::expected<server::VariantCounts, std::string>(
                                   tl::unexpected("study stopped: " + outcome.error()));
      if (!summary) {
        error = summary.error();
      } else if (auto v = server::render_study_videos(*folder); !v) {
        error = "video_for: " + v.error();
      } else if (auto r = server::write_study_report(*folder); !r) {
        error = "the study report: " + r.error();
      } else {
        counts = *summary;
      }
    }
  }
  if (!error.empty()) throw std::runtime_error(error);
  d["completed"] = counts.completed;
  d["failed"] = counts.failed;
  d["missing"] = counts.missing;
  d["envelope"] = counts.envelope;
  return d;
}

}  // namespace

void bind_study(py::module_& m) {
  m.def("study", &study, py::arg("text"), py::arg("path"), py::arg("out"), py::arg("jobs"));
  m.def("available_cpus", &server::available_cpus);
}

}  // namespace boomsim::python
