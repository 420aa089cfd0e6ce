#include "common.hpp"

#include <pthread.h>
#include <spawn.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <time.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <iostream>
#include <string_view>
#include <utility>

#include "sim/analysis/comparison.hpp"
#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/text.hpp"
#include "sim/interrupt.hpp"

extern char** environ;

namespace wtsim::cli {

std::string default_config() {
  namespace fs = std::filesystem;
  if (fs::exists("config/table4.yaml")) return "config/table4.yaml";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path p = exe.parent_path().parent_path() / "config" / "table4.yaml";
    if (fs::exists(p)) return p.string();
  }
  return "config/table4.yaml";
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') { if (!cur.empty()) out.push_back(cur); cur.clear(); }
    else if (c != ' ') cur += c;
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

CLI::Validator integer_in(long long lo, long long hi) {
  const bool open = hi == std::numeric_limits<long long>::max();
  const std::string range = open ? ">= " + std::to_string(lo) : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec == std::errc() && end == text.data() + text.size() && v >= lo && v <= hi) return {};
        return "expected an integer " + range + ", found " + io::quote(text);
      },
      "INT " + range);
}

CLI::Validator number_in(double lo, double hi, bool lo_open) {
  const std::string range = (lo_open ? "in (" : "in [") + io::format_number(lo) + ", " + io::format_number(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const auto v = io::parse_number(text, true);
        if (v && (lo_open ? *v > lo : *v >= lo) && *v <= hi) return {};
        return "expected a finite number " + range + ", found " + io::quote(text);
      },
      "NUMBER " + range);
}

CLI::Validator non_empty_list() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!split_list(text).empty()) return {};
        return "expected a comma list of at least one item, found " + io::quote(text);
      },
      "LIST");
}

void add_config_options(CLI::App& cmd, ConfigOptions& o) {
  cmd.add_option("config", o.path, "root config file (default: config/table4.yaml)");
  cmd.add_option("--set", o.sets, "override a config value: key.path=value (repeatable), e.g. "
                                  "--set airframe.mass_kg=31 --set 'cases[0].amplitude_deg=2'")
      ->take_all()->allow_extra_args(false);
}

void add_run_dir_option(CLI::App& cmd, std::string& dir) {
  cmd.add_option("dir", dir, "the output directory of wtsim run")->required();
}

void add_quiet_option(CLI::App& cmd, bool& quiet) {
  cmd.add_flag("--quiet", quiet,
               "no progress on stderr (otherwise shown once the work takes over 2 s: a bar with the count and\n"
               "the time left on a terminal, a line every 5 s in a log; never in an output file)");
}

std::optional<sim::Scenario> load_config(const ConfigOptions& o) {
  const std::string path = o.path.empty() ? default_config() : o.path;
  try {
    return sim::load_scenario(path, o.sets);
  } catch (const yamlcfg::ConfigError& e) {
    std::cerr << "wtsim: config error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "wtsim: config error: " << path << ": " << e.what() << "\n";
  }
  return std::nullopt;
}

sim::run_dir::SummaryOutputs comparison_outputs(const std::string& command) {
  return [command](const std::string& dir, const std::string& summary, const std::string& reference) {
    std::map<std::string, std::string> files;
    if (reference.empty()) return files;  // a batch from before the comparison: nothing to compare with
    if (const auto sha = sim::write_comparison(dir, summary, reference))
      files[sim::run_dir::kComparison] = *sha;
    else
      std::cerr << "wtsim " << command << ": note: the reference IMU \"" << reference
                << "\" was not flown, so no " << sim::run_dir::kComparison << "\n";
    return files;
  };
}

namespace {

/// While a child runs in the foreground, as system(3) arranges it: without a stop handler
/// (sim/interrupt.hpp) SIGINT is ignored in this process (Ctrl-C stops the child, and the command
/// still reports it), and SIGQUIT always. With one, SIGINT and SIGTERM only set its flag here, and
/// wait_child() passes the signal on to the child, so both end together and the command reports it.
class ForegroundChild {
 public:
  ForegroundChild() : handler_(sim::interrupt_handler_active()) {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    if (!handler_) sigaction(SIGINT, &ignore, &old_int_);
    sigaction(SIGQUIT, &ignore, &old_quit_);
  }
  ~ForegroundChild() {
    if (!handler_) sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGQUIT, &old_quit_, nullptr);
  }
  ForegroundChild(const ForegroundChild&) = delete;
  ForegroundChild& operator=(const ForegroundChild&) = delete;

 private:
  bool handler_;
  struct sigaction old_int_ {}, old_quit_ {};
};

/// Starts argv[0] with argv (no shell, so no word is re-read: spaces, quotes and '$' stay as they
/// are), with the default actions of SIGINT, SIGTERM and (unless this process ignores it) SIGQUIT,
/// `env` its environment, and `input` (when ≥ 0) its standard input. −1 when it could not start.
pid_t start_child(std::vector<std::string> words, std::vector<std::string> env, int input) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);

  struct sigaction quit {};
  sigaction(SIGQUIT, nullptr, &quit);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  if (quit.sa_handler != SIG_IGN) sigaddset(&defaults, SIGQUIT);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (input >= 0) posix_spawn_file_actions_adddup2(&actions, input, 0);
  pid_t pid = 0;
  const bool ok = posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), envp.data()) == 0;
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  return ok ? pid : -1;
}

/// Waits for the child: its exit code, or 128 + the signal that ended it (1 if the wait failed).
/// A stop signal this process's handler caught is passed on to it once.
int wait_child(pid_t pid) {
  int status = 0;
  bool passed_on = false;
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (w < 0 && errno != EINTR) return 1;
    if (const int sig = sim::interrupt_signal(); sig && !passed_on) {
      ::kill(pid, sig);
      passed_on = true;
    }
    const timespec pause{0, 5'000'000};  // 5 ms: a script runs for a second or more
    nanosleep(&pause, nullptr);
  }
}

/// This process's environment, with WTSIM_PROGRESS set to the style and, when `when_ready`,
/// WTSIM_PLOT_WHEN_READY=1 (tools/plots/ready.py), each replacing an inherited value.
std::vector<std::string> plot_environment(sim::ProgressStyle progress, bool when_ready) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string_view v(*e);
    if (v.rfind("WTSIM_PROGRESS=", 0) == 0 || v.rfind("WTSIM_PLOT_WHEN_READY=", 0) == 0) continue;
    env.emplace_back(v);
  }
  env.push_back(std::string("WTSIM_PROGRESS=") +
                (progress == sim::ProgressStyle::bar ? "bar" : progress == sim::ProgressStyle::lines ? "lines" : "none"));
  if (when_ready) env.emplace_back("WTSIM_PLOT_WHEN_READY=1");
  return env;
}

std::vector<std::string> plot_argv(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"/usr/bin/python3", std::string(WTSIM_SOURCE_DIR) + "/tools/plots/" + script};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

}  // namespace

int run_plot(const std::string& script, const std::vector<std::string>& args, sim::ProgressStyle progress) {
  const ForegroundChild foreground;
  const pid_t pid = start_child(plot_argv(script, args), plot_environment(progress, false), -1);
  return pid < 0 ? 127 : wait_child(pid);  // 127: as sh's "not found"
}

PlotInAdvance::PlotInAdvance(std::string script, std::vector<std::string> args, sim::ProgressStyle progress)
    : script_(std::move(script)), args_(std::move(args)), progress_(progress) {
  int ends[2];
  // A socket rather than a pipe: send() with MSG_NOSIGNAL cannot raise SIGPIPE if the script is gone.
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0) return;  // finish() runs it then
  pid_ = start_child(plot_argv(script_, args_), plot_environment(progress_, true), ends[1]);
  ::close(ends[1]);
  if (pid_ < 0) {
    ::close(ends[0]);
    return;
  }
  fd_ = ends[0];
}

int PlotInAdvance::finish() {
  if (pid_ > 0) {
    int status = 0;
    // Gone already (ended by a signal, say): drawn afresh below, as if never started.
    const bool alive = waitpid(pid_, &status, WNOHANG) == 0;
    const bool told = alive && ::send(fd_, "go\n", 3, MSG_NOSIGNAL) == 3;
    ::close(fd_);
    fd_ = -1;
    const pid_t pid = pid_;
    pid_ = -1;
    if (alive) {
      const ForegroundChild foreground;
      const int rc = wait_child(pid);
      if (told) return rc;
    }
  }
  return run_plot(script_, args_, progress_);
}

PlotInAdvance::~PlotInAdvance() {
  if (fd_ >= 0) ::close(fd_);  // end of input before "go": the script would exit without drawing
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);  // without waiting for its imports to finish first
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

int plotting_failed(const std::string& command) {
  std::cerr << "wtsim " << command << ": plotting failed (python3-matplotlib; run tools/setup)\n";
  return 1;
}

}  // namespace wtsim::cli
