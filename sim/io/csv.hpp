#pragma once
// CSV output, byte-for-byte reproducible: numbers through std::to_chars (locale-independent,
// thread-safe, same text as printf "%.*g" in the C locale), "," between cells, "\n" after each
// line, no padding. Two runs of one case, alone or in a batch on any number of threads, write the
// same bytes and hence the same SHA-256.
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <stdexcept>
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
  std::vector<char> row_buf_;  // row(): a whole row of numbers
  std::size_t cells_ = 0;    // cells in the line being built
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
  bool header_done_ = false;
};

// ---------------------------------------------------------------------------------------------
// Reading: the one CSV reader of the program (rate-table data, run time histories, shard
// summaries). RFC 4180 records: a quoted field may hold commas, doubled quotes and line ends;
// a record ends at LF, CRLF or a lone CR outside quotes. Callers keep their own error messages and
// get what those need: the line number and each field's column.

/// One record, reused by read_csv() from one record to the next.
struct CsvRecord {
  long line = 0;                    ///< [1-based] the line the record starts on
  std::string text;                 ///< as written, without its line end
  std::vector<std::string> fields;  ///< unquoted ("a ""b""" -> a "b"); one empty field for a blank record
  std::vector<int> columns;         ///< [1-based] the character where each field starts in `text`
};

/// What read_csv() accepts of one record. Past a bound it stops with CsvError: a wrong file (a
/// log, a binary, a generated header of a million columns) is refused in time linear in its size
/// instead of being read into memory.
struct CsvLimits {
  std::size_t max_fields = 4096;         ///< fields in one record
  std::size_t max_field_bytes = 4096;    ///< bytes in one field (a number is at most 32)
  const char* fields_are = "columns";    ///< what the fields are, for the message
};

/// A record read_csv() refuses: a control byte (any below 0x20 but tab, CR and LF, or DEL; NUL
/// among them), too many fields, or too long a field. what() says what was expected and found,
/// quoting at most an excerpt; the caller prefixes its file name to "line:column: ".
class CsvError : public std::runtime_error {
 public:
  CsvError(long line, long column, const std::string& what);
  long line, column;  ///< [1-based] where
};

/// Calls `on_record` for every record of `text` in order, blank ones included; a last line without
/// a line end counts only when it is not empty. `on_record` may throw to stop.
void read_csv(std::string_view text, const std::function<void(const CsvRecord&)>& on_record,
              const CsvLimits& limits = {});

/// Every record of `text`, as read_csv() gives them.
std::vector<CsvRecord> csv_records(std::string_view text, const CsvLimits& limits = {});

/// `s` without spaces and tabs at either end.
std::string_view trim_blanks(std::string_view s);

/// A field as a number, strictly: the whole field but blanks around it must be a decimal number
/// (strtod's syntax without hexadecimal); `finite_only` also refuses nan and inf, which CsvWriter
/// writes for non-finite values. Empty when it is not one.
std::optional<double> parse_number(std::string_view field, bool finite_only);

}  // namespace wtsim::io
