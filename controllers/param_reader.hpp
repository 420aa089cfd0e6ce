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
