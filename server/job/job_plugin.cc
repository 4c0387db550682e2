// The keys of a plug-in controller (server/job/job_plugin.h).
#include "server/job/job_plugin.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace boomsim::server {
namespace fs = std::filesystem;

namespace {

bool sha256_text(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

// Why `path` (a folder on the way to a plug-in, or the plug-in) is not safe to load from.
std::string unsafe(const fs::path& path) {
  struct stat st {};
  if (lstat(path.c_str(), &st) != 0) return path.string() + ": " + std::strerror(errno);
  if (st.st_uid != 0 && st.st_uid != geteuid()) {
    return path.string() + " is owned by uid " + std::to_string(st.st_uid) +
           ", neither root nor this server's user (uid " + std::to_string(geteuid()) + ")";
  }
  if (st.st_mode & S_IWOTH) return path.string() + " is writable by others";
  return {};
}

}  // namespace

std::string plugin_dirs_refusal(const fs::path& library, const std::vector<fs::path>& dirs) {
  std::error_code ec;
  const fs::path real = fs::canonical(library, ec);
  if (ec) return library.string() + ": " + ec.message();
  std::string listed;
  for (const fs::path& dir : dirs) {
    listed += (listed.empty() ? "" : ", ") + dir.string();
    const fs::path root = fs::canonical(dir, ec);
    if (ec) continue;
    const fs::path inside = real.lexically_relative(root);
    if (inside.empty() || *inside.begin() == "..") continue;
    fs::path at = root;
    if (std::string why = unsafe(at); !why.empty()) return "plugin_dirs: " + why;
    for (const fs::path& part : inside) {
      at /= part;
      if (std::string why = unsafe(at); !why.empty()) return "plugin_dirs: " + why;
    }
    return {};
  }
  return real.string() + " is in none of this server's plugin_dirs (" +
         (listed.empty() ? std::string("none: it loads no plug-ins") : listed) + ")";
}

void read_plugin_library(Validator& v, const toml::table& t, const JobContext& context,
                         sim::PluginSettings& plugin) {
  std::string sha256;
  v.string(t, "controller", "sha256", sha256, "the library's SHA-256, 64 lower-case hex digits");
  if (!sha256.empty() && !sha256_text(sha256)) {
    v.problem(t.get("sha256")->source(), "controller.sha256", "got \"" + sha256 + "\"",
              "64 lower-case hex digits (the resolved job records the library's)");
    return;
  }
  const toml::node* node = t.get("library");
  if (!node) {
    v.problem(t.source(), "controller.library", "is missing with kind = \"plugin\"",
              "the path of the plug-in's shared object, relative to the job file");
    return;
  }
  std::string library;
  v.string(t, "controller", "library", library, "a path, relative to the job file");
  if (library.empty()) return;
  fs::path path = library;
  if (path.is_relative()) path = context.folder / path;
  path = fs::absolute(path).lexically_normal();
  plugin.library = path.string();
  if (context.plugin_dirs) {
    if (std::string why = plugin_dirs_refusal(path, *context.plugin_dirs); !why.empty()) {
      v.problem(node->source(), "controller.library", "not loaded: " + why,
                "a library inside the server's plugin_dirs");
      return;
    }
  }
  auto opened = sim::open_plugin(plugin.library, sha256);
  if (!opened) {
    v.problem(node->source(), "controller.library", opened.error(),
              "a shared object exporting include/boomsim/controller_plugin.h's four symbols, "
              "ABI 1");
    return;
  }
  plugin.opened = *opened;
  plugin.sha256 = plugin.opened->sha256();
}

void read_plugin_parameters(Validator& v, const toml::table& t, sim::PluginSettings& plugin) {
  const toml::table* table = v.table(t, "controller", "parameters");
  if (!table) return;
  // toml++ keeps a table's keys sorted: the key order is the names' order.
  for (const auto& [key, node] : *table) {
    const std::string name(key.str());
    double value = 0;
    if (name.find_first_not_of(
            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
        std::string::npos) {
      v.problem(node.source(), "controller.parameters", "got the key \"" + name + "\"",
                "bare keys: letters, digits, '_' and '-'");
      continue;
    }
    if (!node.is_number()) {
      v.problem(node.source(), "controller.parameters." + name,
                std::string("got ") + type_name(node.type()), "a finite number");
      continue;
    }
    if (v.number(*table, "controller.parameters", name, value, Bound{-1e300, 1e300}))
      plugin.parameters.emplace_back(name, value);
  }
}

void try_plugin_create(Validator& v, const toml::table& t, const sim::PluginSettings& plugin) {
  if (!plugin.opened) return;
  auto made = sim::PluginInstance::create(plugin);
  if (made) return;
  const toml::node* at = t.get("parameters");
  v.problem(at ? at->source() : t.get("library")->source(),
            at ? "controller.parameters" : "controller.library", made.error(),
            "parameters the plug-in's create accepts");
}

}  // namespace boomsim::server
