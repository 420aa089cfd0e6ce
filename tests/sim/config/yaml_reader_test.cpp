// Tests of the strict YAML reader. Every case writes its YAML to a fresh temporary directory and
// checks the message text; the expected line:col are counted by hand in the text written (1-based,
// a value's column is where its first character is, a null value reports its key).
#include "sim/config/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

namespace wtsim::yamlcfg {
namespace {

namespace fs = std::filesystem;

class YamlReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("wtsim_yaml_reader_" + std::string(info->name()) + "_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `text` to `rel` under the test directory; returns the path as load() will name it.
  std::string write(const std::string& rel, const std::string& text) const {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p.string();
  }

  fs::path dir_;
};

// The message of the ConfigError `f` throws (any other exception fails the test by escaping).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError thrown>";
}

::testing::AssertionResult HasParts(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& p : parts)
    if (message.find(p) == std::string::npos)
      return ::testing::AssertionFailure() << "missing \"" << p << "\" in: " << message;
  return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------------------------------------
// Valid input

TEST_F(YamlReaderTest, ReadsEveryAccessor) {
  const std::string f = write("plant.yaml",
                              "# wind-tunnel model\n"
                              "mass_kg: 2.5\n"
                              "steps: 3\n"
                              "enabled: true\n"
                              "name: model A\n"
                              "mode: pulley\n"
                              "offset_m: [0.1, -0.2, 3.0e-1]\n"
                              "inertia_kg_m2:\n"
                              "  - [1, 0, 0]\n"
                              "  - [0, 2, 0]\n"
                              "  - [0, 0, 3.]\n"
                              "gains: [1, 2, 3]\n"
                              "labels: [a, \"b c\"]\n"
                              "cables:\n"
                              "  front:\n"
                              "    stiffness_N_m: 4000\n"
                              "  rear: {stiffness_N_m: 3500}\n"
                              "cases:\n"
                              "  - {amplitude_deg: 2}\n"
                              "  - {amplitude_deg: -4.0}\n");
  const Loaded cfg = load(f);
  Map r = root(cfg);
  EXPECT_EQ(r.num("mass_kg", Bounds::positive()), 2.5);
  EXPECT_EQ(r.integer("steps", 1, 10), 3);
  EXPECT_TRUE(r.boolean("enabled"));
  EXPECT_EQ(r.str("name"), "model A");
  EXPECT_EQ(r.choice("mode", {"pulley", "fixed"}), "pulley");
  EXPECT_EQ(r.vec3("offset_m"), Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(r.matrix("inertia_kg_m2", 3, 3), Eigen::Vector3d(1, 2, 3).asDiagonal().toDenseMatrix());
  EXPECT_EQ(r.num_list("gains", 1, 5), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(r.str_list("labels"), (std::vector<std::string>{"a", "b c"}));
  Map cables = r.map("cables");
  Map front = cables.map("front");
  EXPECT_EQ(front.num("stiffness_N_m"), 4000.0);
  EXPECT_EQ(front.path(), "cables.front");
  Map rear = cables.map("rear");
  EXPECT_EQ(rear.num("stiffness_N_m"), 3500.0);
  const std::vector<Map> cases = r.map_list("cases");
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[1].path(), "cases[1]");
  EXPECT_EQ(Map(cases[0]).num("amplitude_deg"), 2.0);
  EXPECT_EQ(Map(cases[1]).num("amplitude_deg"), -4.0);

  // Absent optional keys take their defaults.
  EXPECT_EQ(r.num("damping_N_s_m", 0.25), 0.25);
  EXPECT_EQ(r.integer("seed", 7, 0, 100), 7);
  EXPECT_FALSE(r.boolean("verbose", false));
  EXPECT_EQ(r.str("label", "none"), "none");
  EXPECT_EQ(r.choice("integrator", "cvode", {"cvode", "arkode"}), "cvode");
  EXPECT_EQ(r.vec3("g_m_s2", Eigen::Vector3d(0, 0, 9.81)), Eigen::Vector3d(0, 0, 9.81));

  EXPECT_TRUE(r.has("mass_kg"));
  EXPECT_FALSE(r.has("mass"));
  EXPECT_EQ(r.keys(), (std::vector<std::string>{"mass_kg", "steps", "enabled", "name", "mode", "offset_m",
                                                "inertia_kg_m2", "gains", "labels", "cables", "cases"}));
  // "mass_kg: 2.5" is on line 2; the value starts in column 10.
  EXPECT_EQ(to_string(r.mark("mass_kg")), f + ":2:10");
  EXPECT_EQ(to_string(front.mark()), f + ":16:5");
  EXPECT_NO_THROW(front.done());
  EXPECT_NO_THROW(rear.done());
  EXPECT_NO_THROW(cables.done());
  EXPECT_NO_THROW(cases[0].done());
  EXPECT_NO_THROW(cases[1].done());
  EXPECT_NO_THROW(r.done());

  ASSERT_EQ(cfg.files, (std::vector<std::string>{f}));
  EXPECT_NE(cfg.digest_material.find("mass_kg: 2.5\nsteps: 3\n"), std::string::npos);
}

// A load of the same root file and schema starts from the tree the last one had before its --set
// texts, if every file it read holds the same bytes. Expected, from the files as written: a change
// to an included file, or its removal, is seen by the next load as by a first one (the removal's
// error names the including line, 1:10 of "include: part.yaml"); with the same bytes, the tree and
// the digest's material are a fresh load's, and each load's --set texts are its own.
TEST_F(YamlReaderTest, ALoadOfTheSameFilesSeesTheirBytesOfNow) {
  const std::string top = write("top.yaml", "include: part.yaml\na: 1\n");
  const std::string part = write("part.yaml", "b: {c: 2}\n");
  const Loaded first = load(top, {"b.c=5"});
  EXPECT_EQ(first.root->find("b")->find("c")->text, "5");
  const Loaded second = load(top, {});
  EXPECT_EQ(second.root->find("b")->find("c")->text, "2");  // the first load's --set is not kept
  EXPECT_EQ(second.digest_material + "set 5:b.c=5\n", first.digest_material);
  write("part.yaml", "b: {c: 3}\n");
  const Loaded third = load(top, {});
  EXPECT_EQ(third.root->find("b")->find("c")->text, "3");
  EXPECT_NE(third.digest_material, second.digest_material);
  fs::remove(part);
  EXPECT_TRUE(HasParts(error_of([&] { load(top, {}); }), {top + ":1:10", "part.yaml", "no such file"}));
}

// Reuse::trusted takes the earlier tree without reading the files: a change after it is not
// seen (the Monte Carlo samples fly the bytes the run's digest covers), its --set texts are its
// own, and a checked load afterwards sees the file as it is now. Without an earlier tree of
// the same schema, trusted reads the files as checked does.
TEST_F(YamlReaderTest, ATrustedLoadKeepsTheBytesOfTheEarlierTree) {
  const std::string top = write("trusted.yaml", "include: trusted_part.yaml\na: 1\n");
  write("trusted_part.yaml", "b: {c: 2}\n");
  const Schema schema;  // the files are this test's own (its directory), so is the tree under their key
  const Loaded first = load(top, {}, schema, Reuse::trusted);
  EXPECT_EQ(first.root->find("b")->find("c")->text, "2");
  write("trusted_part.yaml", "b: {c: 3}\n");
  const Loaded trusted = load(top, {"a=7"}, schema, Reuse::trusted);
  EXPECT_EQ(trusted.root->find("b")->find("c")->text, "2");
  EXPECT_EQ(trusted.root->find("a")->text, "7");
  EXPECT_EQ(trusted.digest_material, first.digest_material + "set 3:a=7\n");
  const Loaded checked = load(top, {}, schema, Reuse::checked);
  EXPECT_EQ(checked.root->find("b")->find("c")->text, "3");
  EXPECT_EQ(checked.root->find("a")->text, "1");
}

// What a trusted load's caller says it will not read (Unread) comes out of the earlier tree empty,
// of its kind and at its place, unless something could have changed it: an override of this load
// inside it or around it (a key path or an index below it), or a copy the schema's resolve step
// made from it or into it. The first load, with no earlier tree, gives the whole tree.
TEST_F(YamlReaderTest, ATrustedLoadLeavesWhatItsCallerDoesNotReadEmpty) {
  const std::string top = write("unread.yaml",
                                "v:\n  x: {k: 1}\n  y: {k: 2}\n  z: {k: 3}\n  q: {k: 5}\nw: {k: 4}\nu: [1, 2]\nt: 6\n");
  Schema schema;
  schema.resolve = [](Value&, const Editor&, std::vector<CopiedSubtree>& copies) {
    copies.push_back(CopiedSubtree{"v.x", "v.z", {}});  // as a derived variant would report it
  };
  const std::vector<Unread> unread = {{"w", {}}, {"v", {"y"}}, {"u", {}}};
  const Loaded first = load(top, {}, schema, Reuse::trusted, unread);
  EXPECT_EQ(first.root->find("w")->find("k")->text, "4");
  EXPECT_EQ(first.root->find("v")->find("q")->find("k")->text, "5");

  const Loaded second = load(top, {}, schema, Reuse::trusted, unread);
  const Value* w = second.root->find("w");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->kind, Value::Kind::mapping);
  EXPECT_TRUE(w->entries.empty());
  EXPECT_EQ(w->mark.line, 6);
  const Value* v = second.root->find("v");
  EXPECT_EQ(v->find("y")->find("k")->text, "2");  // read whole
  EXPECT_EQ(v->find("x")->find("k")->text, "1");  // a copy's source
  EXPECT_EQ(v->find("z")->find("k")->text, "3");  // a copy
  ASSERT_NE(v->find("q"), nullptr);
  EXPECT_TRUE(v->find("q")->entries.empty());
  EXPECT_EQ(v->find("q")->mark.line, 5);
  EXPECT_EQ(second.root->find("u")->kind, Value::Kind::sequence);
  EXPECT_TRUE(second.root->find("u")->items.empty());
  EXPECT_EQ(second.root->find("t")->text, "6");  // not named: copied
  EXPECT_EQ(second.digest_material, first.digest_material);

  const Loaded edited = load(top, {"v.q.k=9", "w.k=8", "u[1]=7"}, schema, Reuse::trusted, unread);
  EXPECT_EQ(edited.root->find("v")->find("q")->find("k")->text, "9");
  EXPECT_EQ(edited.root->find("w")->find("k")->text, "8");
  ASSERT_EQ(edited.root->find("u")->items.size(), 2u);
  EXPECT_EQ(edited.root->find("u")->items[1].text, "7");
  // An override around the subtree reaches it too.
  const Loaded around = load(top, {"w={k: 1, j: 2}"}, schema, Reuse::trusted, unread);
  EXPECT_EQ(around.root->find("w")->find("j")->text, "2");
  // A key that only begins like an unread one is another key.
  const Loaded other = load(top, {"tx=1"}, schema, Reuse::trusted, {{"t", {}}});
  EXPECT_EQ(other.root->find("tx")->text, "1");
  EXPECT_EQ(other.root->find("t")->kind, Value::Kind::scalar);
  EXPECT_EQ(other.root->find("t")->text, "");
}

TEST_F(YamlReaderTest, AcceptsPlainDecimalForms) {
  const std::string f = write("n.yaml", "a: 0.5\nb: 3\nc: -2.0e-3\nd: 30.\ne: .5\nf: +1\ng: -0\nh: 1E2\n");
  Map r = root(load(f));
  EXPECT_EQ(r.num("a"), 0.5);
  EXPECT_EQ(r.num("b"), 3.0);
  EXPECT_EQ(r.num("c"), -2.0e-3);
  EXPECT_EQ(r.num("d"), 30.0);
  EXPECT_EQ(r.num("e"), 0.5);
  EXPECT_EQ(r.num("f"), 1.0);
  EXPECT_EQ(r.num("g"), 0.0);
  EXPECT_EQ(r.num("h"), 100.0);
  EXPECT_NO_THROW(r.done());
}

TEST_F(YamlReaderTest, ConsumptionIsSharedByCopiesAndViewsOfOneRoot) {
  const std::string f = write("c.yaml", "x:\n  k: 1\n  j: 2\n");
  const Loaded cfg = load(f);
  Map r = root(cfg);
  Map a = r.map("x");
  Map b = a;           // a copy
  Map c = r.map("x");  // a second view of the same mapping
  b.num("k");
  c.consume("j");
  EXPECT_NO_THROW(a.done());
  EXPECT_NO_THROW(r.done());
  // A new root() starts a fresh record: x was not read there.
  EXPECT_EQ(error_of([&] { root(cfg).done(); }), f + ":1:1: x: unknown key (this mapping takes no keys)");
}

// ---------------------------------------------------------------------------------------------
// Key errors

TEST_F(YamlReaderTest, UnknownKeyListsTheKeysAskedFor) {
  const std::string f = write("u.yaml",
                              "cables:\n"
                              "  front:\n"
                              "    stiffness_N_m: 4000\n"
                              "    stifness_N_m: 1\n");
  Map r = root(load(f));
  Map front = r.map("cables").map("front");
  front.num("stiffness_N_m");
  front.num("damping_N_s_m", 0.0);  // absent, but a valid key: listed as expected
  EXPECT_EQ(
      error_of([&] { front.done(); }),
      f + ":4:5: cables.front.stifness_N_m: unknown key (expected one of: stiffness_N_m, damping_N_s_m)");
}

TEST_F(YamlReaderTest, MissingRequiredKeyPointsAtTheMapping) {
  const std::string f = write("m.yaml",
                              "cables:\n"
                              "  front:\n"
                              "    damping_N_s_m: 1\n");
  Map front = root(load(f)).map("cables").map("front");
  // The mapping `front` starts with its first key, line 3 column 5.
  EXPECT_EQ(error_of([&] { front.num("stiffness_N_m", Bounds::positive()); }),
            f + ":3:5: cables.front.stiffness_N_m: missing required key (expected a number > 0)");
  Map r = root(load(f));
  EXPECT_EQ(error_of([&] { r.map("airframe"); }),
            f + ":1:1: airframe: missing required key (expected a mapping)");
}

// ---------------------------------------------------------------------------------------------
// Value errors

TEST_F(YamlReaderTest, WrongTypeForEachAccessor) {
  const std::string f = write("t.yaml",
                              "n: abc\n"            // 1
                              "i: 2.5\n"            // 2
                              "b: 1\n"              // 3
                              "s: [1]\n"            // 4
                              "c: other\n"          // 5
                              "v: [1, 2]\n"         // 6
                              "m: [[1, 2], [3]]\n"  // 7
                              "l: {a: 1}\n"         // 8
                              "sl: [a, [b]]\n"      // 9
                              "mp: 3\n"             // 10
                              "ml: [1]\n"           // 11
                              "bq: \"true\"\n");    // 12
  Map r = root(load(f));
  EXPECT_EQ(error_of([&] { r.num("n"); }), f + ":1:4: n: expected a number, found \"abc\"");
  EXPECT_EQ(error_of([&] { r.integer("i", 0, 10); }),
            f + ":2:4: i: expected an integer in [0, 10], found 2.5 (not an integer)");
  EXPECT_EQ(error_of([&] { r.boolean("b"); }), f + ":3:4: b: expected true or false, found 1");
  EXPECT_EQ(error_of([&] { r.str("s"); }), f + ":4:4: s: expected a string, found a sequence");
  const std::vector<std::string> kinds = {"pulley", "fixed"};
  EXPECT_EQ(error_of([&] { r.choice("c", kinds); }),
            f + ":5:4: c: expected one of: pulley, fixed, found \"other\"");
  EXPECT_EQ(error_of([&] { r.vec3("v"); }),
            f + ":6:4: v: expected a sequence of 3 numbers, found a sequence of 2 items");
  // Row 1 "[3]" starts at column 13 of "m: [[1, 2], [3]]".
  EXPECT_EQ(error_of([&] { r.matrix("m", -1, -1); }),
            f + ":7:13: m[1]: expected a row of 2 numbers (as row 0), found a sequence of 1 item");
  EXPECT_EQ(error_of([&] { r.num_list("l", 1, 5); }),
            f + ":8:4: l: expected a sequence of 1 to 5 numbers, found a mapping");
  // The inner "[b]" starts at column 9 of "sl: [a, [b]]".
  EXPECT_EQ(error_of([&] { r.str_list("sl"); }), f + ":9:9: sl[1]: expected a string, found a sequence");
  EXPECT_EQ(error_of([&] { r.map("mp"); }), f + ":10:5: mp: expected a mapping, found 3");
  EXPECT_EQ(error_of([&] { r.map_list("ml"); }), f + ":11:6: ml[0]: expected a mapping, found 1");
  EXPECT_EQ(error_of([&] { r.boolean("bq"); }),
            f + ":12:5: bq: expected true or false, found \"true\" (a quoted string; remove the quotes)");
}

TEST_F(YamlReaderTest, MatrixShapeErrors) {
  const std::string f = write("mx.yaml", "a: [[1, 2], [3, 4]]\nb: []\nc: [[1, x]]\n");
  Map r = root(load(f));
  EXPECT_EQ(error_of([&] { r.matrix("a", 3, 2); }),
            f + ":1:4: a: expected a 3x2 matrix (3 rows of 2 numbers), found a sequence of 2 items");
  EXPECT_EQ(error_of([&] { r.matrix("a", 2, 3); }),
            f + ":1:5: a[0]: expected a row of 3 numbers, found a sequence of 2 items");
  EXPECT_EQ(error_of([&] { r.matrix("b", -1, 2); }),
            f + ":2:4: b: expected a matrix (a sequence of rows of 2 numbers), found an empty sequence");
  // "x" is column 9 of "c: [[1, x]]".
  EXPECT_EQ(error_of([&] { r.matrix("c", 1, 2); }), f + ":3:9: c[0][1]: expected a number, found \"x\"");
}

// Each rejected form is written as "x: <text>" so the value starts at 1:4; a null value reports
// its key at 1:1.
TEST_F(YamlReaderTest, RejectsNumberLookAlikes) {
  struct Case {
    const char* text;
    const char* position;
    const char* found;
  };
  const Case cases[] = {
      {"0x1F", ":1:4", "0x1F (hexadecimal; write a decimal number)"},
      {"010", ":1:4", "010 (leading zero, which YAML 1.1 reads as octal; write a decimal number)"},
      {"0o7", ":1:4", "0o7 (octal; write a decimal number)"},
      {".nan", ":1:4", ".nan (non-finite)"},
      {".inf", ":1:4", ".inf (non-finite)"},
      {"-.inf", ":1:4", "-.inf (non-finite)"},
      {"yes", ":1:4", "yes (a YAML 1.1 boolean)"},
      {"true", ":1:4", "true (a boolean)"},
      {"\"3\"", ":1:4", "\"3\" (a quoted string; remove the quotes)"},
      {"'2.5'", ":1:4", "\"2.5\" (a quoted string; remove the quotes)"},
      {"1_000", ":1:4", "\"1_000\""},
      {"1e999", ":1:4", "1e999 (outside the range of a double)"},
      {"", ":1:1", "null"},
      {"~", ":1:1", "null"},
      {"[1]", ":1:4", "a sequence"},
      {"{a: 1}", ":1:4", "a mapping"},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string f = write("x" + std::to_string(i++) + ".yaml", std::string("x: ") + c.text + "\n");
    Map r = root(load(f));
    EXPECT_EQ(error_of([&] { r.num("x"); }), f + c.position + ": x: expected a number, found " + c.found);
  }
}

TEST_F(YamlReaderTest, RejectsValuesOutOfBounds) {
  const std::string f = write("b.yaml",
                              "cables:\n"
                              "  front:\n"
                              "    stiffness_N_m: -40\n"
                              "    ratio: 1.5\n"
                              "    offset_m: [0, -1, 0]\n"
                              "    count: 12\n"
                              "    weights: [0.5, 0]\n");
  Map front = root(load(f)).map("cables").map("front");
  // "    stiffness_N_m: -40": the key fills columns 5-17, the value starts at 20.
  EXPECT_EQ(error_of([&] { front.num("stiffness_N_m", Bounds::positive()); }),
            f + ":3:20: cables.front.stiffness_N_m: expected a number > 0, found -40");
  EXPECT_EQ(error_of([&] { front.num("ratio", Bounds::closed(0, 1)); }),
            f + ":4:12: cables.front.ratio: expected a number in [0, 1], found 1.5");
  // "    offset_m: [0, -1, 0]": element 1 starts at column 19.
  EXPECT_EQ(error_of([&] { front.vec3("offset_m", Bounds::nonnegative()); }),
            f + ":5:19: cables.front.offset_m[1]: expected a number >= 0, found -1");
  EXPECT_EQ(error_of([&] { front.integer("count", 0, 10); }),
            f + ":6:12: cables.front.count: expected an integer in [0, 10], found 12");
  // "    weights: [0.5, 0]": element 1 starts at column 20; 0 is outside (0, 1].
  EXPECT_EQ(error_of([&] { front.num_list("weights", 2, 2, Bounds::open_closed(0, 1)); }),
            f + ":7:20: cables.front.weights[1]: expected a number in (0, 1], found 0");
}

TEST_F(YamlReaderTest, FailHelpersUseTheKeyOrTheMappingMark) {
  const std::string f = write("h.yaml", "cable:\n  kind: pulley\n");
  Map cable = root(load(f)).map("cable");
  EXPECT_EQ(error_of([&] { cable.fail("kind", "fixed (pulley needs two anchors)", "pulley"); }),
            f + ":2:9: cable.kind: expected fixed (pulley needs two anchors), found pulley");
  EXPECT_EQ(error_of([&] { cable.fail_here("anchors coincide"); }), f + ":2:3: cable: anchors coincide");
}

TEST_F(YamlReaderTest, BoundsDescribeAndContain) {
  EXPECT_EQ(Bounds::any().describe(), "");
  EXPECT_EQ(Bounds::positive().describe(), "> 0");
  EXPECT_EQ(Bounds::closed_open(-0.5, 2).describe(), "in [-0.5, 2)");
  EXPECT_EQ(Bounds::at_most(1e20).describe(), "<= 1e+20");
  EXPECT_TRUE(Bounds::nonnegative().contains(0.0));
  EXPECT_FALSE(Bounds::positive().contains(0.0));
  EXPECT_FALSE(Bounds::any().contains(std::numeric_limits<double>::infinity()));
  EXPECT_THROW(Bounds::closed(1, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Structural errors found while loading

TEST_F(YamlReaderTest, DuplicateKeyInNestedMapping) {
  const std::string f = write("d.yaml",
                              "cables:\n"
                              "  front:\n"
                              "    stiffness_N_m: 1\n"
                              "    damping_N_s_m: 2\n"
                              "    stiffness_N_m: 3\n");
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":5:5: cables.front.stiffness_N_m: duplicate key (first defined at " + f + ":3:5)");
}

TEST_F(YamlReaderTest, DuplicateKeyInFlowMapping) {
  const std::string f = write("d.yaml", "a: {b: 1, b: 2}\n");
  // The second "b" is column 11 of "a: {b: 1, b: 2}".
  EXPECT_EQ(error_of([&] { load(f); }), f + ":1:11: a.b: duplicate key (first defined at " + f + ":1:5)");
}

TEST_F(YamlReaderTest, ScalarRoot) {
  const std::string f = write("s.yaml", "just text\n");
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":1:1: expected a mapping at the root, found the scalar \"just text\"");
}

TEST_F(YamlReaderTest, SequenceRoot) {
  const std::string f = write("s.yaml", "- 1\n- 2\n");
  EXPECT_EQ(error_of([&] { load(f); }), f + ":1:1: expected a mapping at the root, found a sequence");
}

TEST_F(YamlReaderTest, EmptyFileAndCommentOnlyFile) {
  const std::string empty = write("e.yaml", "");
  EXPECT_EQ(error_of([&] { load(empty); }),
            empty + ":1:1: expected a mapping at the root, found an empty document");
  const std::string comment = write("c.yaml", "# nothing here\n");
  EXPECT_EQ(error_of([&] { load(comment); }),
            comment + ":1:1: expected a mapping at the root, found an empty document");
}

TEST_F(YamlReaderTest, CommaOnlyFile) {
  // yaml-cpp reads a lone "," as a null document; either way it is no mapping.
  const std::string f = write("comma.yaml", ",");
  EXPECT_TRUE(HasParts(error_of([&] { load(f); }), {f + ":1:1: ", "expected a mapping at the root, found"}));
}

TEST_F(YamlReaderTest, SyntaxErrorHasOneBasedPosition) {
  // The unclosed flow sequence is reported at " b" on line 2, column 3 (yaml-cpp's 1:2, 0-based).
  const std::string f = write("syn.yaml", "a: [1, 2\n b: 3");
  EXPECT_EQ(error_of([&] { load(f); }), f + ":2:3: YAML syntax error: end of sequence flow not found");
}

TEST_F(YamlReaderTest, MissingFile) {
  const std::string f = (dir_ / "nope.yaml").string();
  EXPECT_EQ(error_of([&] { load(f); }), f + ": cannot open \"" + f + "\": no such file");
}

TEST_F(YamlReaderTest, FileOverTheSizeCapIsRefusedUnread) {
  // 5 MiB of comments: valid YAML, refused by its size alone (the cap is 4 MiB per file).
  const std::string big = write("big.yaml", std::string(5u << 20, '#'));
  EXPECT_EQ(error_of([&] { load(big); }), big + ": expected a config file of at most 4 MiB, found 5.0 MiB");
  // An included file's error points at its include line and names the file.
  const std::string top = write("top.yaml", "a: 1\ninclude: big.yaml\n");
  EXPECT_EQ(error_of([&] { load(top); }),
            top + ":2:10: include: expected a config file of at most 4 MiB, found 5.0 MiB in \"" + big + "\"");
}

TEST_F(YamlReaderTest, DeviceIsNotReadAsAFile) {
  // /dev/zero would never end; it is refused before reading.
  EXPECT_EQ(error_of([&] { load("/dev/zero"); }),
            "/dev/zero: expected a regular file, found \"/dev/zero\", a device, socket or pipe");
}

TEST_F(YamlReaderTest, NullRootShowsWhatWasWritten) {
  const std::string f = write("comma.yaml", ",\n");
  EXPECT_EQ(error_of([&] { load(f); }), f + ":1:1: expected a mapping at the root, found \",\" (which YAML reads as null)");
}

TEST_F(YamlReaderTest, SecondDocumentIsAnError) {
  const std::string f = write("two.yaml", "a: 1\n---\nb: 2\n");
  EXPECT_TRUE(HasParts(error_of([&] { load(f); }),
                       {f + ":2:", "expected a single YAML document, found a second one"}));
}

TEST_F(YamlReaderTest, TagsAreRejected) {
  const std::string f = write("tag.yaml", "a: !!str 3\n");
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":1:4: a: expected a value without a YAML tag, found the tag tag:yaml.org,2002:str");
}

TEST_F(YamlReaderTest, NonScalarKeyIsAnError) {
  const std::string f = write("k.yaml", "a: 1\n? [1, 2]\n: 3\n");
  EXPECT_EQ(error_of([&] { load(f); }), f + ":2:3: expected a scalar key, found a sequence");
}

TEST_F(YamlReaderTest, DeepNestingIsAConfigError) {
  // Level 1 is the root mapping and level 2 the value of a at column 4; level 65 (the first one
  // refused) is therefore at column 67, 63 brackets inside a.
  const std::string f = write("deep.yaml", "a: " + std::string(200, '[') + std::string(200, ']') + "\n");
  std::string path = "a";
  for (int i = 0; i < 63; ++i) path += "[0]";
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":1:67: " + path + ": expected nesting of at most 64 levels, found a value nested deeper than 64 levels");

  // Deeper than yaml-cpp's own guard (2000): refused by the parser, still a ConfigError.
  const std::string g = write("deeper.yaml", "a: " + std::string(5000, '[') + std::string(5000, ']') + "\n");
  EXPECT_TRUE(HasParts(error_of([&] { load(g); }), {g + ":1:", "nested deeper than 64 levels"}));
}

TEST_F(YamlReaderTest, OpenBracketsAreCountedBeforeParsing) {
  // 257 '[' open at once: refused by the lexical count, at the 257th (column 4 + 256 = 260).
  const std::string f = write("open.yaml", "a: " + std::string(257, '[') + "\n");
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":1:260: expected nesting of at most 64 levels, found a value nested deeper than 64 levels (more than "
                "256 '[' or '{' open at once, refused before parsing)");
  // 200,000 deep, in a file and in a --set value (more than a command line can carry, 128 KiB).
  const std::string g = write("deep.yaml", "a: " + std::string(200000, '[') + "\n");
  EXPECT_TRUE(HasParts(error_of([&] { load(g); }), {g + ":1:260: ", "refused before parsing"}));
  const std::string h = write("ok.yaml", "a: 1\n");
  EXPECT_TRUE(HasParts(error_of([&] { load(h, {"a=" + std::string(200000, '{')}); }),
                       {"--set \"a={{{{", "...\": a: expected nesting of at most 64 levels"}));
  std::string block = "a=";
  for (int i = 0; i < 100000; ++i) block += "- ";
  EXPECT_TRUE(HasParts(error_of([&] { load(h, {block + "1"}); }), {"a: expected nesting of at most 64 levels"}));

  // Brackets in quoted scalars and comments are not counted; nor is a quote inside a plain word.
  const std::string many(300, '[');
  const std::string ok = write("quoted.yaml", "d: \"" + many + "\"\ns: '" + many + "''" + many + "'\n# " + many +
                                                  "\np: the memo's words\nn: [1, [2]]\n");
  const Loaded cfg = load(ok);
  Map r = root(cfg);
  EXPECT_EQ(r.str("d"), many);
  EXPECT_EQ(r.str("s"), many + "'" + many);
  EXPECT_EQ(r.str("p"), "the memo's words");
  // A plain word's apostrophe opens no quote, so brackets after it still count.
  const std::string sneaky = write("sneaky.yaml", "a: x' " + std::string(300, '[') + "\n");
  EXPECT_TRUE(HasParts(error_of([&] { load(sneaky); }), {"refused before parsing"}));
}

TEST_F(YamlReaderTest, SelfReferencingAliasIsAConfigError) {
  // yaml-cpp registers the anchor before the sequence content, so *x is the sequence itself.
  const std::string f = write("alias.yaml", "a: &x [*x]\n");
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":1:4: a[0]: expected a value that does not contain itself, found an alias cycle (an alias refers to a "
                "node that contains it)");
  const std::string g = write("alias_map.yaml", "b: &y {c: *y}\n");
  EXPECT_EQ(error_of([&] { load(g); }),
            g + ":1:4: b.c: expected a value that does not contain itself, found an alias cycle (an alias refers to a "
                "node that contains it)");
}

TEST_F(YamlReaderTest, HarmlessAliasIsExpanded) {
  const std::string f = write("alias.yaml", "base: &b [1, 2, 3]\ncopy: *b\n");
  Map r = root(load(f));
  EXPECT_EQ(r.vec3("base"), r.vec3("copy"));
}

TEST_F(YamlReaderTest, ExponentialAliasExpansionHitsTheNodeLimit) {
  // Each level repeats the previous one ten times: level g expands to 10^7 nodes.
  std::string text = "a: &a [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n";
  const std::string names = "abcdefg";
  for (std::size_t i = 1; i < names.size(); ++i) {
    const std::string prev = "*" + names.substr(i - 1, 1);
    text += names.substr(i, 1) + ": &" + names.substr(i, 1) + " [" + prev;
    for (int k = 0; k < 9; ++k) text += ", " + prev;
    text += "]\n";
  }
  const std::string f = write("laughs.yaml", text);
  // Reported at the first key whose value expands past the limit: f (10^6 nodes and more).
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":6:4: f: expected at most 1000000 YAML nodes, found more than 1000000 (aliases count at every use)");
}

// ---------------------------------------------------------------------------------------------
// Includes

TEST_F(YamlReaderTest, IncludesAreMergedInOrder) {
  const std::string top = write("main.yaml",
                                "include: [parts/cables.yaml, airframe.yaml]\n"
                                "case: 1\n");
  const std::string cables = write("parts/cables.yaml", "include: more.yaml\ncables: {k_N_m: 10}\n");
  const std::string more = write("parts/more.yaml", "sensors: {n: 2}\n");
  const std::string airframe = write("airframe.yaml", "airframe:\n  mass_kg: 2\n");
  const Loaded cfg = load(top);
  EXPECT_EQ(cfg.files, (std::vector<std::string>{top, cables, more, airframe}));
  Map r = root(cfg);
  EXPECT_FALSE(r.has("include"));
  EXPECT_EQ(r.keys(), (std::vector<std::string>{"case", "cables", "sensors", "airframe"}));
  Map af = r.map("airframe");
  EXPECT_EQ(af.num("mass_kg"), 2.0);
  EXPECT_EQ(to_string(af.mark("mass_kg")), airframe + ":2:12");  // nodes remember their file
  EXPECT_EQ(r.map("sensors").integer("n", 0, 9), 2);
  EXPECT_EQ(r.map("cables").num("k_N_m"), 10.0);
  r.num("case");
  EXPECT_NO_THROW(r.done());

  // Every file is in the digest input with its name and size in front.
  const std::string more_text = "sensors: {n: 2}\n";
  EXPECT_NE(cfg.digest_material.find("file " + std::to_string(more.size()) + ":" + more + " " +
                                     std::to_string(more_text.size()) + ":" + more_text),
            std::string::npos);
}

TEST_F(YamlReaderTest, KeyDefinedInTwoFiles) {
  const std::string top = write("main.yaml", "include: other.yaml\nmass_kg: 1\n");
  const std::string other = write("other.yaml", "x: 1\nmass_kg: 2\n");
  EXPECT_EQ(error_of([&] { load(top); }),
            top + ":2:1: mass_kg: top-level key defined twice: here and at " + other +
                ":2:1, in a file this one includes (change an included value through overrides:, e.g. overrides: "
                "{mass_kg: ...})");
}

TEST_F(YamlReaderTest, IncludeCycle) {
  const std::string a = write("a.yaml", "include: b.yaml\na: 1\n");
  const std::string b = write("b.yaml", "include: [a.yaml]\nb: 2\n");
  // "a.yaml" starts at column 11 of "include: [a.yaml]".
  EXPECT_EQ(error_of([&] { load(a); }),
            b + ":1:11: include[0]: expected a file that is not already being read, found an include cycle: " + a +
                " -> " + b + " -> " + a);
}

TEST_F(YamlReaderTest, FileIncludedTwice) {
  const std::string top = write("main.yaml", "include: [x.yaml, y.yaml]\n");
  write("x.yaml", "include: common.yaml\nx: 1\n");
  write("common.yaml", "c: 1\n");
  const std::string y = write("y.yaml", "include: common.yaml\ny: 1\n");
  EXPECT_TRUE(HasParts(error_of([&] { load(top); }), {y + ":1:10: include: file ", "is included twice"}));
}


TEST_F(YamlReaderTest, IncludeChainOf32FilesIsRead) {
  // 32 files open at once: the root c0 and 31 nested includes, the deepest allowed.
  for (int i = 0; i < 31; ++i)
    write("c" + std::to_string(i) + ".yaml",
          "include: c" + std::to_string(i + 1) + ".yaml\nk" + std::to_string(i) + ": 1\n");
  write("c31.yaml", "k31: 1\n");
  const Loaded cfg = load((dir_ / "c0.yaml").string());
  EXPECT_EQ(cfg.files.size(), 32u);
  EXPECT_EQ(cfg.root->entries.size(), 32u);
}

TEST_F(YamlReaderTest, IncludeChainOf33FilesIsRefusedAtTheInclude) {
  for (int i = 0; i < 32; ++i) write("c" + std::to_string(i) + ".yaml", "include: c" + std::to_string(i + 1) + ".yaml\n");
  write("c32.yaml", "k: 1\n");
  const std::string c0 = (dir_ / "c0.yaml").string(), c31 = (dir_ / "c31.yaml").string();
  // "c32.yaml" starts at column 10 of "include: c32.yaml" in c31.yaml, the 32nd file open.
  EXPECT_TRUE(HasParts(error_of([&] { load(c0); }),
                       {c31 + ":1:10: include: expected includes nested at most 32 files deep, found a deeper include "
                              "chain: \"" + c0 + "\" -> ",
                        " -> ... -> ", "c32.yaml\""}));
}

TEST_F(YamlReaderTest, IncludeChainOf20000FilesStopsAtTheLimit) {
  // Without the limit each level is a stack frame and an open parse: such a chain crashed.
  for (int i = 0; i < 20000; ++i)
    write("c" + std::to_string(i) + ".yaml", "include: [c" + std::to_string(i + 1) + ".yaml]\n");
  EXPECT_TRUE(HasParts(error_of([&] { load((dir_ / "c0.yaml").string()); }),
                       {"c31.yaml:1:11: include[0]: expected includes nested at most 32 files deep"}));
}

TEST_F(YamlReaderTest, LongAndControlKeysAreExcerptsInTheKeyPath) {
  const std::string big(2 << 20, 'k');
  const std::string f = write("keys.yaml", "a:\n  ? " + big + "\n  : 1\n");
  const Loaded cfg = load(f);
  Map a = root(cfg).map("a");
  EXPECT_EQ(error_of([&] { a.done(); }),
            f + ":2:5: a.\"" + std::string(60, 'k') + "...\": unknown key (this mapping takes no keys)");

  const std::string g = write("newline.yaml", "a:\n  \"x\\ny: forged\": 1\n");
  const Loaded cfg2 = load(g);
  Map a2 = root(cfg2).map("a");
  EXPECT_EQ(error_of([&] { a2.done(); }), g + ":2:3: a.\"x\\ny: forged\": unknown key (this mapping takes no keys)");
}

TEST_F(YamlReaderTest, TextThatIsNotUtf8IsRefused) {
  const std::string f = write("latin1.yaml", "name: caf\xe9\n");
  EXPECT_EQ(error_of([&] { load(f); }),
            f + ":1:7: name: expected a value in UTF-8, found \"caf\\xe9\" (not UTF-8 from byte 4 on)");
  const std::string g = write("key.yaml", "ok: 1\nk\xc3: 2\n");
  EXPECT_EQ(error_of([&] { load(g); }), g + ":2:1: expected a key in UTF-8, found \"k\\xc3\" (not UTF-8 from byte 2 on)");
  const std::string h = write("fine.yaml", "name: caf\xc3\xa9\n");
  EXPECT_EQ(root(load(h)).str("name"), "caf\xc3\xa9");
  const std::string path = (dir_ / "d\xff" / "x.yaml").string();
  EXPECT_TRUE(HasParts(error_of([&] { load(path); }), {"expected a config file path in UTF-8"}));
  EXPECT_TRUE(HasParts(error_of([&] { load(h, {"name=\xff"}); }), {"--set \"name=\\xff\": expected an override in UTF-8"}));
}

TEST_F(YamlReaderTest, DigestCoversTheBytesParsed) {
  const std::string f = write("one.yaml", "a: 1\n");
  const Loaded cfg = load(f);
  EXPECT_NE(cfg.digest_material.find(" 5:a: 1\n\n"), std::string::npos);
  EXPECT_EQ(root(cfg).num("a"), 1.0);
}

TEST_F(YamlReaderTest, MissingIncludedFile) {
  const std::string top = write("main.yaml", "include:\n  - gone.yaml\n");
  const std::string gone = (dir_ / "gone.yaml").string();
  EXPECT_EQ(error_of([&] { load(top); }),
            top + ":2:5: include[0]: cannot open \"" + gone + "\": no such file");
}

// ---------------------------------------------------------------------------------------------
// --set overrides

class YamlOverrideTest : public YamlReaderTest {
 protected:
  void SetUp() override {
    YamlReaderTest::SetUp();
    file_ = write("run.yaml",
                  "cables:\n"
                  "  front:\n"
                  "    stiffness_N_m: 4000\n"
                  "gains: [1, 2, 3]\n"
                  "cases:\n"
                  "  - {amplitude_deg: 2}\n"
                  "  - {amplitude_deg: 3}\n");
  }
  std::string file_;
};

TEST_F(YamlOverrideTest, ReplacesAnExistingNumber) {
  const std::string text = "cables.front.stiffness_N_m=5000";
  const Loaded cfg = load(file_, {text});
  Map front = root(cfg).map("cables").map("front");
  EXPECT_EQ(front.num("stiffness_N_m"), 5000.0);
  EXPECT_EQ(to_string(front.mark("stiffness_N_m")), "--set cables.front.stiffness_N_m=5000");
  EXPECT_NE(cfg.digest_material.find("\nset " + std::to_string(text.size()) + ":" + text + "\n"),
            std::string::npos);
}

TEST_F(YamlOverrideTest, IndexesIntoSequencesAndTakesFlowValues) {
  Map r =
      root(load(file_, {"cases[1].amplitude_deg=-1.5", "gains[2]=9", "gains=[4, 5, 6, 7]", "gains[0]=0"}));
  EXPECT_EQ(Map(r.map_list("cases")[1]).num("amplitude_deg"), -1.5);
  EXPECT_EQ(r.num_list("gains", 4, 4), (std::vector<double>{0, 5, 6, 7}));  // applied in order
}

TEST_F(YamlOverrideTest, UnknownParentPathNamesTheOverride) {
  EXPECT_EQ(error_of([&] { load(file_, {"cables.rear.stiffness_N_m=1"}); }),
            "--set cables.rear.stiffness_N_m=1: cables.rear: unknown key path: expected a key of cables (one of: "
            "front), found \"rear\"");
  EXPECT_EQ(error_of([&] { load(file_, {"cases[5].amplitude_deg=1"}); }),
            "--set cases[5].amplitude_deg=1: cases[5]: unknown key path: expected an index below 2 (cases has 2 "
            "elements), found 5");
  EXPECT_EQ(error_of([&] { load(file_, {"gains.k=1"}); }),
            "--set gains.k=1: gains.k: unknown key path: expected gains to be a mapping, found a sequence");
  EXPECT_EQ(error_of([&] { load(file_, {"gains"}); }), "--set gains: expected key.path=value, found no '='");
  EXPECT_TRUE(HasParts(error_of([&] { load(file_, {"cases[x]=1"}); }),
                       {"--set cases[x]=1: expected key.path=value"}));
}

TEST_F(YamlOverrideTest, BadValueNamesTheOverride) {
  Map front = root(load(file_, {"cables.front.stiffness_N_m=abc"})).map("cables").map("front");
  EXPECT_EQ(error_of([&] { front.num("stiffness_N_m", Bounds::positive()); }),
            "--set cables.front.stiffness_N_m=abc: cables.front.stiffness_N_m: "
            "expected a number > 0, found \"abc\"");

  EXPECT_TRUE(HasParts(error_of([&] { load(file_, {"gains=[1, 2"}); }),
                       {"--set gains=[1, 2: gains: YAML syntax error"}));
  EXPECT_EQ(
      error_of([&] { load(file_, {"cables.front=k: 1"}); }),
      "--set cables.front=k: 1: cables.front: expected a scalar or a flow value such as [1, 2] or {a: 1}, "
      "found a block mapping");
}

TEST_F(YamlOverrideTest, NewMisspeltLeafIsReportedAtTheOverride) {
  Map front = root(load(file_, {"cables.front.stifness_N_m=3"})).map("cables").map("front");
  front.num("stiffness_N_m");
  EXPECT_EQ(error_of([&] { front.done(); }),
            "--set cables.front.stifness_N_m=3: cables.front.stifness_N_m: "
            "unknown key (expected one of: stiffness_N_m)");
}

TEST(YamlMarkTest, ToString) {
  EXPECT_EQ(to_string(Mark{"plant.yaml", 3, 7}), "plant.yaml:3:7");
  EXPECT_EQ(to_string(Mark{"--set a.b=1", 0, 0}), "--set a.b=1");
  // A file name that could forge a message line, or is not UTF-8, is quoted with escapes.
  EXPECT_EQ(to_string(Mark{"dir\nwtsim: ok/x.yaml", 2, 1}), "\"dir\\nwtsim: ok/x.yaml\":2:1");
  EXPECT_EQ(to_string(Mark{"caf\xe9/x.yaml", 0, 0}), "\"caf\\xe9/x.yaml\"");
}

}  // namespace
}  // namespace wtsim::yamlcfg
