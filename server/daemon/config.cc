// boomsimd's config: the TOML file parsed by the one validator (every problem names the file,
// line and key), the machine-dependent defaults, and what a reload keeps.
#include "server/daemon/config.h"

#include <grp.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <thread>
#include <tuple>

#include <toml++/toml.h>

#include "server/job/job.h"
#include "server/job/job_keys.h"
#include "server/job/key_rows.h"
#include "server/job/validator.h"

namespace boomsim::server {
namespace {

// plugin_dirs: the folders controller plug-ins may come from (absolute paths; none by default:
// a job with a plug-in is REJECTED). Their owners and modes are checked at each job.
void read_plugin_dirs(Validator& v, const toml::table& t, std::vector<std::filesystem::path>& out) {
  const toml::node* node = t.get("plugin_dirs");
  if (!node) return;
  const char* accepted = "an array of absolute folder paths without ':'";
  const toml::array* dirs = node->as_array();
  if (!dirs) {
    v.problem(node->source(), "plugin_dirs", std::string("got ") + type_name(node->type()),
              accepted);
    return;
  }
  for (std::size_t i = 0; i < dirs->size(); ++i) {
    const auto* dir = dirs->get(i)->as_string();
    if (!dir || !std::filesystem::path(dir->get()).is_absolute() ||
        dir->get().find(':') != std::string::npos) {
      v.problem(dirs->get(i)->source(), "plugin_dirs[" + std::to_string(i) + "]",
                dir ? "got \"" + dir->get() + "\"" : "got " + describe_node(*dirs->get(i)),
                accepted);
      continue;
    }
    out.emplace_back(dir->get());
  }
}

}  // namespace

tl::expected<DaemonConfig, std::string> parse_daemon_config(const std::string& text,
                                                            const std::string& source) {
  Validator v(source);
  const std::optional<toml::table> parsed = v.parse(text);
  if (!parsed) return tl::unexpected(v.message());
  const toml::table& t = *parsed;
  v.reject_unknown_keys(
      t, "",
      {"workers",     "max_attempts",  "max_lost",     "requeue_on_signal", "wall_time",
       "cpu_time",    "memory_mib",    "output_mib",   "llvmpipe_threads",  "rescan_interval",
       "settle_time", "grace_period",  "cancel_grace", "validate_time",     "max_duration",
       "max_pixels",  "max_fps",       "max_frames",   "max_steps",         "worker",
       "group",       "share_results", "strict",       "plugin_dirs"});
  DaemonConfig c;
  // Counts are integers (2.5 workers is a mistake, not 2); times and sizes are numbers.
  for (auto [key, out, lo, hi] : {std::tuple{"workers", &c.workers, 0L, 256L},
                                  {"max_attempts", &c.max_attempts, 1L, 100L},
                                  {"max_lost", &c.max_lost, 0L, 1000L},
                                  {"llvmpipe_threads", &c.llvmpipe_threads, 0L, 256L}}) {
    long value = *out;
    v.integer(t, "", key, value, lo, hi);
    *out = static_cast<int>(value);
  }
  // A server's limits on a job's keys end where the keys' own bounds do.
  const JobLimitBounds limits = job_limit_bounds();
  long fps = c.limits.max_fps;
  v.integer(t, "", "max_fps", fps, limits.max_fps);
  c.limits.max_fps = static_cast<int>(fps);
  v.integer(t, "", "max_pixels", c.limits.max_pixels, limits.max_pixels);
  v.integer(t, "", "max_frames", c.limits.max_frames, limits.max_frames);
  v.integer(t, "", "max_steps", c.limits.max_steps, limits.max_steps);
  for (auto [key, out, bound] : {std::tuple{"wall_time", &c.wall_time, Bound{1, 1e7}},
                                 {"cpu_time", &c.cpu_time, Bound{1, 1e7}},
                                 {"memory_mib", &c.memory_mib, Bound{0, 1e7}},
                                 {"output_mib", &c.output_mib, Bound{1, 1e7}},
                                 {"rescan_interval", &c.rescan_interval, Bound{0.05, 3600}},
                                 {"settle_time", &c.settle_time, Bound{0, 3600}},
                                 {"grace_period", &c.grace_period, Bound{0, 86400}},
                                 {"cancel_grace", &c.cancel_grace, Bound{0, 3600}},
                                 {"validate_time", &c.validate_time, Bound{0.1, 3600}},
                                 {"max_duration", &c.limits.max_duration, limits.max_duration}}) {
    v.number(t, "", key, *out, bound);
  }
  v.boolean(t, "", "requeue_on_signal", c.requeue_on_signal);
  v.boolean(t, "", "share_results", c.access.share_results);
  v.boolean(t, "", "strict", c.strict);
  if (const toml::node* group = t.get("group")) {
    const char* accepted = "a group name or a gid (an integer from 0 to 4294967294)";
    if (auto gid = group->as_integer()) {
      if (gid->get() >= 0 && gid->get() < 4294967295LL) {
        c.access.group = static_cast<long>(gid->get());
      } else {
        v.problem(group->source(), "group", "got " + std::to_string(gid->get()), accepted);
      }
    } else if (auto name = group->as_string()) {
      ::group entry{}, *found = nullptr;
      char buffer[16384];
      if (getgrnam_r(name->get().c_str(), &entry, buffer, sizeof buffer, &found) == 0 && found) {
        c.access.group = static_cast<long>(found->gr_gid);
      } else {
        v.problem(group->source(), "group", "no group \"" + name->get() + "\" on this machine",
                  accepted);
      }
    } else {
      v.problem(group->source(), "group", std::string("got ") + type_name(group->type()), accepted);
    }
  }
  read_plugin_dirs(v, t, c.plugin_dirs);
  std::string worker;
  v.string(t, "", "worker", worker, "the path of the boomsim binary");
  if (!worker.empty()) c.worker = worker;
  if (!v.ok()) return tl::unexpected(v.message());
  return c;
}

std::string plugin_dirs_argument(const DaemonConfig& config) {
  std::string out;
  for (const std::filesystem::path& dir : config.plugin_dirs)
    out += (out.empty() ? "" : ":") + dir.string();
  return out;
}

namespace boomsimd {

int machine_cores() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

DaemonConfig with_defaults(DaemonConfig config, int cores) {
  if (config.workers <= 0) config.workers = std::max(1, cores / 2);
  if (config.llvmpipe_threads <= 0) {
    // Each worker's video encoder needs a core of its share too.
    config.llvmpipe_threads = std::max(1, cores / config.workers - 1);
  }
  return config;
}

DaemonConfig reloaded_config(DaemonConfig parsed, const DaemonConfig& running, int workers_option,
                             int cores) {
  // What the command line settled stays: the worker binary found beside boomsimd, --workers.
  if (parsed.worker.empty()) parsed.worker = running.worker;
  if (workers_option > 0) parsed.workers = workers_option;
  return with_defaults(std::move(parsed), cores);
}

}  // namespace boomsimd
}  // namespace boomsim::server
