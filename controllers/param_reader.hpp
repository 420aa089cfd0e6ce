#pragma once
// The config keys of one control law or test input, read by the law's or the signal's own code
// (so that a new one is a file of its own, not an edit of the loader). The config loader
// implements this over its strict YAML reader: every call reads one key, checks it, and on a bad
// value throws the loader's error with file:line:column and the key path. controllers/ never
// include sim/, hence this interface rather than the YAML reader itself.
//
// Keys carry their units in their names, as written in the YAML (…_deg, …_s); converting to SI
// is the caller's job.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "models/common/ticks.hpp"

namespace wtsim::controllers {

/// Accepted range of a number (the loader's own bounds, restated here for the same reason as the
/// interface). Every range also demands a finite value.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;  ///< lo itself is excluded
  bool hi_open = true;  ///< hi itself is excluded

  static Range any() { return {}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
};

/// A duration read in seconds, with its exact tick count.
struct Duration {
  double s = 0;  ///< [s] as written
  Tick ticks = 0;  ///< [tick]
};

/// A table of numbers from a CSV file (a recorded command): the loader reads it with the
/// program's one CSV reader and checks its syntax; what the numbers may be is the caller's to say.
struct NumericTable {
  std::string file;                  ///< the path as opened, for messages
  std::vector<std::string> names;    ///< the header line's fields, blanks trimmed
  std::vector<int> name_columns;     ///< [1-based] where each name starts on the header line
  long header_line = 1;
  struct Row {
    long line = 0;                   ///< [1-based]
    std::vector<double> values;      ///< one per name; nan and inf are passed on
    std::vector<int> columns;        ///< [1-based] where each field starts
  };
  std::vector<Row> rows;             ///< the data rows in file order, blank lines left out
};

class ParamReader {
 public:
  virtual ~ParamReader() = default;
  /// A plain decimal number within `r`.
  virtual double num(const std::string& key, const Range& r = Range::any()) = 0;
  /// A plain decimal integer in [lo, hi].
  virtual std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) = 0;
  /// A duration in seconds that is a whole number of clock ticks and at least min_ticks long
  /// (min_ticks >= 1: also > 0; min_ticks = 0: >= 0).
  virtual Duration duration(const std::string& key, Tick min_ticks) = 0;
  /// A string out of `allowed` (no default: the key must be there).
  virtual std::string choice(const std::string& key, const std::vector<std::string>& allowed) = 0;
  /// A sequence of min_len..max_len numbers, each within `r`.
  virtual std::vector<double> num_list(const std::string& key, std::size_t min_len, std::size_t max_len,
                                       const Range& r) = 0;
  /// A sequence of min_len..max_len distinct strings, each out of `allowed`.
  virtual std::vector<std::string> choice_list(const std::string& key, const std::vector<std::string>& allowed,
                                               std::size_t min_len, std::size_t max_len) = 0;
  /// The CSV file the string `key` names: a path relative to the directory of the config file that
  /// holds the key (of the working directory for a --set), or absolute. Refused with the loader's
  /// error: a missing or unreadable file, not a regular file, more than max_bytes, a control
  /// byte, an empty field in the header, a data row whose field count differs from the header's
  /// or whose field is not a decimal number (nan and inf pass).
  virtual NumericTable csv_table(const std::string& key, std::size_t max_bytes) = 0;
  /// The run's tick clock (for a signal that places its own times on it).
  virtual const TickClock& clock() const = 0;
  /// [rad] the deflection limit of surface i (0 δe, 1 δa, 2 δr) of the loaded actuators.
  virtual double surface_limit_rad(int surface) const = 0;
  /// Throws the loader's error at a place in a file a csv_table() read:
  /// "<file>:<line>:<column>: <what>".
  [[noreturn]] virtual void fail_at(const std::string& file, long line, long column, const std::string& what) = 0;
  /// A nested mapping; call its done() after its last key.
  virtual std::unique_ptr<ParamReader> map(const std::string& key) = 0;
  /// Throws the loader's "<place>: <path.key>: expected <expected>, found <found>".
  [[noreturn]] virtual void fail(const std::string& key, const std::string& expected,
                                 const std::string& found) = 0;
  /// Rejects every key of this mapping that nobody read (a misspelt key is an error). The loader
  /// calls it for the mapping it hands over; a reader calls it for the nested ones it opens.
  virtual void done() = 0;
};

}  // namespace wtsim::controllers
