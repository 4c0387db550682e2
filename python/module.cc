// boomsim._boomsim: the extension's entry point. It finds the render module relative to itself
// (Python, not a boomsim executable, is /proc/self/exe): in the build tree and where it is
// installed.
#include <dlfcn.h>

#include <filesystem>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "python/bindings.h"
#include "render/module.h"

namespace boomsim::python {
namespace {

namespace fs = std::filesystem;

void find_render_module_beside_this_extension() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&find_render_module_beside_this_extension), &info) == 0 ||
      !info.dli_fname)
    return;
  const fs::path folder = fs::path(info.dli_fname).parent_path();
  // BOOMSIM_PYTHON_MODULE_BUILD / _INSTALL: the render module's folder relative to this
  // extension's, in the build tree and installed (python/CMakeLists.txt).
  render::add_render_module_folder(folder / BOOMSIM_PYTHON_MODULE_BUILD);
  render::add_render_module_folder(folder / BOOMSIM_PYTHON_MODULE_INSTALL);
}

}  // namespace

pybind11::dict table(const std::vector<std::string>& columns, const std::vector<std::string>& units,
                     pybind11::array_t<double> data) {
  pybind11::dict out;
  out["columns"] = columns;
  out["units"] = units;
  out["data"] = std::move(data);
  return out;
}

}  // namespace boomsim::python

PYBIND11_MODULE(_boomsim, m) {
  m.doc() = "boomsim's C++ in-process: jobs, runs, the linear model and studies";
  boomsim::python::find_render_module_beside_this_extension();
  boomsim::python::bind_run(m);
  boomsim::python::bind_linear(m);
  boomsim::python::bind_study(m);
}
