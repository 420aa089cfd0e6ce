// Overlays (sim/config/yaml_reader.hpp load()): a file that includes another merges its mappings
// into the included ones, appends its top-level cases: list, refuses a value defined in both, and
// changes included values only through overrides:, absolute or relative, applied in file order
// before the --set texts. And the resolved tree, written out, reads back as itself. Expected
// numbers are worked by hand from the values written here; line:col are counted in the text.
#include "sim/config/yaml_reader.hpp"

#include <gtest/gtest.h>

#include "tests/scratch_test.hpp"
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace wtsim::yamlcfg {
namespace {

namespace fs = std::filesystem;

class OverlayTest : public test::ScratchTest {
 protected:
  OverlayTest() : ScratchTest("wtsim_overlay_") {}
  /// base.yaml, which every overlay here includes.
  std::string base() const {
    return write("base.yaml",
                 "aero:\n"
                 "  derivatives: {Cm_q: -8.0, CL_a: 4.0}\n"
                 "  S_m2: 0.5\n"
                 "imus:\n"
                 "  a: {k: 1}\n"
                 "gains: [1, 2]\n"
                 "cases:\n"
                 "  - {id: c1}\n"
                 "  - {id: c2}\n");
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(OverlayTest, MappingsMergeAtAnyDepthAndCasesAppend) {
  base();
  const Loaded l = load(write("study.yaml",
                              "include: base.yaml\n"
                              "imus:\n"
                              "  b: {k: 2}\n"
                              "aero:\n"
                              "  derivatives: {Cn_r: -0.3}\n"
                              "cases:\n"
                              "  - {id: c3}\n"));
  Map r = root(l);
  EXPECT_EQ(r.map("imus").keys(), (std::vector<std::string>{"a", "b"}));  // the included one first
  EXPECT_EQ(r.map("imus").map("b").num("k"), 2);
  Map d = r.map("aero").map("derivatives");
  EXPECT_EQ(d.keys(), (std::vector<std::string>{"Cm_q", "CL_a", "Cn_r"}));
  EXPECT_EQ(d.num("Cm_q"), -8.0);
  EXPECT_EQ(r.map("aero").num("S_m2"), 0.5);
  std::vector<std::string> ids;
  for (Map c : r.map_list("cases")) ids.push_back(c.str("id"));
  EXPECT_EQ(ids, (std::vector<std::string>{"c1", "c2", "c3"}));
  EXPECT_EQ(r.num_list("gains", 2, 2), (std::vector<double>{1, 2}));  // left alone, still there
}

TEST_F(OverlayTest, AValueDefinedInBothFilesIsRefusedAtTheIncludingOne) {
  const std::string b = base();
  // A number inside a merged mapping (line 3, column 17 of the overlay).
  const std::string s1 = write("s1.yaml", "include: base.yaml\naero:\n  derivatives: {Cm_q: -5}\n");
  EXPECT_EQ(error_of([&] { load(s1); }),
            s1 + ":3:17: aero.derivatives.Cm_q: key defined twice: here and at " + b +
                ":2:17, in a file this one includes (change an included value through overrides:, e.g. "
                "overrides: {aero.derivatives.Cm_q: ...})");
  // A sequence other than the top-level cases: does not append.
  const std::string s2 = write("s2.yaml", "include: base.yaml\ngains: [3]\n");
  EXPECT_NE(error_of([&] { load(s2); }).find(s2 + ":2:1: gains: top-level key defined twice: here and at " + b + ":6:1"),
            std::string::npos);
  // A mapping against a scalar.
  const std::string s3 = write("s3.yaml", "include: base.yaml\naero:\n  S_m2: {x: 1}\n");
  EXPECT_NE(error_of([&] { load(s3); }).find(s3 + ":3:3: aero.S_m2: key defined twice"), std::string::npos);
  // A cases: list below the top level is an ordinary sequence.
  write("nested.yaml", "run:\n  cases: [a]\n");
  const std::string s4 = write("s4.yaml", "include: nested.yaml\nrun:\n  cases: [b]\n");
  EXPECT_NE(error_of([&] { load(s4); }).find(":3:3: run.cases: key defined twice"), std::string::npos);
  // Inside one file a key twice stays an error, overlay or not.
  const std::string s5 = write("s5.yaml", "include: base.yaml\nimus:\n  b: {k: 1}\n  b: {k: 2}\n");
  EXPECT_NE(error_of([&] { load(s5); }).find(s5 + ":4:3: "), std::string::npos) << error_of([&] { load(s5); });
}

TEST_F(OverlayTest, OverridesChangeIncludedValuesAbsoluteOrRelative) {
  base();
  const std::string s = write("study.yaml",
                              "include: base.yaml\n"
                              "overrides:\n"
                              "  aero.derivatives.Cm_q: {scale: 0.7}\n"
                              "  aero.derivatives.CL_a: {add: -0.5}\n"
                              "  aero.S_m2: 0.25\n"
                              "  cases[1].id: c9\n");
  const Loaded l = load(s);
  Map r = root(l);
  Map d = r.map("aero").map("derivatives");
  EXPECT_DOUBLE_EQ(d.num("Cm_q"), -5.6);  // -8 x 0.7
  EXPECT_DOUBLE_EQ(d.num("CL_a"), 3.5);   // 4 - 0.5
  EXPECT_EQ(r.map("aero").num("S_m2"), 0.25);
  EXPECT_EQ(r.map_list("cases")[1].str("id"), "c9");
  EXPECT_FALSE(r.has("overrides"));  // taken out: not a key of the configuration
  // Recorded as written, in order, each with its place.
  ASSERT_EQ(l.overrides.size(), 4u);
  EXPECT_EQ(l.overrides[0].key, "aero.derivatives.Cm_q");
  EXPECT_EQ(l.overrides[0].value, "{scale: 0.7}");
  EXPECT_EQ(l.overrides[0].place, s + ":3:3");
  EXPECT_EQ(l.overrides[3].key, "cases[1].id");
  EXPECT_EQ(l.overrides[3].value, "c9");
}

// The included file's overrides apply before the including file's, and --set after both: with
// x = 2, x2 then +1 gives 5 (the other order would give 6), and --set {scale: 10} then 50.
TEST_F(OverlayTest, OverridesApplyInFileOrderThenTheSets) {
  write("inner.yaml", "x: 2.0\noverrides: {x: {scale: 2}}\n");
  const std::string s = write("outer.yaml", "include: inner.yaml\noverrides: {x: {add: 1}}\n");
  EXPECT_EQ(root(load(s)).num("x"), 5.0);
  const Loaded l = load(s, {"x={scale: 10}"});
  EXPECT_EQ(root(l).num("x"), 50.0);
  ASSERT_EQ(l.overrides.size(), 2u);
  EXPECT_EQ(l.overrides[0].value, "{scale: 2}");
  EXPECT_EQ(l.overrides[1].value, "{add: 1}");
  EXPECT_EQ(l.sets, (std::vector<std::string>{"x={scale: 10}"}));
}

TEST_F(OverlayTest, OverrideErrors) {
  base();
  const std::string s1 = write("s1.yaml", "include: base.yaml\noverrides:\n  aero.derivatives.Cx: 1\n");
  EXPECT_NE(error_of([&] { load(s1); }).find(s1 + ":3:3: aero.derivatives.Cx: unknown key path"), std::string::npos)
      << error_of([&] { load(s1); });
  const std::string s2 = write("s2.yaml", "include: base.yaml\noverrides:\n  cases[0].id: {scale: 2}\n");
  EXPECT_NE(error_of([&] { load(s2); })
                .find(s2 + ":3:3: cases[0].id: expected a number to scale ({scale: k} multiplies it), found \"c1\""),
            std::string::npos)
      << error_of([&] { load(s2); });
  // -8 x 1e308 is not a double.
  const std::string s3 = write("s3.yaml", "include: base.yaml\noverrides:\n  aero.derivatives.Cm_q: {scale: 1e308}\n");
  EXPECT_NE(error_of([&] { load(s3); }).find("aero.derivatives.Cm_q: expected a finite result of the relative change"),
            std::string::npos)
      << error_of([&] { load(s3); });
  const std::string s4 = write("s4.yaml", "include: base.yaml\noverrides: [aero.S_m2]\n");
  EXPECT_NE(error_of([&] { load(s4); }).find("overrides: expected a mapping of key paths to values"), std::string::npos)
      << error_of([&] { load(s4); });
}

// The resolved tree as YAML reads back as the same tree: numbers and words as written, strings
// that YAML would read as something else quoted, sequences of mappings in block style.
TEST_F(OverlayTest, TheResolvedTreeReadsBackAsItself) {
  const std::string s = write("t.yaml",
                              "a: {n: -2.5e-05, w: \"yes\", t: \"a: b\", h: \"#x\", e: \"\", q: \"1.0\"}\n"
                              "b: [1, [2, 3], {c: [{d: 4}]}]\n"
                              "c:\n  - {id: \"19-03\", v: true}\n  - {id: x, l: [a, \"b c\"]}\n"
                              "d: {}\n");
  const std::string once = emit_yaml(*load(s).root);
  const std::string again = emit_yaml(*load(write("u.yaml", once)).root);
  EXPECT_EQ(once, again);
  Map r = root(load(write("v.yaml", once)));
  EXPECT_EQ(r.map("a").str("w"), "yes");
  EXPECT_EQ(r.map("a").str("t"), "a: b");
  EXPECT_EQ(r.map("a").str("q"), "1.0");
  EXPECT_EQ(r.map("a").num("n"), -2.5e-05);
  EXPECT_EQ(r.map_list("c")[0].str("id"), "19-03");
}

}  // namespace
}  // namespace wtsim::yamlcfg
