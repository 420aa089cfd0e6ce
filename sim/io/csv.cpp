#include "sim/io/csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "sim/io/files.hpp"
#include "sim/io/text.hpp"

namespace wtsim::io {

namespace {

char* put(char* first, const char* text) {
  const std::size_t n = std::strlen(text);
  std::memcpy(first, text, n);
  return first + n;
}

constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12};
// Decade bounds 10^e for e = −4..9 (the inexact negative powers only guess the decade; the
// scaled mantissa's range check below corrects a guess off by one).
constexpr double kDecade[] = {1e-4, 1e-3, 1e-2, 1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};

// "00".."99": two digits per table look-up instead of one division each.
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// The fast path of %.9g for the fixed-notation range (decimal exponent −4..8), which nearly every
// number of a time history is in: the value scaled by an exact power of ten to a 9-digit integer,
// rounded, its digits written with the point placed and trailing zeros cut, as %g does. The
// scaling rounds once, so a value whose 10th digit is within 1e-6 of a tie could round the other
// way than the exact decimal expansion: those, and every other case, return nullptr for
// std::to_chars to do. The two agree byte for byte (tests/sim/io/csv_test.cpp compares them).
char* format9_fixed(char* first, double v) {
  const double a = std::fabs(v);
  if (!(a >= 1e-4 && a < 999999999.5)) return nullptr;
  // The decade from the binary exponent: floor(e2 log10 2) is the decimal exponent or one below
  // it (1233/4096 is log10 2 to 4e-5, exact enough for |e2| < 40); the mantissa check corrects it.
  // A linear search over the decades cost 4 instructions a decade, about 20 a number.
  std::uint64_t bits;
  std::memcpy(&bits, &a, sizeof bits);
  const int e2 = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  int e = (e2 * 1233) >> 12;  // arithmetic shift: floor for negative e2 too
  e = e < -4 ? -4 : e > 8 ? 8 : e;
  // Then one compare with the next decade, without a branch: a correction taken for half the
  // numbers was a mispredicted branch for half the numbers.
  e += static_cast<int>(e < 8 && a >= kDecade[e + 5]);
  double scaled = a * kPow10[8 - e];          // exact power; one rounding
  if (scaled < 1e8) { if (--e < -4) return nullptr; scaled = a * kPow10[8 - e]; }
  else if (scaled >= 1e9) { if (++e > 8) return nullptr; scaled = a * kPow10[8 - e]; }
  if (!(scaled >= 1e8 && scaled < 1e9)) return nullptr;
  const std::uint32_t fl = static_cast<std::uint32_t>(scaled);  // floor: scaled is positive
  const double frac = scaled - static_cast<double>(fl);
  if (std::fabs(frac - 0.5) < 1e-6) return nullptr;  // near a tie: let the exact algorithm decide
  std::uint32_t m = fl + (frac > 0.5 ? 1 : 0);
  if (m == 1000000000u) {  // rounded up to the next decade
    m = 100000000u;
    if (++e > 8) return nullptr;
  }
  // Nine digits: the leading one, then the other eight at once in the eight bytes of a word (SWAR:
  // each split, 4+4 digits, 2+2, 1+1, is one multiply for every lane at a time), first digit in the
  // lowest byte. A loop over digit pairs was a chain of dependent divisions.
  char digits[24];  // 9 digits, then scratch that the fixed-size copies may read
  digits[0] = static_cast<char>('0' + m / 100000000u);
  const std::uint64_t r = m % 100000000u;
  const std::uint64_t x = (r / 10000) | ((r % 10000) << 32);                 // 2 lanes of 4 digits
  const std::uint64_t q2 = ((x * 5243) >> 19) & 0x0000007F0000007Full;         // lane / 100 (exact below 43699)
  const std::uint64_t y = q2 | ((x - 100 * q2) << 16);                         // 4 lanes of 2 digits
  const std::uint64_t q1 = ((y * 103) >> 10) & 0x000F000F000F000Full;          // lane / 10 (exact below 179)
  const std::uint64_t z = q1 | ((y - 10 * q1) << 8);                           // 8 lanes of 1 digit
  const std::uint64_t ascii = z + 0x3030303030303030ull;
  std::memcpy(digits + 1, &ascii, 8);
  // Last significant digit after trailing zeros are cut: the zero bytes at the top of z.
  const int last = z == 0 ? 0 : 8 - __builtin_clzll(z) / 8;
  // Copies of a fixed 9 or 8 bytes, which compile to two moves, and the end pointer set to what
  // counts: a variable-length memcpy was a library call per part. The widest write, sign + 9
  // digits + point + 8 digits, is 19 bytes of the caller's kMaxNumberChars.
  char* p = first;
  *p = '-';
  p += v < 0;  // no branch on the sign, which changes from number to number
  if (e >= 0) {
    std::memcpy(p, digits, 9);
    p += e + 1;
    if (last > e) {
      *p++ = '.';
      std::memcpy(p, digits + e + 1, 8);
      p += last - e;
    }
  } else {
    std::memcpy(p, "0.000", 5);  // "0." and up to three zeros, -e - 1 of which count
    p += 2 + (-e - 1);
    std::memcpy(p, digits, 9);
    p += last + 1;
  }
  return p;
}

}  // namespace

char* format_number_to(char* first, double v, int significant) {
  if (significant < 1 || significant > 17) {
    throw std::invalid_argument("format_number: significant digits must be 1..17 (got " +
                                std::to_string(significant) + ")");
  }
  // Fixed spellings for the special values: printf would give "-nan" for some NaN payloads and
  // "-0" for negative zero, and neither says anything a reader of the CSV needs.
  if (std::isnan(v)) return put(first, "nan");
  if (std::isinf(v)) return put(first, v > 0 ? "inf" : "-inf");
  if (v == 0.0) return put(first, "0");
  if (significant == 9) {
    if (char* fast = format9_fixed(first, v)) return fast;
  }
  const auto r = std::to_chars(first, first + kMaxNumberChars, v, std::chars_format::general, significant);
  return r.ptr;  // cannot fail: 17 digits, sign, point and a 3-digit exponent fit in 32 chars
}

std::string format_number(double v, int significant) {
  char buf[kMaxNumberChars];
  const char* end = format_number_to(buf, v, significant);
  return std::string(buf, static_cast<std::size_t>(end - buf));
}

void append_csv_cell(std::string& out, std::string_view cell) {
  if (cell.find_first_of(",\"\r\n") == std::string_view::npos) {
    out.append(cell.data(), cell.size());
    return;
  }
  out.push_back('"');
  for (char c : cell) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

CsvWriter::CsvWriter(AtomicFile& sink, int significant) : file_(&sink), significant_(significant) {
  format_number(0.0, significant);  // validates `significant` up front
  line_.reserve(4096);
}

CsvWriter::CsvWriter(std::string& sink, int significant) : text_(&sink), significant_(significant) {
  format_number(0.0, significant);
  line_.reserve(4096);
}

void CsvWriter::header(const std::vector<std::string>& names) {
  if (header_done_ || rows_ > 0 || cells_ > 0) {
    throw std::logic_error("CsvWriter: header must come once, before any row");
  }
  for (const auto& n : names) cell(std::string_view(n));
  emit();
  header_done_ = true;
}

void CsvWriter::header(std::initializer_list<std::string_view> names) {
  if (header_done_ || rows_ > 0 || cells_ > 0) {
    throw std::logic_error("CsvWriter: header must come once, before any row");
  }
  for (auto n : names) cell(n);
  emit();
  header_done_ = true;
}

CsvWriter& CsvWriter::cell(double v) {
  separator();
  char buf[kMaxNumberChars];
  const char* end = format_number_to(buf, v, significant_);
  line_.append(buf, static_cast<std::size_t>(end - buf));
  return *this;
}

CsvWriter& CsvWriter::cell(std::string_view text) {
  separator();
  append_csv_cell(line_, text);
  return *this;
}

void CsvWriter::end_row() {
  emit();
  ++rows_;
}

void CsvWriter::row(const double* values, std::size_t count) {
  if (cells_ > 0 || count == 0) {  // after cell() calls (or an empty row: emit() says why not)
    for (std::size_t i = 0; i < count; ++i) cell(values[i]);
    end_row();
    return;
  }
  // A whole row of numbers, formatted straight into a buffer kept from row to row (sized once,
  // never filled): an append per cell cost 35 instructions a number.
  const std::size_t need = count * (kMaxNumberChars + 1);
  if (row_buf_.size() < need) row_buf_.resize(need);
  char* const begin = row_buf_.data();
  char* p = begin;
  for (std::size_t i = 0; i < count; ++i) {
    p = format_number_to(p, values[i], significant_);
    *p++ = ',';
  }
  p[-1] = '\n';
  if (columns_ == 0) columns_ = count;
  else if (count != columns_)
    throw std::logic_error("CsvWriter: row " + std::to_string(rows_ + 1) + " has " + std::to_string(count) +
                           " cells, the table has " + std::to_string(columns_));
  const std::string_view line(begin, static_cast<std::size_t>(p - begin));
  if (file_) file_->write(line);
  else text_->append(line);
  ++rows_;
}

void CsvWriter::emit() {
  if (cells_ == 0) throw std::logic_error("CsvWriter: a line needs at least one cell");
  if (columns_ == 0) {
    columns_ = cells_;
  } else if (cells_ != columns_) {
    const std::size_t got = cells_;
    line_.clear();  // drop the bad line so the writer stays consistent
    cells_ = 0;
    throw std::logic_error("CsvWriter: row " + std::to_string(rows_ + 1) + " has " + std::to_string(got) +
                           " cells, the table has " + std::to_string(columns_));
  }
  line_.push_back('\n');
  if (file_) {
    file_->write(line_);
  } else {
    text_->append(line_);
  }
  line_.clear();  // keeps its capacity: no allocation for the next row
  cells_ = 0;
}

CsvError::CsvError(long l, long c, const std::string& what)
    : std::runtime_error(std::to_string(l) + ":" + std::to_string(c) + ": " + what), line(l), column(c) {}

void read_csv(std::string_view text, const std::function<void(const CsvRecord&)>& on_record, const CsvLimits& limits) {
  CsvRecord rec;
  long line = 1;  // the line the next character is on
  long column = 1;  // and its column
  std::size_t i = 0;
  while (i < text.size()) {
    rec.line = line;
    rec.text.clear();
    rec.fields.assign(1, std::string());
    rec.columns.assign(1, 1);
    bool quoted = false, ended = false;
    for (; i < text.size(); ++i, ++column) {
      const char ch = text[i];
      if (!quoted && (ch == '\n' || ch == '\r')) {
        if (ch == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        ++i;
        ++line;
        column = 1;
        ended = true;
        break;
      }
      const auto u = static_cast<unsigned char>(ch);
      if ((u < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') || u == 0x7F) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned>(u));
        throw CsvError(line, column, std::string("expected text without control characters, found the byte ") + hex);
      }
      if (ch == '\n' || (ch == '\r' && !(i + 1 < text.size() && text[i + 1] == '\n'))) {  // inside quotes
        ++line;
        column = 0;
      }
      rec.text += ch;
      if (quoted) {
        if (ch == '"' && i + 1 < text.size() && text[i + 1] == '"') {
          rec.fields.back() += '"';
          rec.text += '"';
          ++i;
          ++column;
        } else if (ch == '"') {
          quoted = false;
        } else {
          rec.fields.back() += ch;
        }
      } else if (ch == '"') {
        quoted = true;
      } else if (ch == ',') {
        if (rec.fields.size() >= limits.max_fields)
          throw CsvError(rec.line, column, "expected at most " + std::to_string(limits.max_fields) + " " +
                                               limits.fields_are + " in a record, found more");
        rec.fields.emplace_back();
        rec.columns.push_back(static_cast<int>(rec.text.size()) + 1);
      } else {
        rec.fields.back() += ch;
      }
      if (rec.fields.back().size() > limits.max_field_bytes)
        throw CsvError(rec.line, rec.columns.back(), "expected a cell of at most " +
                                                         std::to_string(limits.max_field_bytes) + " bytes, found " +
                                                         quote(rec.fields.back()) + " and more");
    }
    if (!ended && rec.text.empty()) break;
    on_record(rec);
  }
}

std::vector<CsvRecord> csv_records(std::string_view text, const CsvLimits& limits) {
  std::vector<CsvRecord> out;
  read_csv(text, [&](const CsvRecord& r) { out.push_back(r); }, limits);
  return out;
}

std::string_view trim_blanks(std::string_view s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string_view::npos ? std::string_view() : s.substr(a, b - a + 1);
}

std::optional<double> parse_number(std::string_view field, bool finite_only) {
  const std::string t(trim_blanks(field));  // strtod needs the terminating NUL
  char* end = nullptr;
  const double x = std::strtod(t.c_str(), &end);
  // end must reach the string's end, not an embedded NUL (where strtod also stops).
  if (t.empty() || end != t.data() + t.size() || t.find_first_of("xXpP") != std::string::npos) return std::nullopt;
  if (finite_only && !std::isfinite(x)) return std::nullopt;
  return x;
}

}  // namespace wtsim::io
