// CSV text: exact bytes for headers, numbers and quoted cells, and no per-row heap allocation.
#include "sim/io/csv.hpp"

#include <gtest/gtest.h>

#include <charconv>

#include <random>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

#include "sim/io/files.hpp"

// Counts global operator new calls so a test can show a row is formatted without heap allocation.
// (This executable only; every *_test.cpp is its own program.) GCC cannot see that this new and
// delete form a pair over malloc/free and would warn at every inlined delete.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::size_t g_allocations = 0;
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace wtsim::io {
namespace {

TEST(FormatNumber, Cases) {
  EXPECT_EQ(format_number(0.1), "0.1");        // %.9g of 0.1000000000000000055… is 0.100000000 → "0.1"
  EXPECT_EQ(format_number(1e-12), "1e-12");    // exponent −12 < −4 → scientific, trailing zeros cut
  EXPECT_EQ(format_number(-0.0), "0");         // "-0" would differ from "0" between runs' byte hashes
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(123456789012.0), "1.23456789e+11");  // exponent 11 >= 9 digits → scientific
  EXPECT_EQ(format_number(30.0), "30");
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(format_number(123456789.0), "123456789");   // exponent 8 < 9: still fixed
  EXPECT_EQ(format_number(1234567890.0), "1.23456789e+09");
  EXPECT_EQ(format_number(0.0001), "0.0001");   // exponent −4: the last fixed one
  EXPECT_EQ(format_number(0.00001), "1e-05");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.333333333");
  EXPECT_EQ(format_number(0.1 + 0.2), "0.3");   // 0.30000000000000004 rounds at 9 digits
  EXPECT_EQ(format_number(2.0 / 3.0, 3), "0.667");
  EXPECT_EQ(format_number(0.1, 17), "0.10000000000000001");
}

TEST(FormatNumber, SpecialValues) {
  EXPECT_EQ(format_number(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(format_number(std::numeric_limits<double>::denorm_min()), "4.94065646e-324");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::max(), 17), "-1.7976931348623157e+308");
  EXPECT_THROW(format_number(1.0, 0), std::invalid_argument);
  EXPECT_THROW(format_number(1.0, 18), std::invalid_argument);
}

TEST(FormatNumber, MatchesCLibraryPrintf) {
  // The C library's "%.9g" (C locale) as an independent oracle over many magnitudes and signs.
  double v = 1.2345678912345e-30;
  for (int i = 0; i < 400; ++i, v *= -1.4142135623730951 * 1.31) {
    char ref[64];
    std::snprintf(ref, sizeof ref, "%.9g", v);
    EXPECT_EQ(format_number(v), ref) << "v = " << ref;
  }
}

TEST(CsvCell, QuotingRfc4180) {
  std::string out;
  append_csv_cell(out, "plain text");
  EXPECT_EQ(out, "plain text");  // spaces need no quotes
  const std::pair<const char*, const char*> cases[] = {
      {"a,b", "\"a,b\""},
      {"say \"hi\"", "\"say \"\"hi\"\"\""},
      {"two\nlines", "\"two\nlines\""},
      {"cr\r", "\"cr\r\""},
      {"", ""},
  };
  for (const auto& [in, want] : cases) {
    out.clear();
    append_csv_cell(out, in);
    EXPECT_EQ(out, want) << in;
  }
}

TEST(CsvWriter, HeaderAndRowsExactText) {
  std::string out;
  CsvWriter csv(out);
  csv.header({"t_s", "input_deg", "q_deg_s", "note"});
  csv.cell(0.0).cell(0.0).cell(-0.0).cell("trim").end_row();
  csv.cell(0.9).cell(3.0).cell(-1.25e-7).cell("3211, first pulse").end_row();
  csv.cell(std::int64_t{900000}).cell(30.0).cell(std::numeric_limits<double>::quiet_NaN()).cell("").end_row();
  EXPECT_EQ(out,
            "t_s,input_deg,q_deg_s,note\n"
            "0,0,0,trim\n"
            "0.9,3,-1.25e-07,\"3211, first pulse\"\n"
            "900000,30,nan,\n");
  EXPECT_EQ(csv.columns(), 4u);
  EXPECT_EQ(csv.rows_written(), 3u);
}

TEST(CsvWriter, NumericRowsAndHeaderQuoting) {
  std::string out;
  CsvWriter csv(out, 4);
  csv.header(std::vector<std::string>{"a,b", "c"});
  csv.row({1.0 / 3.0, 2e10});
  const std::vector<double> v = {-1.5, 0.000123456};
  csv.row(v);
  EXPECT_EQ(out, "\"a,b\",c\n0.3333,2e+10\n-1.5,0.0001235\n");
}

TEST(CsvWriter, RowsWithoutHeaderTakeTheirWidthFromTheFirst) {
  std::string out;
  CsvWriter csv(out);
  csv.row({1, 2, 3});
  EXPECT_THROW(csv.row({1, 2}), std::logic_error);
  csv.row({4, 5, 6});  // the bad row was dropped, the writer goes on
  EXPECT_EQ(out, "1,2,3\n4,5,6\n");
}

TEST(CsvWriter, MisuseIsALogicError) {
  std::string out;
  CsvWriter csv(out);
  csv.header({"x", "y"});
  EXPECT_THROW(csv.header({"x", "y"}), std::logic_error);
  EXPECT_THROW(csv.row({1.0, 2.0, 3.0}), std::logic_error);
  EXPECT_THROW(csv.end_row(), std::logic_error);  // no cells
  csv.row({1.0, 2.0});
  EXPECT_EQ(out, "x,y\n1,2\n");
  EXPECT_EQ(csv.rows_written(), 1u);
  EXPECT_THROW(CsvWriter(out, 0), std::invalid_argument);
}

TEST(CsvWriter, FortyNumberRowAllocatesNothing) {
  // After the first row has sized the line buffer, formatting and emitting a 40-number row into an
  // already-reserved sink makes no heap allocation.
  std::string out;
  out.reserve(1 << 20);
  CsvWriter csv(out);
  std::vector<double> row(40);
  for (std::size_t i = 0; i < row.size(); ++i) row[i] = -1.0e-3 * std::pow(3.7, static_cast<double>(i));
  csv.row(row);
  const std::size_t before = g_allocations;
  for (int k = 0; k < 100; ++k) {
    row[0] = k;
    csv.row(row);
    csv.cell(1.5).cell("label").cell(std::int64_t{k});
    for (int i = 3; i < 40; ++i) csv.cell(0.25 * i);
    csv.end_row();
  }
  EXPECT_EQ(g_allocations - before, 0u);
  EXPECT_EQ(csv.rows_written(), 201u);
  // Control: the counter does see an ordinary heap allocation.
  const std::string big(1000, 'x');
  EXPECT_GT(g_allocations - before, 0u) << big.size();
}

TEST(CsvWriter, StreamsIntoAnAtomicFile) {
  char tmpl[] = "/tmp/wtsim_csv_test.XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl, path = dir + "/run.csv";
  std::string expected = "i,x_m\n";
  std::string hash;
  {
    AtomicFile f(path);
    CsvWriter csv(f);
    csv.header({"i", "x_m"});
    for (int i = 0; i < 1000; ++i) {
      csv.cell(i).cell(i * 0.5).end_row();
      expected += std::to_string(i) + "," + format_number(i * 0.5) + "\n";
    }
    hash = f.commit();
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream got;
  got << in.rdbuf();
  EXPECT_EQ(got.str(), expected);
  EXPECT_EQ(hash, sha256_hex(expected));
  std::filesystem::remove_all(dir);
}

// format_number's fast path for 9 digits must give exactly what the general algorithm gives
// (std::to_chars, general, precision 9, which is correctly rounded): compared on 2 million values
// log-uniform over 1e-7..1e10 of both signs, plus decades, ties and their neighbours.
TEST(FormatNumber, FastPathEqualsTheCorrectlyRoundedAlgorithm) {
  auto reference = [](double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
    return std::string(buf, r.ptr);
  };
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> expo(-7.0, 10.0);
  std::vector<double> values;
  for (int i = 0; i < 2000000; ++i) {
    const double v = std::pow(10.0, expo(gen));
    values.push_back(i % 2 ? v : -v);
  }
  for (int e = -6; e <= 10; ++e) {
    const double d = std::pow(10.0, e);
    for (double v : {d, std::nextafter(d, 0.0), std::nextafter(d, 1e300), 0.5 * d, 1.0000000005 * d, 9.999999995 * d,
                     9.9999999949999 * d, 1.23456789 * d, 0.123456785 * d})
      values.push_back(v);
  }
  long mismatches = 0;
  for (double v : values) {
    if (v == 0) continue;
    const std::string got = format_number(v), want = reference(v);
    if (got != want && ++mismatches <= 10) ADD_FAILURE() << v << ": " << got << " vs " << want;
  }
  EXPECT_EQ(mismatches, 0);
}


// The reader is the writer's inverse: what CsvWriter writes comes back field for field, with the
// line and the column each error message needs.
TEST(CsvReader, RecordsFieldsLinesAndColumns) {
  std::string text;
  CsvWriter w(text);
  w.header({"case", "v"});
  w.cell("a,b \"c\"").cell(1.5).end_row();
  text += "\r\n";  // a blank CRLF line
  text += "x,\"two\nlines\"\nlast,2";  // no line end at the end
  const auto recs = csv_records(text);
  ASSERT_EQ(recs.size(), 5u);
  EXPECT_EQ(recs[0].text, "case,v");
  EXPECT_EQ(recs[1].fields, (std::vector<std::string>{"a,b \"c\"", "1.5"}));
  EXPECT_EQ(recs[1].text, "\"a,b \"\"c\"\"\",1.5") << "the record as written";
  EXPECT_EQ(recs[1].columns, (std::vector<int>{1, 13})) << "\"a,b \"\"c\"\"\", is 12 characters";
  EXPECT_EQ(recs[2].fields, (std::vector<std::string>{""})) << "a blank line is one empty field";
  EXPECT_EQ(recs[2].line, 3);
  EXPECT_EQ(recs[3].fields[1], "two\nlines");
  EXPECT_EQ(recs[3].line, 4);
  EXPECT_EQ(recs[4].line, 6) << "the quoted line end counts";
  EXPECT_TRUE(csv_records("").empty());
  EXPECT_EQ(csv_records("a\n").size(), 1u) << "no record after the last line end";
}

TEST(CsvReader, NumbersAreWholeFields) {
  EXPECT_EQ(parse_number(" 2.5e-3\t", true), 2.5e-3) << "blanks around are trimmed";
  EXPECT_EQ(parse_number("-0", true), 0.0);
  for (const char* bad : {"", " ", "1x", "0x1A", "1,2", "1 2", "abc", "1e"})
    EXPECT_FALSE(parse_number(bad, false)) << bad;
  EXPECT_FALSE(parse_number(std::string_view("0\0", 2), true)) << "an embedded NUL is not the end";
  EXPECT_FALSE(parse_number("nan", true));
  EXPECT_FALSE(parse_number("-inf", true));
  EXPECT_TRUE(std::isnan(*parse_number("nan", false))) << "what CsvWriter writes for NaN";
  EXPECT_EQ(parse_number("-inf", false), -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace wtsim::io

namespace wtsim::io {
namespace {

/// The CsvError read_csv() throws on `text`, or nullopt.
std::optional<CsvError> refusal(std::string_view text, const CsvLimits& limits = {}) {
  try {
    csv_records(text, limits);
  } catch (const CsvError& e) {
    return e;
  }
  return std::nullopt;
}

TEST(CsvReader, RefusesControlBytesWhereTheyAre) {
  // "a,b\n1,2\0" : the NUL is on line 2, column 4 (after "1,2"); a DEL and a bell likewise.
  // Tab, CR and LF are the only bytes below 0x20 a CSV record may hold.
  const auto nul = refusal(std::string_view("a,b\n1,2\0\n", 9));
  ASSERT_TRUE(nul);
  EXPECT_EQ(nul->line, 2);
  EXPECT_EQ(nul->column, 4);
  EXPECT_NE(std::string(nul->what()).find("0x00"), std::string::npos) << nul->what();
  const auto del = refusal("x\n\"q\x7f\"\n");
  ASSERT_TRUE(del);
  EXPECT_EQ(del->line, 2);
  EXPECT_EQ(del->column, 3);
  EXPECT_TRUE(refusal("a\x07,b\n"));
  EXPECT_FALSE(refusal("a\tb,c\r\n\"x\ny\",z\n")) << "tab, CRLF and a quoted line end are text";
}

TEST(CsvReader, BoundsFieldsAndCellLengthQuotingAnExcerpt) {
  CsvLimits lim;
  lim.max_fields = 3;
  lim.max_field_bytes = 8;
  EXPECT_FALSE(refusal("a,b,c\n", lim));
  const auto wide = refusal("a,b,c,d\n", lim);
  ASSERT_TRUE(wide);
  EXPECT_EQ(wide->column, 6) << "the fourth field's comma";
  EXPECT_FALSE(refusal("12345678\n", lim));
  // A 200 kB cell: refused at its ninth byte, and the message quotes at most an excerpt of it.
  const auto longcell = refusal("x," + std::string(200000, '7') + "\n", lim);
  ASSERT_TRUE(longcell);
  EXPECT_EQ(longcell->column, 3);
  EXPECT_LT(std::string(longcell->what()).size(), 200u) << longcell->what();
}

TEST(CsvReader, AMillionColumnHeaderIsRefusedAtTheLimitNotRead) {
  // Linear: the refusal comes at the limit's comma, so the work is the limit's, not the header's.
  std::string header;
  for (int i = 0; i < 1000000; ++i) header += "c,";
  const auto e = refusal(header + "\n");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->column, 2 * static_cast<long>(CsvLimits{}.max_fields)) << e->what();
}

}  // namespace
}  // namespace wtsim::io
