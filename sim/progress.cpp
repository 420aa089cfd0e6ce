#include "sim/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace wtsim::sim {

ProgressStyle progress_style(bool quiet) {
  if (quiet) return ProgressStyle::none;
  return isatty(STDERR_FILENO) ? ProgressStyle::bar : ProgressStyle::lines;
}

std::string format_duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char b[32];
  if (s < 60) std::snprintf(b, sizeof b, "%ld s", s);
  else if (s < 3600) std::snprintf(b, sizeof b, "%ld:%02ld", s / 60, s % 60);
  else std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return b;
}

namespace {
double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Progress::Progress(ProgressStyle style, std::string what, std::size_t total, std::string unit, std::FILE* to,
                   Clock now)
    : style_(style),
      what_(std::move(what)),
      unit_(std::move(unit)),
      total_(total),
      to_(to ? to : stderr),
      now_(now ? std::move(now) : Clock(steady_s)),
      start_s_(now_()) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t n) {
  if (style_ == ProgressStyle::none) return;
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  const double t = now_() - start_s_;
  if (t < kQuietFor_s || finished_) return;
  const double every = style_ == ProgressStyle::bar ? kBarEvery_s : kLineEvery_s;
  if (last_shown_s_ >= 0 && t - last_shown_s_ < every) return;
  show(t, false);
}

void Progress::finish() {
  if (style_ == ProgressStyle::none) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (last_shown_s_ < 0) return;  // quiet until the end: a short command prints nothing
  show(now_() - start_s_, true);
}

void Progress::show(double t, bool final) {
  last_shown_s_ = t;
  const std::string count = std::to_string(done_) + (total_ ? "/" + std::to_string(total_) : "") + " " + unit_;
  std::string tail;
  if (final) tail = " in " + format_duration(t);
  else if (total_ && done_ > 0 && done_ <= total_) tail = ", " + format_duration(t / done_ * (total_ - done_)) + " left";
  if (style_ == ProgressStyle::bar) {
    constexpr int kWidth = 24;
    const int fill = total_ ? static_cast<int>(kWidth * std::min<std::size_t>(done_, total_) / total_) : 0;
    std::string bar(fill, '#');
    bar.resize(kWidth, '.');
    // \r and erase to the end of the line: the bar is redrawn in place; the last one stays.
    std::fprintf(to_, "\r\033[K%s [%s] %s%s%s", what_.c_str(), bar.c_str(), count.c_str(), tail.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(to_, "%s: %s%s\n", what_.c_str(), count.c_str(), tail.c_str());
  }
  std::fflush(to_);
}

}  // namespace wtsim::sim
