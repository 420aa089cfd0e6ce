// The bad-input fixture set of issue 7 (tests/fixtures/bad_input/index.yaml, which describes its
// format): every malformed or invalid config file, --set value, rate-table CSV and command line
// makes wtsim exit with code 2 and a message naming the place, the key path, what was expected and
// what was found. None may crash, hang, use unbounded memory or leave a file behind.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kFixtures = std::string(WTSIM_SOURCE_DIR) + "/tests/fixtures/bad_input";

constexpr int kTimeoutS = 20;                        // per fixture; a refusal takes milliseconds
constexpr std::size_t kMaxOutput = 64 * 1024;        // a message, not a flood
constexpr long kMaxChildRssKiB = 1024 * 1024;        // 1 GiB: "allocates without bound" fails this

struct Generate {
  std::string file;  // written into the scratch folder
  int mib = 0;
  std::string head, line;  // `line` repeated with {n} numbered
  std::string tail;        // after the repeated lines
  int count = 1;           // files: `file` and `head` with {i} and {next} numbered 0..count-1 and i+1
};

struct Fixture {
  std::string name, kind, replaces, file;
  std::vector<std::string> args, expect;
  std::optional<Generate> generate;
};

// gtest prints a failing parameter with this instead of its bytes.
void PrintTo(const Fixture& f, std::ostream* os) { *os << f.name; }

std::vector<std::string> strings(const YAML::Node& n) {
  std::vector<std::string> out;
  for (const auto& item : n) out.push_back(item.as<std::string>());
  return out;
}

struct Index {
  std::vector<Fixture> fixtures;
  std::string error;  // why the index could not be read; reported by the Index tests
};

// Read once, at registration time: a broken index must fail a test, not abort the program.
const Index& index() {
  static const Index idx = [] {
    Index out;
    try {
      const YAML::Node root = YAML::LoadFile(kFixtures + "/index.yaml");
      for (const auto& e : root["fixtures"]) {
        Fixture f;
        f.name = e["name"].as<std::string>();
        f.kind = e["kind"].as<std::string>();
        f.args = strings(e["args"]);
        f.expect = strings(e["expect"]);
        if (e["replaces"]) f.replaces = e["replaces"].as<std::string>();
        if (e["file"]) f.file = e["file"].as<std::string>();
        if (const YAML::Node g = e["generate"]) {
          f.generate = Generate{g["file"].as<std::string>(), g["mib"].as<int>(), g["head"].as<std::string>(),
                                g["line"].as<std::string>(), g["tail"] ? g["tail"].as<std::string>() : "",
                                g["count"] ? g["count"].as<int>() : 1};
        }
        out.fixtures.push_back(f);
      }
    } catch (const std::exception& e) {
      out.error = e.what();
      out.fixtures.clear();
    }
    return out;
  }();
  return idx;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

std::string shell_quote(const std::string& s) { return "'" + replace_all(s, "'", "'\\''") + "'"; }

// Every path under `dir`, relative to it.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.insert(fs::relative(e.path(), dir).string());
  return out;
}

void generate_one(const Generate& g, const std::string& head, const fs::path& path) {
  fs::create_directories(path.parent_path());  // a file in a directory of its own, e.g. a shard's manifest
  std::ofstream out(path, std::ios::binary);
  out << head;
  const std::uintmax_t target = static_cast<std::uintmax_t>(g.mib) << 20;
  std::uintmax_t size = g.head.size();
  std::string block;
  for (long n = 1; size < target; ++n) {
    const std::string line = replace_all(g.line, "{n}", std::to_string(n));
    block += line;
    size += line.size();
    if (block.size() > (1u << 20)) out << block, block.clear();
  }
  out << block << g.tail;
}

// `count` files: a chain of configs each including the next is c{i}.yaml with "include: c{next}.yaml".
void generate(const Generate& g, const fs::path& scratch) {
  for (int i = 0; i < g.count; ++i) {
    const auto numbered = [&](const std::string& s) {
      return replace_all(replace_all(s, "{i}", std::to_string(i)), "{next}", std::to_string(i + 1));
    };
    generate_one(g, numbered(g.head), scratch / numbered(g.file));
  }
}

// Argument placeholders for what index.yaml cannot hold: {repeat:N:TEXT} is TEXT N times (a
// 200,000-deep --set value), {byte:HH} the raw byte 0xHH (not UTF-8 on its own).
std::string expand(std::string a) {
  for (std::size_t at = a.find("{repeat:"); at != std::string::npos; at = a.find("{repeat:", at)) {
    const std::size_t colon = a.find(':', at + 8), close = a.find('}', colon);
    const long n = std::stol(a.substr(at + 8, colon - at - 8));
    std::string text;
    for (long k = 0; k < n; ++k) text += a.substr(colon + 1, close - colon - 1);
    a.replace(at, close + 1 - at, text);
    at += text.size();
  }
  for (std::size_t at = a.find("{byte:"); at != std::string::npos; at = a.find("{byte:", at)) {
    const char byte = static_cast<char>(std::stoi(a.substr(at + 6, 2), nullptr, 16));
    a.replace(at, 9, 1, byte);
    ++at;
  }
  return a;
}

struct Outcome {
  int rc = -1;  // the exit code, or -1 when wtsim did not exit normally
  std::string out;
  std::size_t out_bytes = 0;
};

Outcome run_in(const fs::path& cwd, const std::vector<std::string>& args) {
  std::string cmd = "cd " + shell_quote(cwd.string()) + " && timeout -k 5 " + std::to_string(kTimeoutS) + " " +
                    shell_quote(WTSIM_BINARY);
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  cmd += " 2>&1 </dev/null";
  Outcome r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, p)) {
    r.out_bytes += n;
    if (r.out.size() < kMaxOutput) r.out.append(buf, n);  // keep draining so the child never blocks
  }
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

class BadInput : public ::testing::TestWithParam<Fixture> {};

TEST_P(BadInput, ExitsTwoWithTheMessage) {
  const Fixture& f = GetParam();
  // Per process, so that two build trees can run the suite at once.
  const fs::path scratch =
      fs::path(::testing::TempDir()) / ("wtsim_bad_input_" + std::to_string(getpid())) / f.name;
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  const fs::path out = scratch / "out";

  std::string config = std::string(WTSIM_SOURCE_DIR) + "/config/table4.yaml";
  if (!f.replaces.empty()) {
    // The repo's config with one file swapped, so the error has the real file:line:col.
    ASSERT_FALSE(f.file.empty()) << "`replaces` needs `file`";
    const fs::path copy = scratch / "config";
    fs::create_directories(copy);
    for (const auto& e : fs::directory_iterator(std::string(WTSIM_SOURCE_DIR) + "/config"))
      if (e.is_regular_file()) fs::copy_file(e.path(), copy / e.path().filename());
    ASSERT_TRUE(fs::exists(copy / f.replaces)) << f.replaces << " is not a file of config/";
    fs::copy_file(kFixtures + "/" + f.file, copy / f.replaces, fs::copy_options::overwrite_existing);
    config = (copy / "table4.yaml").string();
  }
  if (f.generate) generate(*f.generate, scratch);

  std::vector<std::string> args;
  for (std::string a : f.args) {
    a = replace_all(a, "{fixtures}", kFixtures);
    a = replace_all(a, "{config}", config);
    a = replace_all(a, "{scratch}", scratch.string());
    a = replace_all(a, "{out}", out.string());
    args.push_back(expand(a));
  }
  const std::set<std::string> before = listing(scratch);
  const Outcome r = run_in(scratch, args);

  EXPECT_NE(r.rc, 124) << "timed out after " << kTimeoutS << " s (a hang)";
  EXPECT_EQ(r.rc, 2) << r.out;
  for (const std::string& e : f.expect) EXPECT_NE(r.out.find(e), std::string::npos) << "expected \"" << e << "\" in:\n" << r.out;
  for (const char* crash : {"terminate called", "Sanitizer", "Segmentation", "Aborted", "core dumped", "std::bad_alloc",
                            "[json.exception"})
    EXPECT_EQ(r.out.find(crash), std::string::npos) << crash << " in:\n" << r.out;
  EXPECT_LE(r.out_bytes, kMaxOutput) << "a message of " << r.out_bytes << " bytes";

  // Nothing half-written: the output directory absent or empty, and nothing else created.
  if (fs::exists(out)) {
    EXPECT_TRUE(fs::is_empty(out)) << out << " has files";
  }
  std::vector<std::string> created;
  for (const std::string& p : listing(scratch))
    if (!before.count(p)) created.push_back(p);
  if (created.size() == 1 && created[0] == "out") created.clear();
  std::string shown;
  for (const std::string& p : created) shown += " " + p;
  EXPECT_TRUE(created.empty()) << "created:" << shown;

  // ctest runs each fixture in its own process, so this is the largest of this fixture's processes
  // (sh, timeout, wtsim). The loaders' caps keep it at a few MB; 1 GiB leaves room for sanitizers.
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  EXPECT_LT(ru.ru_maxrss, kMaxChildRssKiB) << "peak RSS " << ru.ru_maxrss << " KiB";

  fs::remove_all(scratch);
  std::error_code ec;
  fs::remove(scratch.parent_path(), ec);  // when it is empty, i.e. the last fixture of this process
}

std::string test_name(const ::testing::TestParamInfo<Fixture>& info) {
  std::string n = info.param.name;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Fixtures, BadInput, ::testing::ValuesIn(index().fixtures), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(BadInput);  // an unreadable index fails BadInputIndex

TEST(BadInputIndex, CoversEveryInputKind) {
  ASSERT_TRUE(index().error.empty()) << "index.yaml: " << index().error;
  const std::vector<Fixture>& all = index().fixtures;
  EXPECT_GE(all.size(), 30u) << "issue 7 asks for at least 30 fixtures";
  std::map<std::string, int> per_kind;
  std::set<std::string> names;
  for (const Fixture& f : all) {
    ++per_kind[f.kind];
    EXPECT_TRUE(names.insert(f.name).second) << "name used twice: " << f.name;
    EXPECT_EQ(test_name(::testing::TestParamInfo<Fixture>(f, 0)), f.name) << "name must be [A-Za-z0-9_]: " << f.name;
    EXPECT_FALSE(f.expect.empty()) << f.name << " asserts no message";
    EXPECT_EQ(f.replaces.empty(), f.file.empty()) << f.name << ": `replaces` and `file` go together";
  }
  for (const char* kind : {"yaml", "set", "csv", "args", "dir"}) EXPECT_GT(per_kind[kind], 0) << "no fixture of kind " << kind;
  EXPECT_EQ(per_kind.size(), 5u) << "kinds are yaml, set, csv, args and dir";
}

TEST(BadInputIndex, EveryFixtureFileIsListed) {
  // An orphan fixture would be a test nobody runs.
  std::ifstream in(kFixtures + "/index.yaml");
  std::stringstream text;
  text << in.rdbuf();
  for (const auto& e : fs::directory_iterator(kFixtures)) {
    const std::string name = e.path().filename().string();
    if (name != "index.yaml") {
      EXPECT_NE(text.str().find(name), std::string::npos) << name << " is not in index.yaml";
    }
  }
}

}  // namespace
