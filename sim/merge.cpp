#include "sim/merge.hpp"

#include <algorithm>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <tuple>

#include "sim/interrupt.hpp"
#include "sim/io/csv.hpp"
#include "sim/io/files.hpp"
#include "sim/io/sha256.hpp"
#include "sim/run_dir.hpp"

namespace wtsim::sim {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Shard {
  std::string dir;
  run_dir::Manifest manifest;
};

struct MergedRun {
  const run_dir::ManifestRun* run = nullptr;
  std::string record;  ///< its summary.csv row as written
  const Shard* from = nullptr;
};

std::string read_whole(const std::string& path) {
  try {
    return run_dir::read_bytes(path);
  } catch (const std::runtime_error& e) {
    throw MergeError(e.what());
  }
}

/// The path with symlinks, "." and ".." resolved, as far as it exists (the rest lexically).
fs::path resolved(const std::string& p) { return io::resolved_path(p); }

/// --out may be no input shard, nor inside one, nor contain one: the merge would replace what it reads.
void check_out_apart(const std::vector<std::string>& dirs, const std::string& out) {
  io::check_output_apart(dirs, out, "shards", "shard");
}

Shard read_shard(const std::string& dir) {
  Shard s;
  s.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw MergeError(dir + ": expected a shard's output directory, found no directory");
  try {
    s.manifest = run_dir::read_manifest(run_dir::manifest_path(dir));
  } catch (const run_dir::ManifestError& e) {
    throw MergeError(e.what());
  }
  return s;
}

/// A manifest key's value for comparing shards (shallow, and within the depth read_manifest allows).
json value_or(const json& m, const char* key) {
  if (m.contains(key)) return m.at(key);
  if (std::string_view(key) == "seeds") return 1;  // one global seed
  return nullptr;
}

/// The shards must come from one batch: same program, config, seeds, reference, selection and
/// size, each shard once.
void check_one_batch(const std::vector<Shard>& shards) {
  const Shard& first = shards.front();
  std::set<int> seen;
  for (const Shard& s : shards) {
    for (const char* k : {"version", "config_sha256", "seed", "seeds", "reference", "selection", "batch_runs"}) {
      const json want = value_or(first.manifest.json, k), got = value_or(s.manifest.json, k);
      if (got != want) {
        const auto shown = [](const json& v) {
          std::string t = v.dump(-1, ' ', true, json::error_handler_t::replace);
          return t.size() > 120 ? t.substr(0, 120) + "..." : t;
        };
        throw MergeError(s.manifest.path + ": " + k + ": expected " + shown(want) + " as in " + first.manifest.path +
                         ", found " + shown(got) + " (not the same batch" +
                         (std::string_view(k) == "selection" ? ": other cases or IMUs" : "") + ")");
      }
    }
    if (s.manifest.shard_count != first.manifest.shard_count)
      throw MergeError(s.manifest.path + ": shard: expected K/" + std::to_string(first.manifest.shard_count) + " as in " +
                       first.manifest.path + ", found " + std::to_string(s.manifest.shard_index) + "/" +
                       std::to_string(s.manifest.shard_count));
    if (!seen.insert(s.manifest.shard_index).second)
      throw MergeError(s.manifest.path + ": shard " + std::to_string(s.manifest.shard_index) + "/" +
                       std::to_string(s.manifest.shard_count) + " given twice");
  }
  for (int k = 1; k <= first.manifest.shard_count; ++k)
    if (!seen.count(k))
      throw MergeError("merge: shard " + std::to_string(k) + "/" + std::to_string(first.manifest.shard_count) +
                       " missing (give every shard's directory)");
}

/// One shard's summary rows paired with its manifest's runs (both are in the batch's order);
/// `header` is the first shard's header row, which every other shard must repeat.
void collect_runs(const Shard& s, std::string& header, std::vector<MergedRun>& runs) {
  const std::string path = run_dir::summary_path(s.dir);
  const std::string text = read_whole(path);
  if (io::sha256_hex(text) != s.manifest.files.at(run_dir::kSummary))
    throw MergeError(path + ": expected the SHA-256 recorded in " + s.manifest.path + ", found other bytes");
  std::vector<io::CsvRecord> recs;
  try {
    recs = io::csv_records(text);
  } catch (const std::exception& e) {
    throw MergeError(path + ": expected a summary CSV, found " + e.what());
  }
  if (recs.empty()) throw MergeError(path + ": expected a header row, found an empty file");
  if (header.empty()) header = recs.front().text;
  else if (recs.front().text != header) throw MergeError(path + ": expected the same columns as the other shards");
  const auto& mruns = s.manifest.runs;
  if (mruns.size() + 1 != recs.size())
    throw MergeError(path + ": expected one row per run of " + s.manifest.path + " (" + std::to_string(mruns.size()) +
                     "), found " + std::to_string(recs.size() - 1));
  const bool seed_column = recs.front().fields.size() > 2 && recs.front().fields[2] == "seed";
  for (std::size_t i = 0; i < mruns.size(); ++i) {
    const run_dir::ManifestRun& m = mruns[i];
    const auto& f = recs[i + 1].fields;
    if (f.size() < 2 || f[0] != m.case_id || f[1] != m.imu)
      throw MergeError(path + ": row " + std::to_string(i + 2) + ": expected run " + m.case_id + "/" + m.imu +
                       " of the manifest, found " + (f.size() >= 2 ? f[0].substr(0, 40) + "/" + f[1].substr(0, 40) : "a short row"));
    if (seed_column && (f.size() < 3 || f[2] != std::to_string(m.global_seed)))
      throw MergeError(path + ": row " + std::to_string(i + 2) + ": expected seed " + std::to_string(m.global_seed) +
                       " of the manifest's run " + m.case_id + "/" + m.imu + ", found " +
                       (f.size() >= 3 ? f[2].substr(0, 40) : "none"));
    runs.push_back({&m, recs[i + 1].text, &s});
  }
}

auto run_order(const MergedRun& r) { return std::tie(r.run->case_id, r.run->imu, r.run->global_seed); }

/// Sorts the runs into the batch's order (case id, IMU, global seed) and checks that they are the
/// whole batch: every case × IMU × seed of its selection once, each in the shard the round-robin
/// of `wtsim run --shard` gives it. The selection is the manifests' (or, from a manifest that
/// predates it, the runs' own cases and IMUs).
void order_runs(std::vector<MergedRun>& runs, const run_dir::Manifest& first) {
  std::sort(runs.begin(), runs.end(), [](const MergedRun& a, const MergedRun& b) { return run_order(a) < run_order(b); });
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (run_order(runs[i]) == run_order(runs[i - 1]))
      throw MergeError("merge: run " + runs[i].run->case_id + "/" + runs[i].run->imu + " seed " +
                       std::to_string(runs[i].run->global_seed) + " is in " + runs[i - 1].from->dir + " and in " +
                       runs[i].from->dir);
  if (runs.size() != first.batch_runs)
    throw MergeError("merge: expected " + std::to_string(first.batch_runs) + " runs in the batch, found " +
                     std::to_string(runs.size()));
  std::set<std::string> cases, imus;
  if (first.json.contains("selection")) {
    for (const auto& c : first.json.at("selection").at("cases")) cases.insert(c.get<std::string>());
    for (const auto& i : first.json.at("selection").at("imus")) imus.insert(i.get<std::string>());
  } else {
    for (const MergedRun& r : runs) cases.insert(r.run->case_id), imus.insert(r.run->imu);
  }
  std::size_t i = 0;
  const auto n = static_cast<std::size_t>(first.shard_count);
  for (const std::string& c : cases)
    for (const std::string& imu : imus)
      for (std::uint64_t k = 0; k < first.seeds; ++k, ++i) {
        const std::string want = c + "/" + imu + " seed " + std::to_string(first.seed + k);
        if (i >= runs.size() || runs[i].run->case_id != c || runs[i].run->imu != imu ||
            runs[i].run->global_seed != first.seed + k)
          throw MergeError("merge: expected run " + want + " of the batch's selection, found " +
                           (i < runs.size() ? runs[i].run->case_id + "/" + runs[i].run->imu + " seed " +
                                                  std::to_string(runs[i].run->global_seed) + " in " + runs[i].from->dir
                                            : std::string("none")) +
                           " (shards of different case or IMU selections?)");
        if (static_cast<std::size_t>(runs[i].from->manifest.shard_index) != i % n + 1)
          throw MergeError("merge: run " + want + " is in shard " + std::to_string(runs[i].from->manifest.shard_index) +
                           " (" + runs[i].from->dir + "), expected shard " + std::to_string(i % n + 1) +
                           " (not the same batch)");
      }
  if (i != runs.size())
    throw MergeError("merge: expected " + std::to_string(i) + " runs of the batch's selection, found " +
                     std::to_string(runs.size()));
}

/// Every run file against the SHA-256 its shard recorded, before anything is written.
void verify_run_files(const std::vector<MergedRun>& runs) {
  for (const MergedRun& r : runs)
    for (const auto& [name, sha] : r.run->files) {
      const std::string src = r.from->dir + "/" + name;
      std::string got;
      try {
        got = run_dir::file_sha256(src);
      } catch (const run_dir::ManifestError& e) {
        throw MergeError(std::string(e.what()) + " (listed in " + r.from->manifest.path + ")");
      }
      if (got != sha)
        throw MergeError(src + ": expected the SHA-256 recorded in " + r.from->manifest.path + ", found other bytes");
      throw_if_interrupted("nothing written");
    }
}

/// A directory beside --out (so on its file system) that the merge writes into: removed with
/// everything in it on destruction, whatever was moved out of it before.
class StagingDir {
 public:
  explicit StagingDir(const std::string& out) {
    const fs::path o = resolved(out);
    path_ = (o.parent_path() / ("." + o.filename().string() + ".staging." + std::to_string(::getpid()))).string();
    std::error_code ec;
    fs::remove_all(path_, ec);  // a previous process of this pid that was killed
    if (!fs::create_directory(path_, ec) || ec)
      throw std::runtime_error("cannot create the staging directory '" + path_ + "' beside --out: " + ec.message());
  }
  ~StagingDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Copies a run file into the staging directory, checking its bytes against the SHA-256 again
/// (it may have changed since verify_run_files): a mismatch leaves no file.
void copy_checked(const std::string& src, const std::string& dst, const std::string& sha, const std::string& manifest) {
  std::ifstream in(src, std::ios::binary);
  if (!in) throw MergeError(src + ": cannot open (listed in " + manifest + ")");
  io::AtomicFile out(dst, io::AtomicFile::Durability::atomic);
  io::Sha256 h;
  std::string block(std::size_t{1} << 16, '\0');
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const std::string_view got(block.data(), static_cast<std::size_t>(in.gcount()));
    h.update(got);
    out.write(got);
  }
  if (in.bad()) throw MergeError(src + ": cannot read");
  if (h.hex_digest() != sha)
    throw MergeError(src + ": expected the SHA-256 recorded in " + manifest + ", found other bytes (changed during the merge)");
  out.commit();
}

/// The merged manifest: the first shard's batch identity, shard "1/1", every run in order.
json merged_manifest(const std::vector<Shard>& shards, const std::vector<std::string>& dirs,
                     const std::vector<MergedRun>& runs, const std::map<std::string, std::string>& files) {
  const json& first = shards.front().manifest.json;
  json man;
  man["version"] = first.at("version");
  if (first.contains("config")) man["config"] = first.at("config");
  man["config_sha256"] = first.at("config_sha256");
  for (const char* k : {"sets", "overrides"})
    if (first.contains(k)) man[k] = first.at(k);
  man["seed"] = first.at("seed");
  man["seeds"] = value_or(first, "seeds");
  if (first.contains("reference")) man["reference"] = first.at("reference");
  man["shard"] = "1/1";
  man["batch_runs"] = runs.size();
  if (first.contains("selection")) man["selection"] = first.at("selection");
  man["merged_from"] = dirs;
  double wall = 0;
  for (const Shard& s : shards)
    if (s.manifest.json.contains("wall_s")) wall += s.manifest.json.at("wall_s").get<double>();
  man["wall_s"] = wall;  // the shards' walls added: the cluster's cost, not the elapsed time
  man["files"] = files;
  man["runs"] = json::array();
  for (const MergedRun& r : runs) man["runs"].push_back(*r.run->entry);
  return man;
}

void rename_or_throw(const std::string& from, const std::string& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int err = errno;
    throw std::runtime_error("cannot move '" + from + "' to '" + to + "': " + io::error_text(err));
  }
}

void unlink_if_there(const std::string& path) {
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    const int err = errno;
    throw std::runtime_error("cannot remove '" + path + "': " + io::error_text(err));
  }
}

/// Moves the staged output into --out: its old manifest first (from then on the directory reads
/// as unfinished), runs/ as a whole (so no stale run file stays), the summary files, the manifest
/// last. Only renames within one file system: nothing here can run out of space.
void commit_staged(const std::string& staging, const std::string& out, bool comparison, bool resolved_config) {
  unlink_if_there(run_dir::manifest_path(out));
  struct stat st {};
  if (::lstat(run_dir::runs_path(out).c_str(), &st) == 0)
    rename_or_throw(run_dir::runs_path(out), staging + "/.replaced-runs");  // removed with the staging
  rename_or_throw(run_dir::runs_path(staging), run_dir::runs_path(out));
  rename_or_throw(run_dir::summary_path(staging), run_dir::summary_path(out));
  if (comparison) rename_or_throw(run_dir::comparison_path(staging), run_dir::comparison_path(out));
  else unlink_if_there(run_dir::comparison_path(out));
  if (resolved_config) rename_or_throw(run_dir::resolved_config_path(staging), run_dir::resolved_config_path(out));
  else unlink_if_there(run_dir::resolved_config_path(out));
  rename_or_throw(run_dir::manifest_path(staging), run_dir::manifest_path(out));
  const int dfd = ::open(out.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);  // best effort, as AtomicFile does
    ::close(dfd);
  }
}

}  // namespace

MergeResult merge_shards(const std::vector<std::string>& dirs, const std::string& out_dir,
                         const run_dir::SummaryOutputs& summary_outputs) {
  if (dirs.empty()) throw MergeError("merge: expected at least one shard directory, found none");
  io::check_output_dir(out_dir);
  check_out_apart(dirs, out_dir);
  // Everything is read and checked before anything is written.
  std::vector<Shard> shards;
  shards.reserve(dirs.size());
  for (const auto& d : dirs) shards.push_back(read_shard(d));
  check_one_batch(shards);
  std::string header;
  std::vector<MergedRun> runs;
  for (const Shard& s : shards) collect_runs(s, header, runs);
  order_runs(runs, shards.front().manifest);
  verify_run_files(runs);

  const io::DirectoryLock lock(out_dir, "wtsim merge");
  const StagingDir staging(out_dir);
  io::ensure_directory(run_dir::runs_path(staging.path()));
  std::size_t copied = 0;
  for (const MergedRun& r : runs) {
    for (const auto& [name, sha] : r.run->files) {
      throw_if_interrupted("nothing written into " + out_dir + " (" + std::to_string(copied) +
                           " files staged and removed)");
      copy_checked(r.from->dir + "/" + name, staging.path() + "/" + name, sha, r.from->manifest.path);
      ++copied;
    }
  }
  std::map<std::string, std::string> files;  // name → SHA-256, for the manifest
  // The shards flew one configuration (their config_sha256 agree): the first one's, resolved.
  if (const auto it = shards.front().manifest.files.find(run_dir::kResolvedConfig);
      it != shards.front().manifest.files.end()) {
    copy_checked(run_dir::resolved_config_path(shards.front().dir), run_dir::resolved_config_path(staging.path()),
                 it->second, shards.front().manifest.path);
    files[run_dir::kResolvedConfig] = it->second;
  }
  std::string summary = header + "\n";
  for (const MergedRun& r : runs) summary += r.record + "\n";
  files[run_dir::kSummary] = io::write_file_atomic(run_dir::summary_path(staging.path()), summary);
  if (summary_outputs) {
    const json ref = value_or(shards.front().manifest.json, "reference");
    files.merge(summary_outputs(staging.path(), summary, ref.is_string() ? ref.get<std::string>() : std::string()));
  }
  run_dir::write_manifest(staging.path(), merged_manifest(shards, dirs, runs, files));
  throw_if_interrupted("nothing written into " + out_dir + " (the staged merge removed)");
  commit_staged(staging.path(), out_dir, files.count(run_dir::kComparison) > 0, files.count(run_dir::kResolvedConfig) > 0);

  MergeResult res;
  res.runs = runs.size();
  std::map<std::string, int> counts;
  for (const MergedRun& r : runs) {
    ++counts[r.run->status];
    if (r.run->status != "ok") ++res.not_ok;
  }
  std::string tally;
  for (const auto& [k, v] : counts) tally += (tally.empty() ? "" : ", ") + std::to_string(v) + " " + k;
  res.summary_line = std::to_string(shards.size()) + " shards, " + std::to_string(res.runs) + " runs: " +
                     (tally.empty() ? "none" : tally) + "; merged into " + out_dir + "/";
  return res;
}

}  // namespace wtsim::sim
