// Finds and loads the render module with dlopen, relative to /proc/self/exe; checks that it is a
// module of this very build before anything calls into it.
#include "render/module.h"

#include <dlfcn.h>

#include <cstdlib>

#include <mutex>
#include <system_error>

#include "sim/version.h"

namespace boomsim::render {
namespace fs = std::filesystem;

namespace {

std::mutex folders_mutex;
std::vector<fs::path>& extra_folders() {
  static std::vector<fs::path> folders;
  return folders;
}

}  // namespace

void add_render_module_folder(const fs::path& folder) {
  std::lock_guard lock(folders_mutex);
  extra_folders().push_back(folder);
}

std::vector<fs::path> render_module_candidates() {
  std::vector<fs::path> candidates;
  {
    std::lock_guard lock(folders_mutex);
    for (const fs::path& folder : extra_folders())
      candidates.push_back((folder / kRenderModuleFile).lexically_normal());
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path dir = ec ? fs::path(".") : exe.parent_path();
  // BOOMSIM_MODULE_RELATIVE: the installed module folder relative to the installed binaries.
  candidates.push_back(dir / kRenderModuleFile);
  candidates.push_back((dir / BOOMSIM_MODULE_RELATIVE / kRenderModuleFile).lexically_normal());
  return candidates;
}

tl::expected<void*, std::string> module_entry(const fs::path& path, const char* symbol,
                                              const std::string& what,
                                              const std::string& needed_by) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept for the process's life
  if (!handle) {
    return tl::unexpected("cannot load the " + what + " " + path.string() + " (needed for " +
                          needed_by + "): " + dlerror());
  }
  return dlsym(handle, symbol);
}

namespace {

tl::expected<const RenderModule*, std::string> load(const std::string& needed_by) {
  const std::vector<fs::path> candidates = render_module_candidates();
  std::error_code ec;
  for (const fs::path& path : candidates) {
    if (!fs::exists(path, ec)) continue;
    // libgomp (MathGL's OpenMP) reads this once, as the module's closure loads: its idle threads
    // sleep instead of spinning (the default), from the parallel region a library of that
    // closure opens while it loads (about 20 ms of CPU) to MathGL's own.
    setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
    return open_module<RenderModule>(path, kRenderModuleSymbol, "render module", needed_by);
  }
  std::string looked;
  for (const fs::path& path : candidates) looked += (looked.empty() ? "" : ", ") + path.string();
  return tl::unexpected("the render module is missing (looked for " + looked +
                        "); it is needed for " + needed_by +
                        ", while runs that only write csv and metrics work without it");
}

}  // namespace

tl::expected<const RenderModule*, std::string> load_render_module(const std::string& needed_by) {
  static std::mutex mutex;
  static const RenderModule* loaded = nullptr;
  std::lock_guard lock(mutex);
  if (loaded) return loaded;
  auto module = load(needed_by);
  if (module) loaded = *module;
  return module;
}

const char* render_module_build() {
  static const std::string build = build_text() + ", compiler " __VERSION__;
  return build.c_str();
}

}  // namespace boomsim::render
