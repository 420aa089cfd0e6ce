#include "common.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <charconv>
#include <filesystem>
#include <iostream>

#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"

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
        return "expected an integer " + range + ", found \"" + text + "\"";
      },
      "INT " + range);
}

void add_config_options(CLI::App& cmd, ConfigOptions& o) {
  cmd.add_option("config", o.path, "root config file (default: config/table4.yaml)");
  cmd.add_option("--set", o.sets, "override a config value: key.path=value (repeatable), e.g. "
                                  "--set airframe.mass_kg=31 --set 'cases[0].amplitude_deg=2'")
      ->take_all()->allow_extra_args(false);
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

int run_plot(const std::string& script, const std::vector<std::string>& args) {
  // An argv straight to exec: no shell, so a path may hold spaces, quotes or '$' as it is.
  static constexpr const char* kPython = "/usr/bin/python3";
  std::vector<std::string> words = {kPython, std::string(WTSIM_SOURCE_DIR) + "/tools/plots/" + script};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, kPython, nullptr, nullptr, argv.data(), environ) != 0) return 127;  // as sh says "not found"
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 1;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

}  // namespace wtsim::cli
