#include "common.hpp"

#include <pthread.h>
#include <spawn.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <iostream>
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

/// Starts argv[0] with argv (no shell, so no word is re-read: spaces, quotes and '$' stay as they
/// are) and waits for it. Without a stop handler (sim/interrupt.hpp), the signals are as system(3)
/// sets them: SIGINT and SIGQUIT ignored in this process while it waits (Ctrl-C stops the child,
/// and the command still reports it). With one, SIGINT and SIGTERM only set its flag here, and the
/// wait passes the signal on to the child, so both end together and the command reports it. The
/// child starts with the default actions either way.
int spawn_and_wait(std::vector<std::string> words) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  const bool handler = sim::interrupt_handler_active();
  struct sigaction ignore {}, old_int {}, old_quit {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  if (!handler) sigaction(SIGINT, &ignore, &old_int);
  sigaction(SIGQUIT, &ignore, &old_quit);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  if (old_quit.sa_handler != SIG_IGN) sigaddset(&defaults, SIGQUIT);

  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  int rc = posix_spawn(&pid, argv[0], nullptr, &attr, argv.data(), environ) == 0 ? 0 : 127;  // 127: as sh's "not found"
  posix_spawnattr_destroy(&attr);
  if (rc == 0) {
    int status = 0;
    bool passed_on = false;
    for (;;) {
      const pid_t w = waitpid(pid, &status, WNOHANG);
      if (w == pid) { rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); break; }
      if (w < 0 && errno != EINTR) { rc = 1; break; }
      if (const int sig = sim::interrupt_signal(); sig && !passed_on) {
        ::kill(pid, sig);
        passed_on = true;
      }
      const timespec pause{0, 20'000'000};  // 20 ms: a script runs for seconds
      nanosleep(&pause, nullptr);
    }
  }

  if (!handler) sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGQUIT, &old_quit, nullptr);
  return rc;
}

}  // namespace

int run_plot(const std::string& script, const std::vector<std::string>& args, sim::ProgressStyle progress) {
  // The child inherits the environment: the style is all it needs of the command's options.
  setenv("WTSIM_PROGRESS", progress == sim::ProgressStyle::bar ? "bar" : progress == sim::ProgressStyle::lines ? "lines" : "none", 1);
  std::vector<std::string> argv = {"/usr/bin/python3", std::string(WTSIM_SOURCE_DIR) + "/tools/plots/" + script};
  argv.insert(argv.end(), args.begin(), args.end());
  return spawn_and_wait(std::move(argv));
}

int plotting_failed(const std::string& command) {
  std::cerr << "wtsim " << command << ": plotting failed (python3-matplotlib; run tools/setup)\n";
  return 1;
}

}  // namespace wtsim::cli
