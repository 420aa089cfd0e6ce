// libFuzzer harness for the config loader (issue 7 "Bad input").
//
// Contract under test: for any bytes, yamlcfg::load and sim::load_scenario either succeed or
// throw yamlcfg::ConfigError. Any other exception aborts here (so libFuzzer and the replay test
// report it as a crash), as do the sanitizers' findings; libFuzzer's -timeout and -rss_limit_mb
// catch hangs and unbounded allocation.
//
// The loader reads files, so each input is written to one fixed file per process,
// /dev/shm/wtsim-fuzz-<pid>/fuzz.yaml (the system temporary directory when /dev/shm is missing),
// next to copies of the repository's config pieces, and loaded in one of two ways:
//
//   - an input whose text contains "include" is loaded as the scenario root,
//     load_scenario(fuzz.yaml), so that a mutated table4.yaml (which includes the pieces, found
//     beside it) reaches the physical-range checks;
//   - any other input is read by the strict YAML reader alone, yamlcfg::load(fuzz.yaml), and
//     then, when it is a mapping with keys, load_scenario(root.yaml): a root that includes every
//     piece whose top-level keys the input does not define, then the input. A mutated piece
//     (airframe.yaml, sensors.yaml, ...) thus replaces the original and meets the checks inside a
//     complete scenario. The pieces are the files config/table4.yaml includes, plus table4.yaml's
//     own body (case_defaults, cases) as cases.yaml.
//
// load_scenario begins with yamlcfg::load on its root, so the reader sees every input; the split
// saves a second parse of the whole config, the bulk of the time per input.
//
// A line of the input that starts with "#set " (a YAML comment) is also passed as a --set
// override, the text after the prefix, up to kMaxOverrides of them; this reaches the override
// parser with the same bytes.
//
// The config directory is WTSIM_FUZZ_CONFIG_DIR from the environment, else the one compiled in;
// WTSIM_FUZZ_VERBOSE=1 prints every load's outcome (the ConfigError message, or "ok").
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <typeinfo>
#include <vector>

#include "sim/config/load.hpp"
#include "sim/config/yaml_reader.hpp"

#ifndef WTSIM_FUZZ_CONFIG_DIR
#error "WTSIM_FUZZ_CONFIG_DIR must name the config/ directory whose pieces the harness copies"
#endif

namespace {

namespace fs = std::filesystem;
using wtsim::yamlcfg::ConfigError;

constexpr std::size_t kMaxOverrides = 4;
constexpr const char* kOverridePrefix = "#set ";

fs::path g_work_dir;  // the Workspace's directory, for die() to remove

// A finding: report it and abort, which libFuzzer and ctest see as a crash.
[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "config_fuzz: %s\n", what.c_str());
  std::fflush(stderr);
  std::error_code ec;
  if (!g_work_dir.empty()) fs::remove_all(g_work_dir, ec);
  std::abort();
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) die("cannot read " + p.string());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& p, const char* data, std::size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(data, static_cast<std::streamsize>(size));
  out.close();
  if (!out) die("cannot write " + p.string());
}

// table4.yaml without its top-level `include:` (a flow list on one line, or a block list below).
std::string without_include(const std::string& text) {
  std::string out;
  bool skipping = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    end = end == std::string::npos ? text.size() : end + 1;
    const std::string line = text.substr(pos, end - pos);
    pos = end;
    if (line.rfind("include:", 0) == 0) {
      skipping = true;
      continue;
    }
    if (skipping && !line.empty() && (line[0] == ' ' || line[0] == '-')) continue;
    skipping = false;
    out += line;
  }
  return out;
}

std::vector<std::string> top_level_keys(const wtsim::yamlcfg::Loaded& loaded) {
  std::vector<std::string> keys;
  for (const auto& e : loaded.root->entries) keys.push_back(e.key);
  return keys;
}

struct Piece {
  std::string file;               // name inside the work directory
  std::vector<std::string> keys;  // its top-level keys
};

// The per-process work directory with the config pieces; removed at exit.
struct Workspace {
  fs::path dir;
  fs::path input;  // fuzz.yaml
  fs::path root;   // root.yaml
  std::vector<Piece> pieces;

  Workspace() {
    const char* env = std::getenv("WTSIM_FUZZ_CONFIG_DIR");
    const fs::path config = env && *env ? fs::path(env) : fs::path(WTSIM_FUZZ_CONFIG_DIR);
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir = base / ("wtsim-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(dir, ec);
    if (!fs::create_directories(dir, ec)) die("cannot create " + dir.string());
    g_work_dir = dir;
    input = dir / "fuzz.yaml";
    root = dir / "root.yaml";

    // The pieces table4.yaml includes, in its order, copied beside the input.
    const fs::path table4 = config / "table4.yaml";
    std::vector<std::string> names;
    try {
      const auto loaded = wtsim::yamlcfg::load(table4.string());
      for (std::size_t i = 1; i < loaded.files.size(); ++i) names.push_back(loaded.files[i]);
    } catch (const ConfigError& e) {
      die(std::string("the config to fuzz from does not load: ") + e.what());
    }
    for (const std::string& name : names) {
      const fs::path from(name);
      if (!fs::equivalent(from.parent_path(), config, ec))
        die("table4.yaml includes a file outside its directory: " + name);
      const std::string text = read_file(from);
      write_file(dir / from.filename(), text.data(), text.size());
      pieces.push_back(Piece{from.filename().string(), {}});
    }
    const std::string body = without_include(read_file(table4));
    write_file(dir / "cases.yaml", body.data(), body.size());
    pieces.push_back(Piece{"cases.yaml", {}});

    for (Piece& p : pieces) {
      try {
        p.keys = top_level_keys(wtsim::yamlcfg::load((dir / p.file).string()));
      } catch (const ConfigError& e) {
        die("piece " + p.file + " does not load on its own: " + e.what());
      }
    }
    // The pieces must make the default scenario again, or replacing one would test nothing.
    write_root({});
    try {
      wtsim::sim::load_scenario(root.string());
    } catch (const ConfigError& e) {
      die(std::string("the pieces do not reassemble into a scenario: ") + e.what());
    }
    fs::remove(root, ec);
  }

  ~Workspace() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }

  // root.yaml: include every piece that defines none of `keys`, then the input (when `keys` is
  // not empty) or nothing else (when it is, to check the pieces at start-up).
  void write_root(const std::vector<std::string>& keys) const {
    std::string text = "include: [";
    bool first = true;
    for (const Piece& p : pieces) {
      const bool replaced = std::any_of(p.keys.begin(), p.keys.end(), [&](const std::string& k) {
        return std::find(keys.begin(), keys.end(), k) != keys.end();
      });
      if (replaced) continue;
      text += (first ? "" : ", ") + p.file;
      first = false;
    }
    if (!keys.empty()) text += (first ? "" : ", ") + input.filename().string();
    text += "]\n";
    write_file(root, text.data(), text.size());
  }
};

std::vector<std::string> overrides_in(const std::string& text) {
  std::vector<std::string> out;
  const std::string prefix = kOverridePrefix;
  std::size_t pos = 0;
  while (pos < text.size() && out.size() < kMaxOverrides) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    if (text.compare(pos, prefix.size(), prefix) == 0 && end - pos >= prefix.size())
      out.push_back(text.substr(pos + prefix.size(), end - pos - prefix.size()));
    pos = end + 1;
  }
  return out;
}

// WTSIM_FUZZ_VERBOSE=1 prints each load's outcome, to see what an input reaches.
bool verbose() {
  static const bool on = [] {
    const char* v = std::getenv("WTSIM_FUZZ_VERBOSE");
    return v != nullptr && *v != '\0' && *v != '0';
  }();
  return on;
}

// Runs `f`; a ConfigError is the expected outcome for bad input and returns false.
template <class F>
bool expect_config_error_only(const char* what, F&& f) {
  try {
    f();
    if (verbose()) std::fprintf(stderr, "  %s: ok\n", what);
    return true;
  } catch (const ConfigError& e) {
    if (verbose()) std::fprintf(stderr, "  %s: %s\n", what, e.what());
    return false;
  } catch (const std::exception& e) {
    die(std::string(what) + " threw " + typeid(e).name() + " (not a ConfigError): " + e.what());
  } catch (...) {
    die(std::string(what) + " threw a non-std::exception");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Workspace ws;  // destroyed at exit, removing the directory
  const std::string text(reinterpret_cast<const char*>(data), size);
  write_file(ws.input, text.data(), text.size());
  std::error_code ec;
  fs::remove(ws.root, ec);  // no input may include a stale root.yaml
  const std::vector<std::string> overrides = overrides_in(text);

  if (text.find("include") != std::string::npos) {
    expect_config_error_only("load_scenario(input)", [&] { wtsim::sim::load_scenario(ws.input.string(), overrides); });
    return 0;
  }
  std::vector<std::string> keys;
  const bool read = expect_config_error_only("yamlcfg::load(input)", [&] {
    keys = top_level_keys(wtsim::yamlcfg::load(ws.input.string(), overrides));
  });
  if (!read || keys.empty()) return 0;
  ws.write_root(keys);
  expect_config_error_only("load_scenario(root including input)",
                           [&] { wtsim::sim::load_scenario(ws.root.string(), overrides); });
  fs::remove(ws.root, ec);
  return 0;
}
