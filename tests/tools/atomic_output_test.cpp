// Atomic outputs, determinism and sharding, through the wtsim binary as a cluster job meets it:
// a batch killed with SIGKILL at random moments, a batch writing onto a full disk, a batch in three
// shards merged back, and one batch flown with different --jobs and case orders.
//
// The property under test throughout: a file under its final name (runs/<case>__<imu>.csv,
// summary.csv, manifest.json) is either absent or complete. "Complete" is checked against a
// reference run of the same command, since the output is deterministic (same config and seed give
// the same bytes), and manifest.json is checked against the SHA-256 it records for every file.
#include <gtest/gtest.h>

#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sim/io/sha256.hpp"
#include "tests/sanitized.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::string kConfig = std::string(WTSIM_SOURCE_DIR) + "/config/table4.yaml";

/// A fresh directory under /tmp (mkdtemp), removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = "/tmp/wtsim-atomic-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp: " + std::string(std::strerror(errno)));
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Result {
  int rc;
  std::string out;  // stdout and stderr together
};

/// Runs `prefix wtsim args... 2>&1` through /bin/sh and collects what it prints.
Result run_sh(const std::vector<std::string>& args, const std::string& prefix = "") {
  std::string cmd = prefix + quote(WTSIM_BINARY);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " 2>&1";
  Result r{-1, ""};
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Result wtsim(const std::vector<std::string>& args) { return run_sh(args); }

/// Starts wtsim with stdout on /dev/null and stderr into `log` (/dev/null when empty); returns
/// its pid.
pid_t spawn_logged(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv_s{WTSIM_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  if (log.empty()) posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  else posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, WTSIM_BINARY, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

/// Starts wtsim with stdout and stderr on /dev/null; returns its pid.
pid_t spawn_quiet(const std::vector<std::string>& args) { return spawn_logged(args, ""); }

int wait_status(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
  return st;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every regular file under `dir`, by path relative to it, with its bytes; hidden names (leftover
/// temporaries) are left out.
std::map<std::string, std::string> final_files(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename().string()[0] == '.') continue;
    out[fs::relative(e.path(), dir).string()] = read_bytes(e.path().string());
  }
  return out;
}

/// Hidden files left under `dir` (a killed process cannot remove its temporaries).
int count_hidden(const std::string& dir) {
  int n = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string()[0] == '.') ++n;
  return n;
}

/// Every regular file under `dir` with its bytes, hidden ones included: what "byte-identical" compares.
std::map<std::string, std::string> every_file(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_bytes(e.path().string());
  return out;
}

int count_runs(const std::map<std::string, std::string>& files) {
  int n = 0;
  for (const auto& [name, bytes] : files) n += name.rfind("runs/", 0) == 0;
  return n;
}

/// manifest.json parses, and every file it lists (its own `files` and each run's) is there with the
/// recorded SHA-256. Returns the number of files it checked.
int check_manifest(const std::string& dir, const std::string& text) {
  json m;
  try {
    m = json::parse(text);
  } catch (const std::exception& e) {
    ADD_FAILURE() << dir << "/manifest.json does not parse: " << e.what();
    return 0;
  }
  int checked = 0;
  auto check = [&](const json& files) {
    if (!files.is_object()) {
      ADD_FAILURE() << dir << "/manifest.json: files is not an object";
      return;
    }
    for (const auto& [name, sha] : files.items()) {
      const std::string path = dir + "/" + name;
      EXPECT_TRUE(fs::is_regular_file(path)) << path << " listed in the manifest but absent";
      EXPECT_EQ(wtsim::io::sha256_hex(read_bytes(path)), sha.get<std::string>()) << path;
      ++checked;
    }
  };
  EXPECT_TRUE(m.contains("files") && m.contains("runs")) << dir << "/manifest.json";
  if (m.contains("files")) check(m.at("files"));
  if (m.contains("runs"))
    for (const auto& r : m.at("runs"))
      if (r.contains("files")) check(r.at("files"));
  return checked;
}

/// Every file under a final name in `dir` is byte-identical to the reference's of the same name,
/// except manifest.json (it holds wall times), which must be consistent with the files it lists.
void expect_only_complete_files(const std::string& dir, const std::map<std::string, std::string>& ref,
                                const std::map<std::string, std::string>& got) {
  for (const auto& [name, bytes] : got) {
    if (name == "manifest.json") {
      check_manifest(dir, bytes);
      continue;
    }
    const auto it = ref.find(name);
    if (it == ref.end()) {
      ADD_FAILURE() << dir << "/" << name << ": a final file the reference run does not have";
      continue;
    }
    // Compared as a flag, not with EXPECT_EQ: the files are ~1 MB and the diff would be unreadable.
    EXPECT_TRUE(bytes == it->second) << dir << "/" << name << ": " << bytes.size() << " bytes, reference "
                                     << it->second.size() << " (truncated or different)";
  }
}

std::vector<std::string> run_args(const std::string& cases, const std::string& imus, int jobs,
                                  const std::string& out) {
  return {"run", kConfig, "--cases", cases, "--imu", imus, "--jobs", std::to_string(jobs), "--out", out};
}

// ---------------------------------------------------------------------------------------------
// SIGKILL at random moments

TEST(AtomicOutput, SigkillLeavesOnlyCompleteFiles) {
  // 8 cases x 2 variants = 16 run files, ~1 MB each: long enough (~1 s) that kills land between
  // files, short enough for 24 kills in well under half a minute.
  const std::string cases = "19-0*,20-01,20-02", imus = "ideal,fog_analog";
  TempDir root;
  const std::string ref_dir = root / "reference";
  const auto t0 = Clock::now();
  const pid_t ref_pid = spawn_quiet(run_args(cases, imus, 2, ref_dir));
  ASSERT_GT(ref_pid, 0);
  const int ref_st = wait_status(ref_pid);
  const double T = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(ref_st) && WEXITSTATUS(ref_st) == 0) << "reference run failed, status " << ref_st;
  std::map<std::string, std::string> ref = final_files(ref_dir);
  const int ref_runs = count_runs(ref);
  ASSERT_EQ(ref_runs, 16);
  ASSERT_TRUE(ref.count("summary.csv") && ref.count("manifest.json"));
  ref.erase("manifest.json");

  // Stratified delays: kill i lands in the i-th of kKills equal slices of [0, 1.1 T], at a
  // pseudo-random point within it (fixed seed), so early, mid-run and late kills all occur. Half as
  // many in a sanitizer build (tests/sanitized.hpp), where each run takes several times longer.
  constexpr int kKills = wtsim::test::kSanitized ? 12 : 24;
  std::mt19937 rng(20240607u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int none = 0, partial = 0, runs_no_manifest = 0, complete = 0, finished_first = 0, temporaries = 0;
  std::printf("reference: %d runs in %.2f s\n", ref_runs, T);
  for (int i = 0; i < kKills; ++i) {
    const double delay = (i + u(rng)) / kKills * 1.1 * T;
    const std::string dir = root / ("kill" + std::to_string(i));
    const pid_t pid = spawn_quiet(run_args(cases, imus, 2, dir));
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, SIGKILL);  // a zombie still accepts the signal, a reaped pid is not reused before waitpid
    const int st = wait_status(pid);
    const bool killed = WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
    if (!killed) {
      ++finished_first;
      EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "kill " << i << ": status " << st;
    }

    const auto got = final_files(dir);
    const int runs = count_runs(got);
    const int hidden = count_hidden(dir);
    temporaries += hidden;
    const bool has_manifest = got.count("manifest.json") > 0;
    expect_only_complete_files(dir, ref, got);
    if (has_manifest) {
      // Written last: everything else is there.
      EXPECT_EQ(runs, ref_runs) << dir;
      EXPECT_EQ(got.count("summary.csv"), 1u) << dir;
      ++complete;
    } else if (runs == ref_runs) {
      ++runs_no_manifest;
    } else if (runs > 0) {
      ++partial;
    } else {
      ++none;
    }
    std::printf("kill %2d at %.3f s: %s, %2d/%d run files, summary %s, manifest %s, %d temporaries left\n", i, delay,
                killed ? "killed" : "finished first", runs, ref_runs, got.count("summary.csv") ? "yes" : "no",
                has_manifest ? "yes" : "no", hidden);
    std::error_code ec;
    fs::remove_all(dir, ec);  // ~15 MB each
  }
  std::printf("%d kills: %d before any file, %d mid-run, %d after the runs (no manifest), %d complete "
              "(%d finished before the signal); %d leftover temporaries\n",
              kKills, none, partial, runs_no_manifest, complete, finished_first, temporaries);
  // Not vacuous: several kills hit while some run files were final and others not yet.
  EXPECT_GE(partial, 3);
  EXPECT_GE(none + partial + runs_no_manifest, kKills / 2) << "most kills should land before the manifest";
}

TEST(AtomicOutput, RerunIntoAFinishedDirectoryDropsItsManifestFirst) {
  // manifest.json says "this directory is a finished batch". A second batch into the same
  // directory (here with another seed, so every run file changes) that is killed after its first
  // run files were renamed into place must not leave the first batch's manifest vouching for them.
  const std::string cases = "19-0*", imus = "ideal,fog_analog";
  TempDir root;
  const std::string dir = root / "out";
  ASSERT_EQ(wtsim(run_args(cases, imus, 2, dir)).rc, 0);
  auto args = run_args(cases, imus, 2, dir);
  args.insert(args.end(), {"--seed", "7"});
  const pid_t pid = spawn_quiet(args);
  ASSERT_GT(pid, 0);
  // Temporaries are named .<name>.tmp.<pid>.<n>, n counting files from 0: once the third (n = 2)
  // exists with two jobs, at least one file of this batch has been renamed onto its final name.
  const std::string third = ".tmp." + std::to_string(pid) + ".2";
  bool seen = false;
  for (const auto deadline = Clock::now() + std::chrono::seconds(20); !seen && Clock::now() < deadline;) {
    std::error_code ec;
    for (fs::directory_iterator it(dir + "/runs", ec), end; !ec && it != end; it.increment(ec))
      seen = seen || it->path().filename().string().find(third) != std::string::npos;
    if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ::kill(pid, SIGKILL);
  wait_status(pid);
  EXPECT_TRUE(seen) << "the second batch was not caught mid-run";
  if (fs::exists(dir + "/manifest.json")) {
    SCOPED_TRACE("a manifest survived the killed rerun");
    EXPECT_GT(check_manifest(dir, read_bytes(dir + "/manifest.json")), 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Full disk

/// A tmpfs mounted on a directory for the lifetime of the object (when the process may mount).
class TmpfsMount {
 public:
  TmpfsMount(const std::string& dir, const std::string& size) : dir_(dir) {
    const std::string opts = "size=" + size;
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, opts.c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~TmpfsMount() {
    if (mounted_ && ::umount2(dir_.c_str(), 0) != 0) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }

 private:
  std::string dir_;
  bool mounted_ = false;
  std::string error_;
};

const std::string kDiskCases = "19-01,19-02";
const std::string kDiskImus = "ideal,fog_analog";

/// What a batch that could not write must show: a non-zero exit, a message naming a file under
/// `out` with the system's error text, no truncated run file, and a summary and manifest (when
/// written) that are whole. The summary legitimately differs from the reference (the failed runs
/// have status `error`), so it is checked for shape, not bytes.
void expect_write_failure(const Result& r, const std::string& out, const std::string& error_text,
                          const std::map<std::string, std::string>& ref) {
  EXPECT_NE(r.rc, 0) << r.out;
  EXPECT_NE(r.rc, 2) << "an I/O failure is not a usage error: " << r.out;
  EXPECT_NE(r.out.find("'" + out + "/"), std::string::npos) << "no path under " << out << " in: " << r.out;
  EXPECT_NE(r.out.find(error_text), std::string::npos) << "no \"" << error_text << "\" in: " << r.out;

  const auto got = final_files(out);
  int runs = 0;
  for (const auto& [name, bytes] : got) {
    if (name.rfind("runs/", 0) == 0) {
      ++runs;
      const auto it = ref.find(name);
      ASSERT_NE(it, ref.end()) << name;
      EXPECT_TRUE(bytes == it->second) << out << "/" << name << ": " << bytes.size() << " bytes, reference "
                                       << it->second.size();
    } else if (name == "summary.csv") {
      const std::string& want = ref.at("summary.csv");
      EXPECT_EQ(bytes.substr(0, bytes.find('\n')), want.substr(0, want.find('\n'))) << "summary header";
      EXPECT_FALSE(bytes.empty() || bytes.back() != '\n') << "summary.csv does not end with a newline";
      EXPECT_EQ(std::count(bytes.begin(), bytes.end(), '\n'), std::count(want.begin(), want.end(), '\n'))
          << "summary.csv: one row per run";
    } else if (name == "manifest.json") {
      check_manifest(out, bytes);
    } else if (name == "config.resolved.yaml") {
      // Written before the first run, whole or not at all: the reference's bytes.
      EXPECT_TRUE(ref.count(name) && bytes == ref.at(name)) << out << "/" << name;
    } else {
      ADD_FAILURE() << out << "/" << name << ": unexpected file";
    }
  }
  std::printf("%s: exit %d, %d/%d run files, summary %s, manifest %s, %d temporaries left\n", out.c_str(), r.rc,
              runs, count_runs(ref), got.count("summary.csv") ? "yes" : "no", got.count("manifest.json") ? "yes" : "no",
              count_hidden(out));
}

std::map<std::string, std::string> disk_reference(const TempDir& root) {
  const Result r = wtsim(run_args(kDiskCases, kDiskImus, 2, root / "reference"));
  EXPECT_EQ(r.rc, 0) << r.out;
  auto ref = final_files(root / "reference");
  ref.erase("manifest.json");
  return ref;
}

/// The batch under `ulimit -f 64` (64 blocks: 32 KiB in dash, 64 KiB in bash) with SIGXFSZ
/// ignored: write(2) past the limit fails with EFBIG, "File too large", for every run file
/// (~1 MB) but not for the summary (~2 KB).
void check_file_size_limit(const TempDir& root, const std::map<std::string, std::string>& ref) {
  const std::string out = root / "limited";
  const Result r = run_sh(run_args(kDiskCases, kDiskImus, 2, out), "trap '' XFSZ; ulimit -f 64; exec ");
  expect_write_failure(r, out, "File too large", ref);
}

TEST(AtomicOutput, FullDiskNamesTheFileAndLeavesNoPartialFile) {
  TempDir root;
  const auto ref = disk_reference(root);
  ASSERT_EQ(count_runs(ref), 4);
  // A write that fails part-way, as on a disk that fills while the batch runs: write(2) past
  // `ulimit -f`, which the free-space check before the batch cannot see.
  check_file_size_limit(root, ref);
  // A disk too small from the start (the batch writes about 10 MB, predicted 14.2 MiB): refused
  // before anything is written, naming the free space (docs/robustness.md "Bad input").
  for (const char* size : {"128k", "2m"}) {
    SCOPED_TRACE(size);
    const std::string disk = root / (std::string("disk_") + size);
    fs::create_directory(disk);
    TmpfsMount mnt(disk, size);  // unmounted when this iteration ends, whatever failed
    if (!mnt.mounted()) {
      std::printf("cannot mount a tmpfs on %s (%s): the file-size limit stands in\n", disk.c_str(),
                  mnt.error().c_str());
      return;
    }
    const std::string out = disk + "/out";
    const Result r = wtsim(run_args(kDiskCases, kDiskImus, 2, out));
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.out.find("free on its filesystem, found a prediction of 14.2 MiB"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "written before the refusal";
  }
}

TEST(AtomicOutput, FileSizeLimitNamesTheFile) {
  // The unprivileged stand-in for a full disk, tested on its own so that CI without mount
  // permission and a root shell exercise the same path.
  TempDir root;
  const auto ref = disk_reference(root);
  ASSERT_EQ(count_runs(ref), 4);
  check_file_size_limit(root, ref);
}

// ---------------------------------------------------------------------------------------------
// Shards and merge

const std::string kShardCases = "19-0*";            // 6 cases
const std::string kShardImus = "ideal,fog_analog";  // x 2 = 12 runs, 4 per shard of 3

std::vector<std::string> shard_args(const std::string& shard, const std::string& out) {
  auto a = run_args(kShardCases, kShardImus, 1, out);
  a.insert(a.end(), {"--shard", shard});
  return a;
}

void expect_same_outputs(const std::string& a, const std::string& b) {
  auto fa = final_files(a), fb = final_files(b);
  fa.erase("manifest.json");
  fb.erase("manifest.json");
  ASSERT_FALSE(fa.empty()) << a;
  for (const auto& [name, bytes] : fa) {
    const auto it = fb.find(name);
    if (it == fb.end()) {
      ADD_FAILURE() << b << "/" << name << " missing";
      continue;
    }
    EXPECT_TRUE(bytes == it->second) << name << " differs between " << a << " and " << b;
  }
  for (const auto& [name, bytes] : fb) EXPECT_TRUE(fa.count(name)) << b << "/" << name << " not in " << a;
}

void expect_refused(const Result& r, const std::vector<std::string>& needles) {
  EXPECT_EQ(r.rc, 2) << r.out;
  for (const auto& n : needles) EXPECT_NE(r.out.find(n), std::string::npos) << "no \"" << n << "\" in: " << r.out;
}

TEST(AtomicOutput, ShardsMergeToTheUnshardedRun) {
  TempDir root;
  const std::string whole = root / "whole", d1 = root / "d1", d2 = root / "d2", d3 = root / "d3";
  ASSERT_EQ(wtsim(run_args(kShardCases, kShardImus, 2, whole)).rc, 0);
  ASSERT_EQ(wtsim(shard_args("1/3", d1)).rc, 0);
  ASSERT_EQ(wtsim(shard_args("2/3", d2)).rc, 0);
  ASSERT_EQ(wtsim(shard_args("3/3", d3)).rc, 0);
  // Round-robin over 12 sorted runs: 4 each, and together all of them.
  EXPECT_EQ(count_runs(final_files(d1)), 4);
  EXPECT_EQ(count_runs(final_files(d2)), 4);
  EXPECT_EQ(count_runs(final_files(d3)), 4);

  const std::string merged = root / "merged";
  const Result m = wtsim({"merge", d1, d2, d3, "--out", merged});
  ASSERT_EQ(m.rc, 0) << m.out;
  expect_same_outputs(whole, merged);
  check_manifest(merged, read_bytes(merged + "/manifest.json"));
  // The order of the shard directories on the command line does not matter.
  const std::string merged2 = root / "merged2";
  ASSERT_EQ(wtsim({"merge", d3, d1, d2, "--out", merged2}).rc, 0);
  expect_same_outputs(whole, merged2);

  // Refusals: exit 2, a message naming the problem, and no manifest in the output directory.
  const std::string bad = root / "bad";
  {
    SCOPED_TRACE("missing shard");
    expect_refused(wtsim({"merge", d1, d2, "--out", bad}), {"3/3", "missing"});
  }
  {
    SCOPED_TRACE("shard given twice");
    expect_refused(wtsim({"merge", d1, d2, d2, d3, "--out", bad}), {d2, "given twice"});
  }
  {
    SCOPED_TRACE("directory without a manifest");
    const std::string empty = root / "unfinished";
    fs::create_directory(empty);
    expect_refused(wtsim({"merge", d1, d2, empty, "--out", bad}), {empty + "/manifest.json", "not found"});
  }
  {
    SCOPED_TRACE("shard of another seed");
    const std::string other = root / "seed7";
    auto a = shard_args("3/3", other);
    a.insert(a.end(), {"--seed", "7"});
    ASSERT_EQ(wtsim(a).rc, 0);
    expect_refused(wtsim({"merge", d1, d2, other, "--out", bad}), {other + "/manifest.json", "seed", "7"});
  }
  for (const char* s : {"0/2", "3/2", "x"}) {
    SCOPED_TRACE(std::string("--shard ") + s);
    expect_refused(wtsim(shard_args(s, root / "never")), {"--shard", std::string("\"") + s + "\""});
    EXPECT_FALSE(fs::exists(root / "never")) << "a usage error runs nothing";
  }
  {
    SCOPED_TRACE("corrupted run file");
    // One byte of one of d2's run files changed: its SHA-256 no longer matches d2's manifest.
    std::string victim;
    for (const auto& e : fs::directory_iterator(d2 + "/runs"))
      if (e.path().filename().string()[0] != '.') victim = e.path().string();
    ASSERT_FALSE(victim.empty());
    std::string bytes = read_bytes(victim);
    const std::size_t at = bytes.size() / 2;
    bytes[at] = bytes[at] == '1' ? '2' : '1';
    std::ofstream(victim, std::ios::binary | std::ios::trunc) << bytes;
    // Into merged2, a finished merge: every file is checked before anything is written, so the
    // finished output keeps every byte, its manifest too.
    const auto before = every_file(merged2);
    expect_refused(wtsim({"merge", d1, d2, d3, "--out", merged2}), {victim, "SHA-256"});
    EXPECT_TRUE(every_file(merged2) == before) << "a refused merge changed the finished output " << merged2;
  }
  EXPECT_FALSE(fs::exists(bad)) << "a refused merge creates nothing";
}

// ---------------------------------------------------------------------------------------------
// Refused merges, locks and signals

/// Waits up to `seconds` for `ready()`, polling every 5 ms; returns whether it became true.
template <class Ready>
bool wait_for(Ready ready, double seconds = 30) {
  for (const auto deadline = Clock::now() + std::chrono::duration<double>(seconds); Clock::now() < deadline;) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return ready();
}

/// A batch that runs for tens of seconds with little output: case 19-01 held for 3000 s with
/// every IMU, one row per second (as the hardening check flies it), so a test can act while a
/// run is in flight without depending on when.
std::vector<std::string> long_run_args(const std::string& out) {
  return {"run", kConfig, "--cases", "19-01", "--imu", "all", "--jobs", "1", "--set", "cases[0].duration_s=3000",
          "--set", "run.log_rate_hz=1", "--out", out};
}

/// A run's temporary file exists in DIR/runs: the run is being flown (AtomicFile opens it first).
bool run_in_flight(const std::string& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir + "/runs", ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

/// Names left under `dir` (recursively) that contain `part`.
std::vector<std::string> names_with(const std::string& dir, const std::string& part) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(part) != std::string::npos) out.push_back(e.path().string());
  return out;
}

TEST(AtomicOutput, SecondWriterOfOneOutIsRefusedNamingTheHolder) {
  TempDir root;
  const std::string out = root / "out";
  const pid_t first = spawn_quiet(long_run_args(out));
  ASSERT_GT(first, 0);
  const std::string lock = out + "/.wtsim.lock";
  const bool holding = wait_for([&] { return read_bytes(lock).rfind("pid ", 0) == 0; });
  // The second writer: another run, and a merge, into the same --out, while the first holds it.
  const Result run2 = wtsim({"run", kConfig, "--cases", "19-04", "--imu", "ideal", "--out", out});
  const Result sweep2 = wtsim({"sweep", kConfig, "--case", "19-03", "--bits", "8", "--update-ms", "1", "--seeds", "1",
                               "--out", out});
  const bool still_running = ::waitpid(first, nullptr, WNOHANG) == 0;
  ::kill(first, SIGTERM);
  const int st = wait_status(first);
  ASSERT_TRUE(holding) << "the first batch never wrote its lock file " << lock;
  EXPECT_TRUE(still_running) << "the first batch ended before the second writer tried";
  for (const Result* r : {&run2, &sweep2}) {
    EXPECT_EQ(r->rc, 2) << r->out;
    EXPECT_NE(r->out.find("pid " + std::to_string(first)), std::string::npos) << "the holder's pid not named: " << r->out;
    EXPECT_NE(r->out.find("wtsim run"), std::string::npos) << "the holder's command not named: " << r->out;
  }
  EXPECT_FALSE(fs::exists(out + "/runs/19-04__ideal.csv")) << "the refused run wrote its file";
  EXPECT_FALSE(fs::exists(out + "/sweep.csv")) << "the refused sweep wrote its file";
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 143) << "status " << st;
  EXPECT_FALSE(fs::exists(lock)) << "the lock file outlived its holder's clean exit";
  // Once the holder is gone, the directory is free again.
  EXPECT_EQ(wtsim({"run", kConfig, "--cases", "19-04", "--imu", "ideal", "--out", out}).rc, 0);
}

TEST(AtomicOutput, SigtermAndSigintStopABatchCleanly) {
  TempDir root;
  for (const int sig : {SIGTERM, SIGINT}) {
    const std::string name = sig == SIGTERM ? "SIGTERM" : "SIGINT";
    SCOPED_TRACE(name);
    const std::string out = root / name, log = root / (name + ".log");
    const pid_t pid = spawn_logged(long_run_args(out), log);
    ASSERT_GT(pid, 0);
    const bool flying = wait_for([&] { return run_in_flight(out); });
    ::kill(pid, sig);
    const int st = wait_status(pid);
    ASSERT_TRUE(flying) << "no run was in flight";
    ASSERT_TRUE(WIFEXITED(st)) << "killed by the signal instead of stopping: status " << st;
    EXPECT_EQ(WEXITSTATUS(st), 128 + sig);
    EXPECT_TRUE(names_with(out, ".tmp.").empty()) << "temporary files left: " << names_with(out, ".tmp.").front();
    EXPECT_FALSE(fs::exists(out + "/manifest.json")) << "an interrupted batch must read as unfinished";
    EXPECT_FALSE(fs::exists(out + "/summary.csv"));
    EXPECT_FALSE(fs::exists(out + "/.wtsim.lock"));
    const std::string err = read_bytes(log);
    EXPECT_NE(err.find("wtsim run: interrupted by " + name + ": "), std::string::npos) << err;
    EXPECT_NE(err.find("runs written, no manifest: the directory is unfinished"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line: " << err;
  }
}

TEST(AtomicOutput, RefusedMergesLeaveEveryDirectoryAsItWas) {
  TempDir root;
  const std::string d1 = root / "d1", d2 = root / "d2", merged = root / "merged";
  auto shard = [&](const std::string& k, const std::string& out, const std::string& cases = "19-0*") {
    auto a = run_args(cases, "ideal", 1, out);
    a.insert(a.end(), {"--shard", k});
    return wtsim(a).rc;
  };
  ASSERT_EQ(shard("1/2", d1), 0);
  ASSERT_EQ(shard("2/2", d2), 0);
  ASSERT_EQ(wtsim({"merge", d1, d2, "--out", merged}).rc, 0);
  const auto shard1 = every_file(d1), shard2 = every_file(d2), finished = every_file(merged);
  const auto unchanged = [&](const char* what) {
    EXPECT_TRUE(every_file(d1) == shard1) << what << ": shard " << d1 << " changed";
    EXPECT_TRUE(every_file(d2) == shard2) << what << ": shard " << d2 << " changed";
    EXPECT_TRUE(every_file(merged) == finished) << what << ": the finished output " << merged << " changed";
    EXPECT_TRUE(names_with(root.path(), ".staging.").empty()) << what << ": a staging directory left";
  };
  {
    SCOPED_TRACE("--out is an input shard, lies inside one, contains one");
    expect_refused(wtsim({"merge", d1, d2, "--out", d2}), {"--out", "is the input shard"});
    expect_refused(wtsim({"merge", d1, d2, "--out", d1 + "/inner"}), {"--out", "lies inside the input shard"});
    expect_refused(wtsim({"merge", d1, d2, "--out", root.path()}), {"--out", "contains the input shard"});
    expect_refused(wtsim({"merge", d1, d2, "--out", d1 + "/."}), {"--out", "is the input shard"});
    EXPECT_FALSE(fs::exists(d1 + "/inner"));
    unchanged("--out among the inputs");
  }
  {
    SCOPED_TRACE("shards of different case selections");
    const std::string other = root / "other";
    ASSERT_EQ(shard("2/2", other, "20-0*"), 0);
    const Result r = wtsim({"merge", d1, other, "--out", root / "fresh"});
    expect_refused(r, {"selection"});
    EXPECT_FALSE(fs::exists(root / "fresh")) << "a refused merge creates its --out";
    fs::remove_all(other);
    unchanged("other selection");
  }
  {
    SCOPED_TRACE("a manifest whose run lists the summary instead of its run file");
    const std::string forged = root / "forged";
    fs::copy(d2, forged, fs::copy_options::recursive);
    json m = json::parse(read_bytes(forged + "/manifest.json"));
    json& files = m["runs"][0]["files"];
    files = json{{"summary.csv", m["files"]["summary.csv"]}};
    std::ofstream(forged + "/manifest.json", std::ios::trunc) << m.dump(2) << "\n";
    expect_refused(wtsim({"merge", d1, forged, "--out", root / "fresh"}), {"runs[0].files", "summary.csv", "only the run's own file"});
    EXPECT_FALSE(fs::exists(root / "fresh"));
    fs::remove_all(forged);
    unchanged("forged files");
  }
  {
    SCOPED_TRACE("a tampered shard, into the finished output and into a fresh one");
    const std::string victim = d2 + "/runs/" + fs::directory_iterator(d2 + "/runs")->path().filename().string();
    std::ofstream(victim, std::ios::app) << "0\n";
    const auto tampered = every_file(d2);
    expect_refused(wtsim({"merge", d1, d2, "--out", merged}), {victim, "SHA-256"});
    expect_refused(wtsim({"merge", d1, d2, "--out", root / "fresh"}), {victim, "SHA-256"});
    EXPECT_FALSE(fs::exists(root / "fresh")) << "a refused merge creates its --out";
    EXPECT_TRUE(every_file(merged) == finished) << "the finished output changed";
    EXPECT_TRUE(every_file(d2) == tampered) << "the tampered shard changed";
    EXPECT_TRUE(every_file(d1) == shard1);
  }
}

TEST(AtomicOutput, SigtermDuringAMergeLeavesTheOutputAsItWas) {
  // Deterministic, without timing: one of d2's run files is replaced by a FIFO, so the merge
  // blocks in open(2) each time it reads that file (once to check it, once to copy it). The test
  // feeds it the right bytes the first time; the second time it sends SIGTERM first, so the
  // signal arrives while the merge is copying into its staging directory.
  TempDir root;
  const std::string d1 = root / "d1", d2 = root / "d2", merged = root / "merged", old = root / "old";
  ASSERT_EQ(wtsim(shard_args("1/3", d1)).rc, 0);
  ASSERT_EQ(wtsim(shard_args("2/3", d2)).rc, 0);
  ASSERT_EQ(wtsim(shard_args("3/3", root / "d3")).rc, 0);
  ASSERT_EQ(wtsim({"merge", d1, d2, root / "d3", "--out", merged}).rc, 0);
  // The finished output to protect: another seed's batch, so every file differs from this merge's.
  for (const char* k : {"1/3", "2/3", "3/3"}) {
    auto a = shard_args(k, old + k[0]);
    a.insert(a.end(), {"--seed", "7"});
    ASSERT_EQ(wtsim(a).rc, 0);
  }
  const std::string out = root / "out";
  ASSERT_EQ(wtsim({"merge", old + "1", old + "2", old + "3", "--out", out}).rc, 0);
  const auto before = every_file(out);

  std::string fifo;
  for (const auto& e : fs::directory_iterator(d2 + "/runs")) fifo = e.path().string();
  const std::string bytes = read_bytes(fifo);
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0) << std::strerror(errno);
  const std::string log = root / "merge.log";
  const pid_t pid = spawn_logged({"merge", d1, d2, root / "d3", "--out", out}, log);
  ASSERT_GT(pid, 0);
  const auto feed = [&] {  // open(2) for writing blocks until the merge opens the FIFO to read
    std::ofstream(fifo, std::ios::binary) << bytes;
  };
  feed();  // the check of every file's SHA-256
  // The check may still be reading what the pipe holds; a writer opened before it closes the
  // FIFO would feed that read. A blocked open(2) holds no descriptor, so once none of the merge's
  // descriptors is the FIFO, the next open to read is the copy's.
  const auto merge_has_fifo_open = [&] {
    std::error_code ec;
    for (fs::directory_iterator it("/proc/" + std::to_string(pid) + "/fd", ec), end; !ec && it != end; it.increment(ec))
      if (fs::read_symlink(it->path(), ec) == fifo) return true;
    return false;
  };
  ASSERT_TRUE(wait_for([&] { return !merge_has_fifo_open(); })) << "the merge kept the FIFO open";
  std::thread second([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);  // returns once the copy has opened it
    ::kill(pid, SIGTERM);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the signal lands before the bytes
    if (fd >= 0) {
      (void)!::write(fd, bytes.data(), bytes.size());
      ::close(fd);
    }
  });
  const int st = wait_status(pid);
  second.join();
  const std::string err = read_bytes(log);
  ASSERT_TRUE(WIFEXITED(st)) << "status " << st << ": " << err;
  EXPECT_EQ(WEXITSTATUS(st), 143) << err;
  EXPECT_NE(err.find("wtsim merge: interrupted by SIGTERM: nothing written into " + out), std::string::npos) << err;
  EXPECT_TRUE(every_file(out) == before) << "the finished output changed";
  EXPECT_TRUE(names_with(root.path(), ".staging.").empty()) << "the staging directory was left";
  EXPECT_TRUE(names_with(root.path(), ".tmp.").empty()) << "a temporary file was left";
}

TEST(AtomicOutput, SigkillDuringAMergeNeverLeavesAFalseManifest) {
  // A merge into a finished output of another batch, killed at spread moments: afterwards the
  // directory is the old output, or unfinished (no manifest), or the new one; a manifest present
  // always lists exactly the run files there, with their SHA-256.
  TempDir root;
  std::vector<std::string> shards, olds;
  for (const char* k : {"1/3", "2/3", "3/3"}) {
    shards.push_back(root / ("s" + std::string(1, k[0])));
    olds.push_back(root / ("o" + std::string(1, k[0])));
    ASSERT_EQ(wtsim(shard_args(k, shards.back())).rc, 0);
    auto a = shard_args(k, olds.back());
    a.insert(a.end(), {"--seed", "7"});
    ASSERT_EQ(wtsim(a).rc, 0);
  }
  auto merge_args = [](const std::vector<std::string>& in, const std::string& out) {
    std::vector<std::string> a{"merge"};
    a.insert(a.end(), in.begin(), in.end());
    a.insert(a.end(), {"--out", out});
    return a;
  };
  const auto t0 = Clock::now();
  ASSERT_EQ(wtsim(merge_args(shards, root / "timing")).rc, 0);
  const double T = std::chrono::duration<double>(Clock::now() - t0).count();
  constexpr int kKills = 12;
  int old_kept = 0, unfinished = 0, new_done = 0;
  for (int i = 0; i < kKills; ++i) {
    const std::string out = root / ("out" + std::to_string(i));
    ASSERT_EQ(wtsim(merge_args(olds, out)).rc, 0);
    const auto old_files = every_file(out);
    const pid_t pid = spawn_quiet(merge_args(shards, out));
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>((i + 0.5) / kKills * 1.2 * T));
    ::kill(pid, SIGKILL);
    wait_status(pid);
    const auto got = every_file(out);
    if (!got.count("manifest.json")) {
      ++unfinished;
      continue;
    }
    if (got == old_files) {
      ++old_kept;
      continue;
    }
    ++new_done;
    const int checked = check_manifest(out, got.at("manifest.json"));
    // The runs, summary.csv and config.resolved.yaml.
    EXPECT_EQ(checked, count_runs(got) + 2) << out << ": the manifest lists other files than those there";
  }
  std::printf("%d kills of a %.3f s merge: %d before it touched the output, %d unfinished, %d finished\n", kKills, T,
              old_kept, unfinished, new_done);
}

// ---------------------------------------------------------------------------------------------
// Determinism through the binary

TEST(AtomicOutput, SameBytesForAnyJobsOrderOrSelection) {
  // fog_analog has noise, so equality means the per-case seeds and sensor streams do not depend
  // on which thread or in which order a run was flown.
  const std::string imus = "ideal,fog_analog";
  TempDir root;
  const std::string j1 = root / "jobs1", j2 = root / "jobs2", j4 = root / "jobs4", alone = root / "alone";
  ASSERT_EQ(wtsim(run_args("19-0*,20-03", imus, 1, j1)).rc, 0);
  ASSERT_EQ(wtsim(run_args("20-03,19-0*", imus, 2, j2)).rc, 0);  // the other order on the command line
  ASSERT_EQ(wtsim(run_args("19-0*,20-03", imus, 4, j4)).rc, 0);
  EXPECT_EQ(count_runs(final_files(j1)), 14);
  {
    SCOPED_TRACE("--jobs 1 vs --jobs 2, cases reversed");
    expect_same_outputs(j1, j2);
  }
  {
    SCOPED_TRACE("--jobs 1 vs --jobs 4");
    expect_same_outputs(j1, j4);
  }

  // 19-03 alone: its run files and its summary rows are those of the big batch.
  ASSERT_EQ(wtsim(run_args("19-03", imus, 1, alone)).rc, 0);
  const auto big = final_files(j1), one = final_files(alone);
  for (const char* f : {"runs/19-03__ideal.csv", "runs/19-03__fog_analog.csv"}) {
    ASSERT_TRUE(one.count(f) && big.count(f)) << f;
    EXPECT_TRUE(one.at(f) == big.at(f)) << f << " differs when the case runs alone";
  }
  auto rows_of = [](const std::string& csv, const std::string& prefix) {
    std::vector<std::string> rows;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);)
      if (line.rfind(prefix, 0) == 0) rows.push_back(line);
    return rows;
  };
  const auto big_rows = rows_of(big.at("summary.csv"), "19-03,");
  EXPECT_EQ(big_rows.size(), 2u);
  EXPECT_EQ(rows_of(one.at("summary.csv"), "19-03,"), big_rows);
}

}  // namespace
