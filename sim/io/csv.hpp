#pragma once
// CSV output, byte-for-byte reproducible: numbers through std::to_chars (locale-independent,
// thread-safe, same text as printf "%.*g" in the C locale), "," between cells, "\n" after each
// line, no padding. Two runs of one case, alone or in a batch on any number of threads, write the
// same bytes and hence the same SHA-256.
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

namespace wtsim::io {

class AtomicFile;

/// Upper bound of the characters format_number_to() writes ("-1.2345678901234567e-308" is 24).
inline constexpr std::size_t kMaxNumberChars = 32;

/// Writes `v` as "%.*g" with `significant` digits (1..17) into first[0, kMaxNumberChars) and returns
/// the end; allocates nothing. −0 becomes "0", NaN "nan", ±infinity "inf"/"-inf".
/// Throws std::invalid_argument for `significant` outside 1..17.
char* format_number_to(char* first, double v, int significant = 9);

/// format_number_to() as a string: 0.1 → "0.1", 30.0 → "30", 1e-12 → "1e-12",
/// 123456789012 → "1.23456789e+11".
std::string format_number(double v, int significant = 9);

/// Appends `cell` to `out`, quoted RFC 4180 style (inner quotes doubled) when it contains a comma,
/// a double quote, CR or LF.
void append_csv_cell(std::string& out, std::string_view cell);

/// Writes a header line once, then rows of numbers and text cells, to an AtomicFile or a string.
/// Each line is assembled in a reused buffer and handed to the sink whole, so after the first row
/// a row of 40 numbers costs no heap allocation. Every row must have as many cells as the header
/// (or, without a header, as the first row); a mismatch is a programming error (std::logic_error).
///
///   CsvWriter csv(file);
///   csv.header({"t_s", "q_deg_s", "case"});
///   csv.cell(0.005).cell(-1.25).cell("19-03").end_row();   // "0.005,-1.25,19-03\n"
class CsvWriter {
 public:
  explicit CsvWriter(AtomicFile& sink, int significant = 9);
  explicit CsvWriter(std::string& sink, int significant = 9);

  /// The header line; only before the first row, and only once.
  void header(const std::vector<std::string>& names);
  void header(std::initializer_list<std::string_view> names);

  CsvWriter& cell(double v);
  CsvWriter& cell(std::string_view text);
  CsvWriter& cell(const char* text) { return cell(std::string_view(text)); }
  /// Integers exactly (tick counts, flags, indices), never through double.
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  CsvWriter& cell(T v) {
    separator();
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    line_.append(buf, static_cast<std::size_t>(r.ptr - buf));
    return *this;
  }
  /// Ends the current line and passes it to the sink.
  void end_row();

  /// A whole row of numbers.
  void row(const double* values, std::size_t count);
  void row(const std::vector<double>& values) { row(values.data(), values.size()); }
  void row(std::initializer_list<double> values) { row(values.begin(), values.size()); }

  std::size_t columns() const { return columns_; }       ///< 0 until the header or first row
  std::size_t rows_written() const { return rows_; }     ///< data rows, header excluded

 private:
  void separator() {
    if (cells_ > 0) line_.push_back(',');
    ++cells_;
  }
  void emit();  // line_ + '\n' to the sink

  AtomicFile* file_ = nullptr;
  std::string* text_ = nullptr;
  int significant_;
  std::string line_;
  std::size_t cells_ = 0;    // cells in the line being built
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
  bool header_done_ = false;
};

/// Splits CSV text into records, each without its line end; a line end inside a quoted field
/// belongs to the field (RFC 4180). The reading side of CsvWriter, for merging summaries.
std::vector<std::string> csv_records(std::string_view text);

/// The fields of one record, unquoted ("a ""b""" -> a "b").
std::vector<std::string> csv_fields(std::string_view record);

}  // namespace wtsim::io
