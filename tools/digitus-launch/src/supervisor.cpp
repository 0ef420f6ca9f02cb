#include "digitus/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "digitus/common/error.hpp"

extern char** environ;

namespace digitus::launch {

namespace {

double mono_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool is_executable(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

enum class State { kPending, kRunning, kBackoff, kExited, kFailed };

struct Supervisor::Proc {
  NodeSpec spec;
  State state = State::kPending;
  pid_t pid = -1;
  int fd = -1;  // read end of the child's stdout+stderr
  std::string partial;
  std::ofstream log;
  bool ready = false;
  double started_at = 0;
  double restart_at = 0;
  NodeReport report;
};

Supervisor::Supervisor(Manifest manifest, SupervisorOptions options)
    : manifest_(std::move(manifest)), options_(std::move(options)) {
  if (options_.duration_s < 0) options_.duration_s = manifest_.duration_s;
  if (options_.grace_s < 0) options_.grace_s = manifest_.grace_s;
  if (options_.log_dir.empty()) options_.log_dir = manifest_.log_dir;
  if (options_.dds.empty()) options_.dds = manifest_.dds;
  if (options_.domain < 0) options_.domain = manifest_.domain;
  if (!options_.sink)
    options_.sink = [](const std::string& l) { std::cout << l << '\n' << std::flush; };
  procs_.resize(manifest_.nodes.size());
  for (std::size_t i = 0; i < procs_.size(); ++i) {
    procs_[i].spec = manifest_.nodes[i];
    procs_[i].report.name = procs_[i].spec.name;
    procs_[i].report.status_name =
        procs_[i].spec.status_name.empty() ? procs_[i].spec.name : procs_[i].spec.status_name;
  }
}

Supervisor::~Supervisor() {
  try {
    stop_all();
  } catch (...) {  // destructors never throw
  }
}

void Supervisor::say(const std::string& line) { options_.sink("[launch] " + line); }

std::vector<std::string> Supervisor::command_line(const NodeSpec& node) const {
  std::vector<std::string> argv;
  std::string exe = node.executable;
  if (exe.find('/') == std::string::npos) {
    for (const auto& d : manifest_.bin_dirs) {
      const std::string cand = d + "/" + exe;
      if (is_executable(cand)) {
        exe = cand;
        break;
      }
    }
  }
  argv.push_back(exe);
  argv.insert(argv.end(), node.args.begin(), node.args.end());
  if (node.bus_args) {
    std::string dds = options_.dds;
    if (!node.board.empty() && !manifest_.boards.at(node.board).dds.empty())
      dds = manifest_.boards.at(node.board).dds;
    if (!node.dds.empty()) dds = node.dds;
    if (!dds.empty()) argv.insert(argv.end(), {"--dds", dds});
    if (options_.domain >= 0)
      argv.insert(argv.end(), {"--domain", std::to_string(options_.domain)});
    if (!node.board.empty()) {
      const BoardSpec& b = manifest_.boards.at(node.board);
      if (!b.dds_profile.empty()) argv.insert(argv.end(), {"--dds-profile", b.dds_profile});
    }
    // DDS Security (docs/security.md): the node's own digitus-pki directory.
    if (manifest_.security.enabled)
      argv.insert(argv.end(), {"--security", manifest_.security.dir + "/" + node.name});
    // A node applies its real-time setting itself, before its participant exists.
    const std::vector<std::string> rt = node.realtime.to_flags();
    argv.insert(argv.end(), rt.begin(), rt.end());
  }
  return argv;
}

void Supervisor::start(Proc& p, double now) {
  const std::vector<std::string> argv_s = command_line(p.spec);
  std::map<std::string, std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string kv(*e);
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  if (!p.spec.board.empty()) {
    for (const auto& [k, v] : manifest_.boards.at(p.spec.board).env) env[k] = v;
  }
  for (const auto& [k, v] : p.spec.env) env[k] = v;
  env["DIGITUS_NODE_NAME"] = p.spec.name;
  if (!p.spec.board.empty()) env["DIGITUS_BOARD"] = p.spec.board;
  // Everything the child needs is built before fork (no allocation after fork).
  std::vector<std::string> env_s;
  for (const auto& [k, v] : env) env_s.push_back(k + "=" + v);
  std::vector<char*> argv, envp;
  for (const auto& a : argv_s) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (const auto& e : env_s) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);

  if (!p.log.is_open()) {
    std::filesystem::create_directories(options_.log_dir);
    const std::string path = options_.log_dir + "/" + p.spec.name + ".log";
    p.log.open(path, std::ios::out | std::ios::trunc);
    if (!p.log) throw FileError("cannot write the log file '" + path + "'");
  }
  std::string cmd;
  for (const auto& a : argv_s) cmd += (cmd.empty() ? "" : " ") + a;
  p.log << "--- start " << (p.report.starts + 1) << ": " << cmd << '\n' << std::flush;

  int out[2], err_pipe[2];
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0) {
    throw Error("pipe() failed: " + std::string(std::strerror(errno)));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("fork() failed: " + std::string(std::strerror(errno)));
  if (pid == 0) {  // child: async-signal-safe calls only
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGPIPE, SIG_DFL);
    // No child inherits the launcher's own real-time setting; a non-node process that asks
    // for one gets it here (a node gets --rt-* flags and applies it itself).
    node::reset_to_normal_scheduling();
    if (!p.spec.bus_args) node::apply_scheduling_in_child(p.spec.realtime);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(out[1], 1);
    ::dup2(out[1], 2);
    ::execvpe(argv[0], argv.data(), envp.data());
    const int e = errno;
    (void)!::write(err_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also in the parent: no race with an early kill(-pid)
  ::close(out[1]);
  ::close(err_pipe[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = ::read(err_pipe[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  ::close(err_pipe[0]);
  p.pid = pid;
  p.fd = out[0];
  ::fcntl(p.fd, F_SETFL, O_NONBLOCK);
  p.started_at = now;
  p.ready = p.spec.ready_log.empty();
  p.state = State::kRunning;
  ++p.report.starts;
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    p.report.note = "cannot execute '" + argv_s[0] + "': " + std::strerror(child_errno);
    say(p.spec.name + ": " + p.report.note);
    p.log << p.report.note << '\n' << std::flush;
    p.report.failed = true;  // reaped below; an exec error is never retried
  } else {
    say("started " + p.spec.name + " (pid " + std::to_string(pid) + "): " + cmd);
  }
}

void Supervisor::pump(int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<Proc*> owners;
  for (auto& p : procs_) {
    if (p.fd >= 0) {
      fds.push_back({p.fd, POLLIN, 0});
      owners.push_back(&p);
    }
  }
  if (fds.empty()) {
    if (timeout_ms > 0) ::usleep(static_cast<useconds_t>(timeout_ms) * 1000);
    return;
  }
  const int r = ::poll(fds.data(), fds.size(), timeout_ms);
  if (r <= 0) return;
  char buf[4096];
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
    Proc& p = *owners[i];
    for (;;) {
      const ssize_t n = ::read(p.fd, buf, sizeof buf);
      if (n > 0) {
        p.partial.append(buf, static_cast<std::size_t>(n));
        std::size_t nl;
        while ((nl = p.partial.find('\n')) != std::string::npos) {
          const std::string line = p.partial.substr(0, nl);
          p.partial.erase(0, nl + 1);
          p.log << line << '\n';
          if (!(options_.on_line && options_.on_line(p.spec.name, line)))
            options_.sink("[" + p.spec.name + "] " + line);
          if (!p.ready && line.find(p.spec.ready_log) != std::string::npos) p.ready = true;
        }
        p.log.flush();
        continue;
      }
      if (n == 0 || (errno != EAGAIN && errno != EINTR)) {  // EOF: every writer closed it
        if (!p.partial.empty()) {
          p.log << p.partial << '\n' << std::flush;
          if (!(options_.on_line && options_.on_line(p.spec.name, p.partial)))
            options_.sink("[" + p.spec.name + "] " + p.partial);
          p.partial.clear();
        }
        ::close(p.fd);
        p.fd = -1;
      }
      break;
    }
  }
}

void Supervisor::reap(double now, bool stopping) {
  for (;;) {
    int status = 0;
    struct rusage ru {};
    const pid_t pid = ::wait4(-1, &status, WNOHANG, &ru);
    if (pid <= 0) return;
    auto it =
        std::find_if(procs_.begin(), procs_.end(), [&](const Proc& q) { return q.pid == pid; });
    if (it == procs_.end()) continue;  // an orphaned grandchild (we are its subreaper)
    Proc& p = *it;
    ::kill(-pid, SIGKILL);  // whatever the node left behind in its group
    p.report.cpu_s += static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                      1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    p.report.alive_s += now - p.started_at;
    pump(0);
    if (p.fd >= 0) {  // output still buffered in the pipe
      ::close(p.fd);
      p.fd = -1;
    }
    p.pid = -1;
    p.report.last_exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 0;
    p.report.last_signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    const bool failure = !WIFEXITED(status) || WEXITSTATUS(status) != 0;
    std::string how = WIFEXITED(status)
                          ? "exited with status " + std::to_string(WEXITSTATUS(status))
                          : "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                                strsignal(WTERMSIG(status)) + ")";
    p.log << "--- " << how << '\n' << std::flush;
    if (stopping) {
      p.state = State::kExited;
      continue;
    }
    say(p.spec.name + " " + how);
    if (p.spec.ends_run) {
      p.state = failure ? State::kFailed : State::kExited;
      if (failure) {
        p.report.failed = true;
        p.report.note = how;
      }
      say(p.spec.name + " ends the run");
      run_over_ = true;
      continue;
    }
    const bool wants = (!p.spec.oneshot && p.spec.restart == RestartPolicy::kAlways) ||
                       (p.spec.restart == RestartPolicy::kOnFailure && failure);
    if (p.report.failed) {
      p.state = State::kFailed;
    } else if (wants && p.report.restarts < p.spec.max_restarts) {
      double delay = p.spec.backoff_s;
      for (int i = 0; i < p.report.restarts; ++i) delay *= 2;
      delay = std::min(delay, std::max(p.spec.backoff_max_s, p.spec.backoff_s));
      p.state = State::kBackoff;
      p.restart_at = now + delay;
      say(p.spec.name + ": restart " + std::to_string(p.report.restarts + 1) + "/" +
          std::to_string(p.spec.max_restarts) + " in " + std::to_string(delay) + " s");
    } else {
      p.state = failure ? State::kFailed : State::kExited;
      if (failure) {
        p.report.failed = true;
        p.report.note = how + (wants ? " (out of restarts)" : "");
      }
    }
  }
}

// Orphans of our nodes (a grandchild whose parent died) are re-parented to us, the
// subreaper: SIGKILL whatever is still our child and reap it, so nothing outlives the run.
void Supervisor::reap_adopted() {
  for (int round = 0; round < 100; ++round) {
    while (::waitpid(-1, nullptr, WNOHANG) > 0) {
    }
    bool any = false;
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
      std::ifstream st(e.path() / "stat");
      std::string line;
      if (!std::getline(st, line)) continue;
      const auto close = line.rfind(')');  // comm may hold blanks and parentheses
      if (close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 2));
      char state = 0;
      pid_t ppid = 0;
      rest >> state >> ppid;
      if (ppid == ::getpid()) {
        any = true;
        if (state != 'Z') ::kill(std::stoi(name), SIGKILL);
      }
    }
    if (!any) return;
    ::usleep(10000);
  }
}

void Supervisor::stop_all() {
  if (options_.on_stopping) {
    options_.on_stopping();
    options_.on_stopping = nullptr;
  }
  bool any = false;
  for (auto& p : procs_) {
    if (p.pid > 0) {
      ::kill(-p.pid, SIGTERM);
      any = true;
    }
    if (p.state == State::kBackoff || p.state == State::kPending) p.state = State::kExited;
  }
  if (!any) {
    reap_adopted();
    return;
  }
  say("stopping: SIGTERM to every node, SIGKILL after " + std::to_string(options_.grace_s) + " s");
  const double deadline = mono_s() + options_.grace_s;
  auto alive = [&] {
    return std::any_of(procs_.begin(), procs_.end(), [](const Proc& q) { return q.pid > 0; });
  };
  while (alive() && mono_s() < deadline) {
    pump(20);
    reap(mono_s(), true);
  }
  for (auto& p : procs_) {
    if (p.pid > 0) {
      say(p.spec.name + " ignored SIGTERM for " + std::to_string(options_.grace_s) + " s: SIGKILL");
      p.report.killed = true;
      ::kill(-p.pid, SIGKILL);
    }
  }
  while (alive()) {
    pump(20);
    reap(mono_s(), true);
  }
  reap_adopted();
}

int Supervisor::run(const std::atomic<bool>& stop) {
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  std::signal(SIGPIPE, SIG_IGN);
  const double t0 = mono_s();
  bool abort_run = false;
  while (!stop.load() && !abort_run && !run_over_) {
    const double now = mono_s();
    if (options_.duration_s > 0 && now - t0 >= options_.duration_s) {
      say("duration of " + std::to_string(options_.duration_s) + " s reached");
      break;
    }
    // Start what is due: pending nodes whose dependencies are ready, restarts past backoff.
    for (auto& p : procs_) {
      if (p.state == State::kBackoff && now >= p.restart_at) {
        ++p.report.restarts;
        start(p, now);
      } else if (p.state == State::kPending) {
        const bool deps_ready = std::all_of(
            p.spec.depends_on.begin(), p.spec.depends_on.end(), [&](const std::string& d) {
              const auto& q = *std::find_if(procs_.begin(), procs_.end(),
                                            [&](const Proc& r) { return r.spec.name == d; });
              if (q.spec.oneshot) return q.state == State::kExited;  // exited with status 0
              return (q.state == State::kRunning && q.ready) || q.state == State::kExited;
            });
        const bool deps_failed = std::any_of(
            p.spec.depends_on.begin(), p.spec.depends_on.end(), [&](const std::string& d) {
              const auto& q = *std::find_if(procs_.begin(), procs_.end(),
                                            [&](const Proc& r) { return r.spec.name == d; });
              return q.state == State::kFailed;
            });
        if (deps_failed) {
          p.state = State::kFailed;
          p.report.failed = true;
          p.report.note = "not started: a dependency failed";
          say(p.spec.name + ": " + p.report.note);
        } else if (deps_ready) {
          start(p, now);
        }
      }
      if (p.state == State::kRunning && !p.ready && now - p.started_at > p.spec.ready_timeout_s) {
        p.report.failed = true;
        p.report.note = "no line containing '" + p.spec.ready_log + "' within " +
                        std::to_string(p.spec.ready_timeout_s) + " s";
        say(p.spec.name + ": " + p.report.note + ": stopping the run");
        abort_run = true;
      }
    }
    pump(20);
    reap(mono_s(), false);
    for (const auto& p : procs_) {
      if (p.state == State::kFailed && p.spec.critical) {
        say("critical node " + p.spec.name + " failed: stopping the run");
        abort_run = true;
      }
    }
    const bool all_done = std::all_of(procs_.begin(), procs_.end(), [](const Proc& p) {
      return p.state == State::kExited || p.state == State::kFailed;
    });
    if (all_done) {
      say("every node has ended");
      break;
    }
  }
  if (stop.load()) say("stop requested");
  stop_all();
  const bool failed =
      std::any_of(procs_.begin(), procs_.end(), [](const Proc& p) { return p.report.failed; });
  return failed ? 1 : 0;
}

std::vector<NodeReport> Supervisor::reports() const {
  std::vector<NodeReport> out;
  for (const auto& p : procs_) out.push_back(p.report);
  return out;
}

}  // namespace digitus::launch
