#pragma once
// Progress on stderr for a command that takes a while: nothing for the first 2 s (a short command
// stays quiet), then on a terminal a bar redrawn in place with the count and the time left, and
// otherwise (a log, a pipe) a line every 5 s. It never goes to stdout or into an output file, and
// reads the wall clock only for what it prints: the outputs do not depend on it.
//
// Time left is the elapsed time per unit done times the units left: a plain rate estimate, good
// for a batch of similar runs, rough for units of unequal size.
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>

namespace wtsim::sim {

enum class ProgressStyle { none, bar, lines };

/// none with --quiet, a bar when stderr is a terminal, lines otherwise.
ProgressStyle progress_style(bool quiet);

class Progress {
 public:
  using Clock = std::function<double()>;  ///< seconds, monotonic
  /// `what`: the prefix ("wtsim run"); `unit`: what is counted ("runs"). `to` and `now` are for
  /// tests (default stderr and the steady clock).
  Progress(ProgressStyle style, std::string what, std::size_t total, std::string unit, std::FILE* to = nullptr,
           Clock now = {});
  ~Progress();  ///< finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// `n` more units done. Thread-safe.
  void advance(std::size_t n = 1);
  /// The last line (the count and the time taken), once, if anything was shown.
  void finish();

  static constexpr double kQuietFor_s = 2.0;   ///< nothing shown before
  static constexpr double kLineEvery_s = 5.0;  ///< lines style: one line per
  static constexpr double kBarEvery_s = 0.1;   ///< bar style: redrawn at most every

 private:
  void show(double t, bool final);

  const ProgressStyle style_;
  const std::string what_, unit_;
  const std::size_t total_;
  std::FILE* const to_;
  const Clock now_;
  const double start_s_;
  std::mutex mutex_;
  std::size_t done_ = 0;
  double last_shown_s_ = -1;  ///< < 0: nothing shown yet
  bool finished_ = false;
};

/// "1:05" for 65 s, "12 s" under a minute, "1:02:03" past an hour.
std::string format_duration(double seconds);

}  // namespace wtsim::sim
