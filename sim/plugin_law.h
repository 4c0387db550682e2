// A control law in a C plug-in (include/boomsim/controller_plugin.h): the library opened once,
// checked (its ABI, its four symbols, the SHA-256 of the very bytes loaded), and each
// controller's own state in it, whose steps are checked (an error, NaN or inf, the time taken,
// a continuous law's purity).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <tl/expected.hpp>

#include "sim/parameters.h"
#include "sim/reference.h"

namespace boomsim::sim {

// An opened plug-in: its path, its SHA-256 and its entry points; loaded until the process ends
// (open_plugin gives the same one again). Several controllers may step it at once, each with its
// own state.
class PluginLibrary {
 public:
  struct Entry;
  PluginLibrary(std::string path, std::string sha256, void* handle, const Entry& entry);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::string& path() const { return path_; }
  const std::string& sha256() const { return sha256_; }
  const Entry& entry() const { return *entry_; }
  // What a crash inside this plug-in's step prints (built once: a signal handler cannot).
  const std::string& crash_note() const { return crash_note_; }

 private:
  std::string path_, sha256_, crash_note_;
  void* handle_;  // never closed
  std::unique_ptr<Entry> entry_;
};

// Opens the library at `path` (absolute), hashing the bytes it loads (read from the same open
// file); refuses another hash than `expected_sha256` where one is given, a library without the
// four symbols or of another ABI. Each message names the library.
tl::expected<std::shared_ptr<const PluginLibrary>, std::string> open_plugin(
    const std::string& path, const std::string& expected_sha256 = {});

// A law the program that runs boomsim hands in, in its own process (the Python package's
// run(controller=f)): stepped where a plug-in is, with the same io and the same checks (its
// error, NaN or inf, step_timeout). A sampled controller calls it once a tick.
struct HostLaw {
  std::string name;  // what the report and the manifest call it, e.g. "the Python callable f"
  // Writes Q[6] for (t, measured[12], reference[18]) and returns 0, or returns non-zero with
  // `error` saying why. May be called from any thread, one call at a time per controller.
  std::function<int(double t, const double* measured, const double* reference, double* Q,
                    std::string& error)>
      step;
};

// [controller] kind = "plugin": the library and what is handed to its create (or, instead of
// a library, a host law).
struct PluginSettings {
  std::string library;  // absolute
  std::string sha256;   // of the library's bytes, hex
  // [controller.parameters], in key order (TOML tables are unordered: sorted by name).
  std::vector<std::pair<std::string, double>> parameters;
  double step_timeout = 1;  // [s]: a step taking longer fails the run
  std::shared_ptr<const PluginLibrary> opened;
  std::shared_ptr<const HostLaw> host;  // set instead of a library: no library is opened

  // What the job says; the opened library is where it came from, not what it is.
  bool operator==(const PluginSettings& o) const {
    return library == o.library && sha256 == o.sha256 && parameters == o.parameters &&
           step_timeout == o.step_timeout && host == o.host;
  }
  // "controller plug-in PATH", or the host law's name: how faults begin.
  std::string law_name() const;
};

// One controller's state in a plug-in: created with the parameters, destroyed with it.
class PluginInstance {
 public:
  // The plug-in's create; its message (or that it gave none) where it refused. A host law has
  // no create: its instance is the law itself.
  static tl::expected<std::unique_ptr<PluginInstance>, std::string> create(
      const PluginSettings& settings);
  ~PluginInstance();
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  // The law's Q for what it measures (x1, x2) and the reference at t. False, with fault() set
  // for good, where the plug-in returned an error, wrote NaN or inf, took longer than
  // step_timeout, or (`check_pure`) gave another Q when called again with the same inputs.
  bool step(double t, const Vector6& x1, const Vector6& x2, const ReferenceSample& ref,
            bool check_pure, Vector6& Q);
  // The first fault, as "controller plug-in PATH: ..." (a host law: its name), or empty.
  const std::string& fault() const { return fault_; }
  long steps() const { return steps_; }

 private:
  PluginInstance(const PluginSettings& settings, void* state);
  bool call(double t, const double* measured, const double* reference, double* Q);
  bool refuse(std::string why);

  std::shared_ptr<const PluginLibrary> library_;  // null for a host law
  std::shared_ptr<const HostLaw> host_;
  std::string name_;  // law_name()
  double step_timeout_;
  void* state_;
  std::string fault_;
  long steps_ = 0;
};

// From now on, a fatal signal (SEGV, BUS, FPE, ILL, ABRT) raised inside a plug-in's step prints
// which plug-in crashed, and with what, before the process dies of it; for one-shot runs.
void report_plugin_crashes();

}  // namespace boomsim::sim
