#include "sim/run_dir.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/io/sha256.hpp"

namespace wtsim::sim::run_dir {

std::string run_key(const std::string& case_id, const std::string& imu) { return case_id + "__" + imu; }

std::string run_file(const std::string& case_id, const std::string& imu) {
  return std::string(kRuns) + "/" + run_key(case_id, imu) + ".csv";
}

std::string run_file(const std::string& case_id, const std::string& imu, std::uint64_t global_seed) {
  return std::string(kRuns) + "/" + run_key(case_id, imu) + "__s" + std::to_string(global_seed) + ".csv";
}

std::optional<std::pair<std::string, std::string>> split_run_key(const std::string& stem) {
  const auto sep = stem.find("__");
  if (sep == std::string::npos) return std::nullopt;
  return std::make_pair(stem.substr(0, sep), stem.substr(sep + 2));
}

std::string runs_path(const std::string& dir) { return dir + "/" + kRuns; }
std::string summary_path(const std::string& dir) { return dir + "/" + kSummary; }
std::string manifest_path(const std::string& dir) { return dir + "/" + kManifest; }
std::string comparison_path(const std::string& dir) { return dir + "/" + kComparison; }
std::string resolved_config_path(const std::string& dir) { return dir + "/" + kResolvedConfig; }

void begin(const std::string& dir) {
  io::ensure_directory(runs_path(dir));
  const std::string man = manifest_path(dir);
  if (::unlink(man.c_str()) != 0 && errno != ENOENT)
    throw std::runtime_error("cannot remove '" + man + "': " + io::error_text(errno));
  // An earlier batch's resolved config: a batch of a configuration built in code writes none.
  const std::string resolved = resolved_config_path(dir);
  if (::unlink(resolved.c_str()) != 0 && errno != ENOENT)
    throw std::runtime_error("cannot remove '" + resolved + "': " + io::error_text(errno));
  // The run files of an earlier batch: the new manifest would not list them, and identify and
  // report refuse a directory with run files its manifest does not list.
  std::error_code ec;
  for (std::filesystem::directory_iterator it(runs_path(dir), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.' || it->path().extension() != ".csv") continue;
    const std::string p = it->path().string();
    if (::unlink(p.c_str()) != 0 && errno != ENOENT)
      throw std::runtime_error("cannot remove the earlier run file '" + p + "': " + io::error_text(errno));
  }
}

void write_manifest(const std::string& dir, const nlohmann::json& manifest) {
  io::write_file_atomic(manifest_path(dir), manifest.dump(2) + "\n");
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": cannot read");
  return s.str();
}

namespace {

using nlohmann::json;

/// What a JSON value is, for a message: its type, and for a scalar a short excerpt.
std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return std::string("the boolean ") + (v.get<bool>() ? "true" : "false");
    case json::value_t::number_unsigned:
    case json::value_t::number_integer:
    case json::value_t::number_float: return "the number " + v.dump();
    case json::value_t::string: {
      const std::string& t = v.get_ref<const std::string&>();
      std::string shown = json(t.size() > 40 ? t.substr(0, 40) : t).dump(-1, ' ', true, json::error_handler_t::replace);
      if (t.size() > 40) shown += " (" + std::to_string(t.size()) + " bytes, first 40 shown)";
      return "the string " + shown;
    }
    case json::value_t::array: return "an array of " + std::to_string(v.size()) + (v.size() == 1 ? " element" : " elements");
    case json::value_t::object: return "an object of " + std::to_string(v.size()) + (v.size() == 1 ? " key" : " keys");
    default: return "a value of another kind";
  }
}

/// A key of the manifest for a message, quoted, at most 40 bytes.
std::string key_text(const std::string& k) {
  return json(k.size() > 40 ? k.substr(0, 40) + "..." : k).dump(-1, ' ', true, json::error_handler_t::replace);
}

/// Checks one manifest's fields; `at` is the key path so far.
class ShapeCheck {
 public:
  explicit ShapeCheck(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& at, const std::string& expected, const std::string& found) const {
    throw ManifestError(file_ + ": " + at + ": expected " + expected + ", found " + found);
  }
  const json& field(const json& obj, const char* key, const std::string& at) const {
    if (!obj.contains(key)) fail(at + key, "the key of a wtsim run manifest", "none");
    return obj.at(key);
  }
  const std::string& string(const json& v, const std::string& at) const {
    if (!v.is_string()) fail(at, "a string", describe(v));
    return v.get_ref<const std::string&>();
  }
  std::uint64_t whole(const json& v, const std::string& at) const {
    if (!v.is_number_unsigned()) fail(at, "a whole number >= 0", describe(v));
    return v.get<std::uint64_t>();
  }
  void number(const json& v, const std::string& at) const {
    if (!v.is_number()) fail(at, "a number", describe(v));
  }
  void object(const json& v, const std::string& at) const {
    if (!v.is_object()) fail(at, "an object", describe(v));
  }
  void array(const json& v, const std::string& at) const {
    if (!v.is_array()) fail(at, "an array", describe(v));
  }
  /// Keys outside `known` are refused: a manifest is what this program writes, nothing else.
  void only(const json& obj, std::initializer_list<const char*> known, const std::string& at) const {
    for (const auto& [k, v] : obj.items()) {
      bool ok = false;
      for (const char* n : known) ok = ok || k == n;
      if (!ok) {
        std::string list;
        for (const char* n : known) list += (list.empty() ? "" : ", ") + std::string(n);
        fail(at + key_text(k), "one of the keys " + list, "an unknown key");
      }
    }
  }
  /// A case id or IMU name that becomes part of a run file's name.
  const std::string& name(const json& v, const std::string& at) const {
    const std::string& t = string(v, at);
    bool plain = !t.empty() && t.size() <= 128 && t[0] != '.' && t.find("__") == std::string::npos;
    for (const char c : t) plain = plain && static_cast<unsigned char>(c) >= 0x20 && c != '/' && c != '\\' && c != 0x7f;
    if (!plain)
      fail(at, "a name of at most 128 bytes without '/', '\\', control characters, a leading '.' or \"__\"",
           describe(v));
    return t;
  }
  /// A `files` object: file name → SHA-256 of 64 lower-case hex digits.
  std::map<std::string, std::string> files(const json& v, const std::string& at) const {
    object(v, at);
    std::map<std::string, std::string> out;
    for (const auto& [k, sha] : v.items()) {
      const std::string& h = string(sha, at + "." + key_text(k));
      if (h.size() != 64 || h.find_first_not_of("0123456789abcdef") != std::string::npos)
        fail(at + "." + key_text(k), "a SHA-256 of 64 lower-case hex digits", describe(sha));
      out[k] = h;
    }
    return out;
  }

 private:
  std::string file_;
};

/// The deepest nesting of arrays and objects in `text`, scanning without recursion; stops
/// counting past `limit`.
int json_depth(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

/// The manifest's bytes: a regular file of at most kMaxManifestBytes, checked before reading.
std::string read_bounded(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    throw ManifestError(path + ": " + (err == ENOENT ? "not found (the manifest is written last: the directory is "
                                                       "unfinished, its command did not complete)"
                                                     : "cannot read: " + io::error_text(err)));
  }
  if (!S_ISREG(st.st_mode)) throw ManifestError(path + ": expected a regular file, found another kind of file");
  if (static_cast<std::uint64_t>(st.st_size) > kMaxManifestBytes)
    throw ManifestError(path + ": expected a manifest of at most " + std::to_string(kMaxManifestBytes >> 20) +
                        " MiB, found " + std::to_string(static_cast<std::uint64_t>(st.st_size)) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ManifestError(path + ": cannot open");
  std::string bytes(static_cast<std::size_t>(st.st_size) + 1, '\0');  // one more: did it grow?
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) throw ManifestError(path + ": cannot read");
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.size() > static_cast<std::size_t>(st.st_size))
    throw ManifestError(path + ": expected a manifest that stays as it is, found it growing while read");
  return bytes;
}

}  // namespace

std::string file_sha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ManifestError(path + ": expected a file the manifest lists, found none (cannot open)");
  io::Sha256 h;
  std::string block(std::size_t{1} << 16, '\0');
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    h.update(std::string_view(block.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw ManifestError(path + ": cannot read");
  return h.hex_digest();
}

nlohmann::json read_json_record(const std::string& path) {
  const std::string text = read_bounded(path);
  if (json_depth(text, kMaxManifestDepth) > kMaxManifestDepth)
    throw ManifestError(path + ": expected JSON nested at most " + std::to_string(kMaxManifestDepth) +
                        " levels deep, found deeper nesting");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw ManifestError(path + ": expected JSON, found text that is not valid JSON");
  }
}

Manifest read_manifest(const std::string& path) {
  Manifest m;
  m.path = path;
  const std::string bytes = read_bounded(path);
  if (const int d = json_depth(bytes, kMaxManifestDepth); d > kMaxManifestDepth)
    throw ManifestError(path + ": expected JSON nested at most " + std::to_string(kMaxManifestDepth) +
                        " levels deep, found more than " + std::to_string(kMaxManifestDepth));
  try {
    m.json = json::parse(bytes);
  } catch (const json::exception& e) {
    // nlohmann's text after its "[json.exception.parse_error.N] " tag: where and what.
    std::string why = e.what();
    if (const auto at = why.find("] "); at != std::string::npos) why = why.substr(at + 2);
    if (why.size() > 200) why = why.substr(0, 200) + "...";
    throw ManifestError(path + ": expected the JSON of a wtsim run manifest, found invalid JSON (" + why + ")");
  }
  const ShapeCheck c(path);
  const json& j = m.json;
  c.object(j, "the root");
  c.only(j, {"version", "config", "config_sha256", "sets", "overrides", "seed", "seeds", "reference", "jobs", "shard",
             "batch_runs", "selection", "merged_from", "wall_s", "files", "runs"},
         "");
  c.string(c.field(j, "version", ""), "version");
  if (j.contains("config")) c.string(j.at("config"), "config");
  if (j.contains("sets")) {
    c.array(j.at("sets"), "sets");
    for (std::size_t i = 0; i < j.at("sets").size(); ++i) c.string(j.at("sets")[i], "sets[" + std::to_string(i) + "]");
  }
  if (j.contains("overrides")) {
    const json& ov = j.at("overrides");
    c.array(ov, "overrides");
    for (std::size_t i = 0; i < ov.size(); ++i) {
      const std::string at = "overrides[" + std::to_string(i) + "]";
      c.object(ov[i], at);
      c.only(ov[i], {"key", "value", "place"}, at + ".");
      for (const char* k : {"key", "value", "place"}) c.string(c.field(ov[i], k, at + "."), at + "." + k);
    }
  }
  c.string(c.field(j, "config_sha256", ""), "config_sha256");
  m.seed = c.whole(c.field(j, "seed", ""), "seed");
  if (j.contains("seeds")) m.seeds = c.whole(j.at("seeds"), "seeds");
  if (m.seeds < 1) c.fail("seeds", "a whole number >= 1", describe(j.at("seeds")));
  if (j.contains("reference")) c.name(j.at("reference"), "reference");
  if (j.contains("jobs")) c.whole(j.at("jobs"), "jobs");
  if (j.contains("wall_s")) c.number(j.at("wall_s"), "wall_s");
  {
    const std::string& t = c.string(c.field(j, "shard", ""), "shard");
    const auto slash = t.find('/');
    const bool digits = slash != std::string::npos && slash > 0 && slash + 1 < t.size() && t.size() <= 13 &&
                        t.find_first_not_of("0123456789/") == std::string::npos && t.find('/', slash + 1) == std::string::npos;
    if (digits) {
      m.shard_index = std::stoi(t.substr(0, slash));
      m.shard_count = std::stoi(t.substr(slash + 1));
    }
    if (!digits || m.shard_index < 1 || m.shard_index > m.shard_count || m.shard_count > 100000)
      c.fail("shard", "\"K/N\" with 1 <= K <= N <= 100000", describe(j.at("shard")));
  }
  m.batch_runs = c.whole(c.field(j, "batch_runs", ""), "batch_runs");
  if (j.contains("selection")) {
    const json& sel = j.at("selection");
    c.object(sel, "selection");
    c.only(sel, {"cases", "imus"}, "selection.");
    for (const char* k : {"cases", "imus"}) {
      const json& list = c.field(sel, k, "selection.");
      c.array(list, std::string("selection.") + k);
      for (std::size_t i = 0; i < list.size(); ++i) c.name(list[i], std::string("selection.") + k + "[" + std::to_string(i) + "]");
    }
  }
  if (j.contains("merged_from")) {
    c.array(j.at("merged_from"), "merged_from");
    for (std::size_t i = 0; i < j.at("merged_from").size(); ++i)
      c.string(j.at("merged_from")[i], "merged_from[" + std::to_string(i) + "]");
  }
  m.files = c.files(c.field(j, "files", ""), "files");
  for (const auto& [name, sha] : m.files)
    if (name != kSummary && name != kComparison && name != kResolvedConfig)
      c.fail("files." + key_text(name),
             std::string("only \"") + kSummary + "\", \"" + kComparison + "\" and \"" + kResolvedConfig + "\"",
             "another file name");
  if (!m.files.count(kSummary)) c.fail("files", std::string("the key \"") + kSummary + "\"", "none");

  const json& runs = c.field(j, "runs", "");
  c.array(runs, "runs");
  m.runs.reserve(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string at = "runs[" + std::to_string(i) + "].";
    const json& r = runs[i];
    c.object(r, "runs[" + std::to_string(i) + "]");
    c.only(r, {"case", "imu", "status", "message", "seed", "global_seed", "sim_s", "wall_s", "rhs_evals",
               "integrator_resets", "sensor_samples", "clock_phase_s", "files"},
           at);
    ManifestRun run;
    run.entry = &r;
    run.case_id = c.name(c.field(r, "case", at), at + "case");
    run.imu = c.name(c.field(r, "imu", at), at + "imu");
    run.status = c.string(c.field(r, "status", at), at + "status");
    static const char* const kStatuses[] = {"ok", "envelope", "solver_failure", "nonfinite", "timeout", "error"};
    if (std::find(std::begin(kStatuses), std::end(kStatuses), run.status) == std::end(kStatuses))
      c.fail(at + "status", "ok, envelope, solver_failure, nonfinite, timeout or error", describe(r.at("status")));
    if (r.contains("message")) c.string(r.at("message"), at + "message");
    c.whole(c.field(r, "seed", at), at + "seed");
    // A manifest from before several seeds were flown has one: the batch's own.
    run.global_seed = r.contains("global_seed") ? c.whole(r.at("global_seed"), at + "global_seed") : m.seed;
    if (run.global_seed < m.seed || run.global_seed - m.seed >= m.seeds)
      c.fail(at + "global_seed", "a seed of the batch's " + std::to_string(m.seed) + " .. " + std::to_string(m.seed) +
                                     " + " + std::to_string(m.seeds) + " - 1", describe(r.at("global_seed")));
    for (const char* k : {"sim_s", "wall_s"})
      if (r.contains(k)) c.number(r.at(k), at + k);
    for (const char* k : {"rhs_evals", "integrator_resets", "sensor_samples"})
      if (r.contains(k)) c.whole(r.at(k), at + k);
    if (r.contains("clock_phase_s")) {
      const json& ph = r.at("clock_phase_s");
      c.object(ph, at + "clock_phase_s");
      for (const auto& [k, v] : ph.items()) c.number(v, at + "clock_phase_s." + key_text(k));
    }
    run.files = c.files(c.field(r, "files", at), at + "files");
    // A run's one file is its own time history (none when it was flown without one).
    const std::string own = m.seeds > 1 ? run_file(run.case_id, run.imu, run.global_seed) : run_file(run.case_id, run.imu);
    for (const auto& [name, sha] : run.files)
      if (name != own) c.fail(at + "files." + key_text(name), "only the run's own file \"" + own + "\"", "another file name");
    m.runs.push_back(std::move(run));
  }
  return m;
}

Manifest verify_finished(const std::string& dir) {
  struct stat st {};
  if (dir.empty() || ::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw ManifestError((dir.empty() ? std::string("''") : dir) +
                        ": expected the output directory of wtsim run, found no directory");
  Manifest m = read_manifest(manifest_path(dir));
  std::set<std::string> listed;
  const auto check = [&](const std::string& name, const std::string& sha) {
    const std::string p = dir + "/" + name;
    if (file_sha256(p) != sha)
      throw ManifestError(p + ": expected the SHA-256 recorded in " + m.path + ", found other bytes (changed since)");
    listed.insert(name);
  };
  for (const auto& [name, sha] : m.files) check(name, sha);
  for (const ManifestRun& r : m.runs)
    for (const auto& [name, sha] : r.files) check(name, sha);
  // A run file the manifest does not list (left by an earlier batch) would be read as this one's.
  struct stat rs {};
  if (::stat(runs_path(dir).c_str(), &rs) == 0 && S_ISDIR(rs.st_mode)) {
    std::error_code ec;
    for (std::filesystem::directory_iterator it(runs_path(dir), ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.empty() || name[0] == '.' || it->path().extension() != ".csv") continue;
      if (!listed.count(std::string(kRuns) + "/" + name))
        throw ManifestError(runs_path(dir) + "/" + name + ": expected only the run files " + m.path +
                            " lists, found one it does not (left by another batch?)");
    }
  }
  // summary.csv: a header and one row per run of the manifest.
  std::size_t records = 0;
  bool header = false;
  try {
    const std::vector<io::CsvRecord> recs = io::csv_records(read_bytes(summary_path(dir)));
    records = recs.size();
    header = !recs.empty() && recs.front().fields.size() > 2 && recs.front().fields[0] == "case" &&
             recs.front().fields[1] == "imu";
  } catch (const std::exception& e) {
    throw ManifestError(summary_path(dir) + ": expected the summary CSV of " + m.path + ", found " + e.what());
  }
  if (!header || records != m.runs.size() + 1)
    throw ManifestError(summary_path(dir) + ": expected a header \"case,imu,...\" and one row per run of " + m.path +
                        " (" + std::to_string(m.runs.size()) + "), found " + std::to_string(records) + " records" +
                        (header ? "" : " without that header"));
  return m;
}

}  // namespace wtsim::sim::run_dir
