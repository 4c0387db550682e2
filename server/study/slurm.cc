// Studies on Slurm (see slurm.h): batch scripts, sbatch, squeue, scontrol, and nothing else.
#include "server/study/slurm.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "server/base/atomic_file.h"
#include "server/base/text.h"
#include "server/outputs/manifest.h"

extern char** environ;

namespace boomsim::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  while (!s.empty() && s.front() == ' ') s.erase(0, 1);
  return s;
}

// "12" or "12;cluster" (sbatch --parsable), else nullopt.
std::optional<std::string> job_id(const std::string& out) {
  std::string id = trim(out.substr(0, out.find(';')));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return id;
}

// The cluster's MaxArraySize (array indices run from 0 to it - 1); Slurm's default if scontrol
// does not say.
long max_array_size() {
  const CommandResult r = run_command({"scontrol", "show", "config"}, 30);
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) break;
    if (auto n = parse_integer(trim(line.substr(eq + 1)), 1, 100'000'000)) return *n;
  }
  return 1001;
}

fs::path submission_dir(const StudyFolder& folder, int s) {
  return folder.dir / "slurm" / std::to_string(s);
}

// The submissions DIR/slurm holds, in order.
std::vector<int> submissions(const StudyFolder& folder) {
  std::vector<int> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder.dir / "slurm", ec)) {
    if (auto n = parse_integer(e.path().filename().string(), 1, 1'000'000)) {
      out.push_back(static_cast<int>(*n));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

json ranges_of(const std::vector<std::size_t>& v) {
  json out = json::array();
  for (std::size_t k = 0; k < v.size();) {
    std::size_t e = k;
    while (e + 1 < v.size() && v[e + 1] == v[e] + 1) ++e;
    out.push_back({v[k], v[e]});
    k = e + 1;
  }
  return out;
}

// Slurm's time limits: MINUTES, MINUTES:SECONDS, HOURS:MINUTES:SECONDS, DAYS-HOURS,
// DAYS-HOURS:MINUTES, DAYS-HOURS:MINUTES:SECONDS, or no limit.
bool slurm_time(const std::string& t) {
  static const std::regex form(R"(\d+(:\d+){0,2}|\d+-\d+(:\d+){0,2})");
  for (const char* unlimited : {"UNLIMITED", "unlimited", "INFINITE", "infinite"})
    if (t == unlimited) return true;
  return std::regex_match(t, form);
}

bool has_control(const std::string& text) {
  return std::any_of(text.begin(), text.end(),
                     [](char c) { return std::iscntrl(static_cast<unsigned char>(c)) != 0; });
}

// What sbatch said when it refused, or that it could not be run at all.
std::string sbatch_failure(const CommandResult& r, const std::string& what) {
  if (r.exit_code == -1)
    return "cannot run sbatch (" + trim(r.err) +
           "): Slurm's sbatch is not on this PATH; submit from a machine that has Slurm's client "
           "commands (a login node), or run the study here with `boomsim study run`";
  if (r.timed_out) return "sbatch did not answer for " + what + " within 120 s";
  return "sbatch refused " + what + " (exit " + std::to_string(r.exit_code) +
         "): " + trim(r.err + r.out);
}

}  // namespace

std::string shell_quote(std::string_view text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string_view("_-./=:,+@%").find(c) != std::string_view::npos;
  });
  if (plain) return std::string(text);
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string slurm_literal(const std::string& path) {
  std::string out;
  for (char c : path) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

std::optional<std::string> submit_problem(const fs::path& dir, const SubmitOptions& o) {
  if (auto local = node_local_problem(dir, o.allow_local)) return local;
  const std::string where = fs::absolute(dir).string();
  if (where.find('\\') != std::string::npos || has_control(where))
    return "the study folder " + printable(where) + " holds a " +
           (has_control(where) ? "control character" : "backslash") +
           ", with which Slurm would not expand the %A and %a of the tasks' --output files (they "
           "would overwrite each other): choose a folder without one (--out DIR)";
  if (!o.time.empty() && !slurm_time(o.time))
    return "--time: '" + printable(o.time) +
           "' is not a Slurm time limit; accepted: MINUTES, MINUTES:SECONDS, "
           "HOURS:MINUTES:SECONDS, DAYS-HOURS, DAYS-HOURS:MINUTES, DAYS-HOURS:MINUTES:SECONDS or "
           "UNLIMITED";
  static const std::regex partitions(R"([A-Za-z0-9_.-]+(,[A-Za-z0-9_.-]+)*)");
  if (!o.partition.empty() && !std::regex_match(o.partition, partitions))
    return "--partition: '" + printable(o.partition) +
           "' is not a partition name; accepted: letters, digits, '_', '-' and '.', or a comma "
           "list of such names";
  for (const std::string& a : o.extra)
    if (a.empty() || has_control(a))
      return "sbatch argument '" + printable(a) + "' after --: " +
             (a.empty() ? "empty" : "holds a control character (a newline, a tab...)") +
             "; sbatch would read it as something else";
  return std::nullopt;
}

CommandResult run_command(const std::vector<std::string>& argv, double timeout_s) {
  CommandResult r;
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) return r;
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (spawned != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    r.err = argv[0] + ": " + std::strerror(spawned);
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    if (poll(fds, 2, static_cast<int>(left)) < 0 && errno != EINTR) break;
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        (k == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& f : fds)
    if (f.fd >= 0) close(f.fd);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::optional<std::string> node_local_problem(const fs::path& dir, bool allow_local) {
  if (allow_local) return std::nullopt;
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  for (const char* local : {"/tmp", "/var/tmp", "/dev/shm", "/run"}) {
    const fs::path root = local;
    auto [end, it] = std::mismatch(root.begin(), root.end(), real.begin(), real.end());
    if (end == root.end()) {
      return dir.string() + " is on " + local +
             ", which each node has for itself: array tasks on other nodes could not write "
             "their variants there, nor the collect job read them. Put the study folder on a "
             "file system the nodes share (a home or project folder: --out DIR), or give "
             "--allow-local for a one-node cluster";
    }
  }
  return std::nullopt;
}

namespace {

// Submission `sub.number` into its folder `sdir`: the task file, the scripts, sbatch for each
// array and the collect job, and submission.json; on a failure the arrays already taken are
// cancelled (the caller removes `sdir`).
tl::expected<void, std::string> submit_into(const StudyFolder& folder,
                                            const std::vector<std::size_t>& todo,
                                            const SubmitOptions& o, const fs::path& sdir,
                                            Submission& sub) {
  const Study& study = folder.study;
  const fs::path dir = fs::absolute(folder.dir);
  std::error_code ec;
  fs::create_directory(sdir / "logs", ec);
  if (ec) return tl::unexpected("cannot create " + (sdir / "logs").string() + ": " + ec.message());
  const long wanted =
      o.tasks > 0 ? o.tasks
                  : static_cast<long>((todo.size() + kVariantsPerTask - 1) / kVariantsPerTask);
  sub.tasks = std::min<long>(wanted, static_cast<long>(todo.size()));
  sub.variants = todo.size();
  json tasks = json::array();
  for (long k = 0; k < sub.tasks; ++k) {
    const std::size_t a = todo.size() * static_cast<std::size_t>(k) / sub.tasks;
    const std::size_t b = todo.size() * static_cast<std::size_t>(k + 1) / sub.tasks;
    tasks.push_back(ranges_of(std::vector<std::size_t>(todo.begin() + a, todo.begin() + b)));
  }
  const json task_file = {
      {"identity", folder.identity}, {"submission", sub.number}, {"tasks", tasks}};
  if (auto w = write_file_atomically(sdir / "tasks.json", task_file.dump() + "\n"); !w)
    return tl::unexpected(w.error());
  const std::string exe = shell_quote(fs::absolute(o.boomsim).string());
  const std::string where = shell_quote(dir.string());
  auto common = [&](std::vector<std::string>& a) {
    if (!o.partition.empty()) a.push_back("--partition=" + o.partition);
    a.insert(a.end(), o.extra.begin(), o.extra.end());
  };
  auto cancel_all = [&] {
    if (sub.array_ids.empty()) return;
    std::vector<std::string> a = {"scancel"};
    a.insert(a.end(), sub.array_ids.begin(), sub.array_ids.end());
    run_command(a, 30);
  };
  const long chunk = max_array_size();
  for (long first = 0, j = 0; first < sub.tasks; first += chunk, ++j) {
    const long n = std::min(chunk, sub.tasks - first);
    const fs::path script = sdir / ("array-" + std::to_string(j) + ".sh");
    const std::string text = "#!/bin/sh\n# boomsim study '" + study.name + "', submission " +
                             std::to_string(sub.number) + ", array " + std::to_string(j) +
                             ": tasks " + std::to_string(first) + " to " +
                             std::to_string(first + n - 1) + " of " + std::to_string(sub.tasks) +
                             "\nexec " + exe + " study run-task " + where + " --submission " +
                             std::to_string(sub.number) + " --task \"$((" + std::to_string(first) +
                             " + SLURM_ARRAY_TASK_ID))\"\n";
    if (auto w = write_file_atomically(script, text); !w) return tl::unexpected(w.error());
    std::vector<std::string> a = {
        "sbatch",
        "--parsable",
        "--job-name=boomsim-" + study.name,
        "--array=0-" + std::to_string(n - 1) +
            (o.throttle > 0 ? "%" + std::to_string(o.throttle) : ""),
        "--cpus-per-task=" + std::to_string(o.cpus_per_task),
        "--output=" + slurm_literal((sdir / "logs").string()) + "/task-%A_%a.log"};
    if (!o.time.empty()) a.push_back("--time=" + o.time);
    common(a);
    a.push_back(script.string());
    const CommandResult r = run_command(a, 120);
    const auto id = job_id(r.out);
    if (r.exit_code != 0 || !id) {
      cancel_all();
      return tl::unexpected(sbatch_failure(r, "array " + std::to_string(j)) +
                            (sub.array_ids.empty() ? "" : "; the arrays before it were cancelled"));
    }
    sub.array_ids.push_back(*id);
  }
  const fs::path collect = sdir / "collect.sh";
  if (auto w = write_file_atomically(collect, "#!/bin/sh\n# boomsim study '" + study.name +
                                                  "', submission " + std::to_string(sub.number) +
                                                  ": the summary, after every task\nexec " + exe +
                                                  " study collect " + where + " --submission " +
                                                  std::to_string(sub.number) + "\n");
      !w) {
    cancel_all();
    return tl::unexpected(w.error());
  }
  std::string after = "--dependency=afterany";
  for (const std::string& id : sub.array_ids) after += ":" + id;
  std::vector<std::string> a = {
      "sbatch",
      "--parsable",
      "--job-name=boomsim-" + study.name + "-collect",
      after,
      "--cpus-per-task=1",
      "--output=" + slurm_literal((sdir / "logs").string()) + "/collect-%j.log"};
  common(a);
  a.push_back(collect.string());
  const CommandResult r = run_command(a, 120);
  const auto id = job_id(r.out);
  if (r.exit_code != 0 || !id) {
    cancel_all();
    return tl::unexpected(sbatch_failure(r, "the collect job") + "; the arrays were cancelled");
  }
  sub.collect_id = *id;
  const json record = {{"submission", sub.number},
                       {"array_ids", sub.array_ids},
                       {"array_size", chunk},
                       {"collect_id", sub.collect_id},
                       {"variants", sub.variants},
                       {"tasks", sub.tasks},
                       {"submitted", iso_utc(std::chrono::system_clock::now())}};
  if (auto w = write_file_atomically(sdir / "submission.json", record.dump(2) + "\n"); !w) {
    // Unrecorded, they could be neither watched nor resumed: taken back, the collect job too.
    sub.array_ids.push_back(sub.collect_id);
    cancel_all();
    return tl::unexpected(w.error() + "; the submitted jobs were cancelled");
  }
  return {};
}

}  // namespace

tl::expected<Submission, std::string> submit_study(const StudyFolder& folder,
                                                   const std::vector<std::size_t>& todo,
                                                   const SubmitOptions& o) {
  if (todo.empty()) return tl::unexpected(std::string("no variant to submit"));
  if (auto problem = submit_problem(folder.dir, o)) return tl::unexpected(*problem);
  const fs::path dir = fs::absolute(folder.dir);
  if (mkdir((dir / "slurm").c_str(), 0777) != 0 && errno != EEXIST)
    return tl::unexpected(errno_text("cannot create " + (dir / "slurm").string()));
  Submission sub;
  {
    const std::vector<int> earlier = submissions(folder);
    sub.number = earlier.empty() ? 1 : earlier.back() + 1;
    // mkdir is the claim: two submitters never share a number.
    while (mkdir(submission_dir(folder, sub.number).c_str(), 0777) != 0) {
      if (errno != EEXIST) return tl::unexpected(errno_text("cannot create a submission folder"));
      ++sub.number;
    }
  }
  // What was not submitted is not left behind: the next submission takes this number again.
  const fs::path sdir = fs::absolute(submission_dir(folder, sub.number));
  if (auto done = submit_into(folder, todo, o, sdir, sub); !done) {
    std::error_code ec;
    fs::remove_all(sdir, ec);
    if (ec)
      return tl::unexpected(done.error() + "; " + sdir.string() + " was left: " + ec.message());
    return tl::unexpected(done.error());
  }
  return sub;
}

tl::expected<std::vector<std::size_t>, std::string> task_variants(const StudyFolder& folder,
                                                                  int submission, long task) {
  const fs::path file = submission_dir(folder, submission) / "tasks.json";
  auto j = read_json_file(file);
  if (!j || !j->is_object() || (*j)["identity"] != folder.identity || !(*j)["tasks"].is_array())
    return tl::unexpected(file.string() + " is missing or not this study's");
  const json& tasks = (*j)["tasks"];
  if (task < 0 || static_cast<std::size_t>(task) >= tasks.size())
    return tl::unexpected("--task " + std::to_string(task) + ": submission " +
                          std::to_string(submission) + " has tasks 0 to " +
                          std::to_string(tasks.size() - 1));
  std::vector<std::size_t> out;
  const std::size_t n = folder.study.variant_count();
  for (const json& r : tasks[static_cast<std::size_t>(task)]) {
    if (!r.is_array() || r.size() != 2 || !r[0].is_number_unsigned() ||
        !r[1].is_number_unsigned() || r[0] > r[1] || r[1].get<std::size_t>() >= n)
      return tl::unexpected(file.string() + ": task " + std::to_string(task) +
                            " names variants outside 0 to " + std::to_string(n - 1));
    for (std::size_t i = r[0]; i <= r[1].get<std::size_t>(); ++i) out.push_back(i);
  }
  return out;
}

StudyStatus study_status(const StudyFolder& folder) {
  StudyStatus st;
  st.counts = count_variants(folder);
  // The latest submission that sbatch accepted.
  std::optional<json> record;
  for (int s : submissions(folder)) {
    if (auto r = read_json_file(submission_dir(folder, s) / "submission.json")) {
      st.submission = s;
      record = r;
    }
  }
  if (!record) return st;
  std::vector<std::string> ids;
  for (const json& id : (*record)["array_ids"])
    if (id.is_string()) ids.push_back(id);
  const std::string collect = record->value("collect_id", std::string());
  std::string list;
  for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
  if (!collect.empty()) list += "," + collect;
  const CommandResult r = run_command({"squeue", "-h", "-r", "-j", list, "-o", "%i %t"}, 20);
  if (r.exit_code != 0) {
    // squeue refuses ids it no longer knows: all of them finished long ago.
    if (r.err.find("Invalid job id") == std::string::npos)
      st.slurm_note = "squeue did not answer (" +
                      (r.timed_out ? std::string("timed out") : trim(r.err)) +
                      "): running and pending are not known";
    return st;
  }
  const long array_size = record->value("array_size", 1001L);
  std::map<long, char> task_state;  // task -> 'R' or 'P'
  std::set<std::string> queued;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    const std::size_t space = line.find(' ');
    if (space == std::string::npos) continue;
    const std::string id = line.substr(0, space), state = trim(line.substr(space + 1));
    const std::size_t underscore = id.find('_');
    const std::string job = id.substr(0, underscore);
    queued.insert(job);
    if (underscore == std::string::npos) continue;
    const auto array = std::find(ids.begin(), ids.end(), job);
    const auto index = parse_integer(id.substr(underscore + 1), 0, 100'000'000);
    if (array == ids.end() || !index) continue;
    const long task = (array - ids.begin()) * array_size + *index;
    task_state[task] = state == "PD" ? 'P' : 'R';
  }
  st.queued_jobs.assign(queued.begin(), queued.end());
  for (const auto& [task, state] : task_state) {
    auto variants = task_variants(folder, *st.submission, task);
    if (!variants) continue;
    for (std::size_t i : *variants) {
      if (variant_state(folder, i) != VariantState::missing) continue;
      (state == 'P' ? st.pending : st.running)++;
    }
  }
  return st;
}

}  // namespace boomsim::server
