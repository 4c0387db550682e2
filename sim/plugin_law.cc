// Loading and stepping C controller plug-ins (sim/plugin_law.h). The library is hashed from the
// file descriptor it is loaded through (/proc/self/fd/N), so the hash is that of what runs; a
// library stays loaded until the process ends.
#include "sim/plugin_law.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <vector>

#include <openssl/evp.h>

#include "boomsim/controller_plugin.h"

namespace boomsim::sim {

struct PluginLibrary::Entry {
  decltype(&boomsim_controller_abi) abi;
  decltype(&boomsim_controller_create) create;
  decltype(&boomsim_controller_step) step;
  decltype(&boomsim_controller_destroy) destroy;
};

namespace {

constexpr int kErrorSize = 512;

// The note a crash handler prints: the plug-in whose step this thread is in, or null.
thread_local const std::string* current_crash_note = nullptr;

std::string hex(const unsigned char* bytes, unsigned length) {
  static constexpr char digits[] = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < length; ++i) {
    out += digits[bytes[i] >> 4];
    out += digits[bytes[i] & 15];
  }
  return out;
}

tl::expected<std::string, std::string> sha256_of(int fd) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    return tl::unexpected(std::string("SHA-256 is not available"));
  std::array<char, 1 << 16> buffer;
  for (off_t at = 0;;) {
    const ssize_t n = pread(fd, buffer.data(), buffer.size(), at);
    if (n < 0) return tl::unexpected(std::string("cannot read it: ") + std::strerror(errno));
    if (n == 0) break;
    EVP_DigestUpdate(ctx.get(), buffer.data(), static_cast<std::size_t>(n));
    at += n;
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned length = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &length);
  return hex(digest, length);
}

struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

PluginLibrary::PluginLibrary(std::string path, std::string sha256, void* handle, const Entry& entry)
    : path_(std::move(path)),
      sha256_(std::move(sha256)),
      crash_note_("boomsim: the controller plug-in " + path_ +
                  " crashed in boomsim_controller_step with "),
      handle_(handle),
      entry_(std::make_unique<Entry>(entry)) {}

PluginLibrary::~PluginLibrary() = default;  // loaded for good (open_plugin)

namespace {

// The libraries this process loaded, for good: each through /proc/self/fd/N of a descriptor
// that stays open, so that no later library is ever given a name the loader already knows (it
// matches names before files: a reused N would give the old library back).
struct Loaded {
  std::string path;
  dev_t device;
  ino_t inode;
  std::shared_ptr<const PluginLibrary> library;
};
std::mutex loaded_mutex;
std::vector<Loaded> loaded;

}  // namespace

tl::expected<std::shared_ptr<const PluginLibrary>, std::string> open_plugin(
    const std::string& path, const std::string& expected_sha256) {
  auto fail = [&](const std::string& why) {
    return tl::unexpected("controller plug-in " + path + ": " + why);
  };
  FileDescriptor file{open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) return fail(std::string("cannot open it: ") + std::strerror(errno));
  struct stat st {};
  if (fstat(file.fd, &st) != 0) return fail(std::string("cannot stat it: ") + std::strerror(errno));
  auto sha256 = sha256_of(file.fd);
  if (!sha256) return fail(sha256.error());
  if (!expected_sha256.empty() && *sha256 != expected_sha256) {
    return fail("its SHA-256 is " + *sha256 + ", not the " + expected_sha256 +
                " the job records (the library changed since)");
  }
  const std::lock_guard<std::mutex> lock(loaded_mutex);
  for (const Loaded& l : loaded) {
    if (l.path == path && l.device == st.st_dev && l.inode == st.st_ino &&
        l.library->sha256() == *sha256)
      return l.library;
  }
  const std::string by_fd = "/proc/self/fd/" + std::to_string(file.fd);
  void* handle = dlopen(by_fd.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) return fail(std::string("cannot load it: ") + dlerror());
  PluginLibrary::Entry entry{};
  const char* missing = nullptr;
  auto find = [&](auto& slot, const char* name) {
    slot = reinterpret_cast<std::remove_reference_t<decltype(slot)>>(dlsym(handle, name));
    if (!slot && !missing) missing = name;
  };
  find(entry.abi, "boomsim_controller_abi");
  find(entry.create, "boomsim_controller_create");
  find(entry.step, "boomsim_controller_step");
  find(entry.destroy, "boomsim_controller_destroy");
  file.fd = -1;  // the library's name from now on: kept open with it
  if (missing) {
    return fail(std::string("it has no symbol ") + missing +
                " (include/boomsim/controller_plugin.h names the four a plug-in exports)");
  }
  if (const int abi = entry.abi(); abi != BOOMSIM_CONTROLLER_ABI) {
    return fail("its boomsim_controller_abi() is " + std::to_string(abi) + ", this boomsim's is " +
                std::to_string(BOOMSIM_CONTROLLER_ABI) + " (rebuild it against this header)");
  }
  auto library = std::make_shared<const PluginLibrary>(path, *sha256, handle, entry);
  loaded.push_back({path, st.st_dev, st.st_ino, library});
  return library;
}

std::string PluginSettings::law_name() const {
  return host ? host->name : "controller plug-in " + library;
}

PluginInstance::PluginInstance(const PluginSettings& settings, void* state)
    : library_(settings.host ? nullptr : settings.opened),
      host_(settings.host),
      name_(settings.law_name()),
      step_timeout_(settings.step_timeout),
      state_(state) {}

PluginInstance::~PluginInstance() {
  if (state_ && library_) library_->entry().destroy(state_);
}

tl::expected<std::unique_ptr<PluginInstance>, std::string> PluginInstance::create(
    const PluginSettings& settings) {
  if (settings.host) return std::unique_ptr<PluginInstance>(new PluginInstance(settings, nullptr));
  const PluginLibrary& library = *settings.opened;
  std::vector<const char*> keys;
  std::vector<double> values;
  for (const auto& [key, value] : settings.parameters) {
    keys.push_back(key.c_str());
    values.push_back(value);
  }
  std::array<char, kErrorSize> error{};
  void* state = library.entry().create(static_cast<int>(keys.size()), keys.data(), values.data(),
                                       error.data(), kErrorSize);
  error.back() = '\0';
  if (!state) {
    return tl::unexpected("controller plug-in " + library.path() + ": its create refused: " +
                          (error[0] ? error.data() : "(it gave no message)"));
  }
  return std::unique_ptr<PluginInstance>(new PluginInstance(settings, state));
}

bool PluginInstance::refuse(std::string why) {
  if (fault_.empty()) fault_ = name_ + ": " + std::move(why);
  return false;
}

bool PluginInstance::call(double t, const double* measured, const double* reference, double* Q) {
  std::array<char, kErrorSize> error;  // not cleared: a step's cost is a few nanoseconds
  error[0] = '\0';
  std::string host_error;
  boomsim_controller_io io{t, measured, reference, Q};
  const auto started = std::chrono::steady_clock::now();
  int status;
  if (host_) {
    status = host_->step(t, measured, reference, Q, host_error);
  } else {
    current_crash_note = &library_->crash_note();
    status = library_->entry().step(state_, &io, error.data(), kErrorSize);
    current_crash_note = nullptr;
  }
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ++steps_;
  error.back() = '\0';
  auto at = [t] { return " at t = " + std::to_string(t) + " s"; };  // only for a fault
  if (status != 0 && host_) {
    return refuse(host_error.empty() ? "it failed" : host_error);  // the run names the time
  }
  if (status != 0) {
    return refuse("its step returned " + std::to_string(status) + at() + ": " +
                  (error[0] ? error.data() : "(it gave no message)"));
  }
  if (took > step_timeout_) {
    return refuse("its step took " + std::to_string(took) + " s" + at() +
                  ", longer than controller.step_timeout = " + std::to_string(step_timeout_) +
                  " s");
  }
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(Q[i])) {
      return refuse("its step wrote Q[" + std::to_string(i) + "] = " + std::to_string(Q[i]) + at() +
                    " (every Q must be finite)");
    }
  }
  return true;
}

bool PluginInstance::step(double t, const Vector6& x1, const Vector6& x2,
                          const ReferenceSample& ref, bool check_pure, Vector6& Q) {
  if (!fault_.empty()) return false;
  std::array<double, 12> measured;
  std::array<double, 18> reference;
  for (int i = 0; i < 6; ++i) {
    measured[i] = x1[i];
    measured[6 + i] = x2[i];
    reference[i] = ref.r[i];
    reference[6 + i] = ref.r_dot[i];
    reference[12 + i] = ref.r_ddot[i];
  }
  std::array<double, 6> out{};
  if (!call(t, measured.data(), reference.data(), out.data())) return false;
  if (check_pure) {
    std::array<double, 6> again{};
    if (!call(t, measured.data(), reference.data(), again.data())) return false;
    if (std::memcmp(out.data(), again.data(), sizeof out) != 0) {
      return refuse("two steps with the same inputs at t = " + std::to_string(t) +
                    " s gave different Q: a continuous law (sample_period = 0) is evaluated "
                    "whenever the integrator needs it and must be a pure function of its "
                    "inputs; keep state only with sample_period > 0");
    }
  }
  for (int i = 0; i < 6; ++i) Q[i] = out[i];
  return true;
}

namespace {

const char* signal_name(int signal) {
  switch (signal) {
    case SIGSEGV:
      return "SIGSEGV";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGABRT:
      return "SIGABRT";
    default:
      return "a fatal signal";
  }
}

void write_all(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

// Async-signal-safe: writes, then returns with the default action restored (SA_RESETHAND), so
// that the faulting instruction (or abort's raise) kills the process with the same signal.
void on_fatal_signal(int signal) {
  if (const std::string* note = current_crash_note) {
    write_all(note->c_str());
    write_all(signal_name(signal));
    write_all("; the run is lost, nothing of it was published\n");
  }
}

}  // namespace

void report_plugin_crashes() {
  static std::atomic<bool> installed = false;
  if (installed.exchange(true)) return;
  // On a stack of its own, so that a plug-in that overflows the calling thread's is named too.
  static std::array<char, 1 << 16> alternate_stack;
  stack_t stack{};
  stack.ss_sp = alternate_stack.data();
  stack.ss_size = alternate_stack.size();
  sigaltstack(&stack, nullptr);
  struct sigaction action {};
  action.sa_handler = on_fatal_signal;
  action.sa_flags = SA_RESETHAND | SA_NODEFER | SA_ONSTACK;
  sigemptyset(&action.sa_mask);
  for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) sigaction(signal, &action, nullptr);
}

}  // namespace boomsim::sim
