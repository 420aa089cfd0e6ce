#include "sim/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace wtsim::sim {
namespace {

/// What a Progress printed, through a temporary file.
struct Captured {
  std::FILE* f = std::tmpfile();
  ~Captured() { std::fclose(f); }
  std::string text() {
    std::fflush(f);
    std::rewind(f);
    std::string s;
    for (int c; (c = std::fgetc(f)) != EOF;) s += static_cast<char>(c);
    return s;
  }
};

TEST(Progress, QuietForTwoSecondsThenALineEveryFiveWithTheTimeLeft) {
  Captured out;
  double now = 100;
  {
    Progress p(ProgressStyle::lines, "wtsim run", 10, "runs", out.f, [&] { return now; });
    now = 101;
    p.advance();  // 1 s: too early
    EXPECT_EQ(out.text(), "");
    now = 104;
    p.advance();  // 4 s, 2 done: 2 s per run, 8 left → 16 s
    now = 105;
    p.advance();  // 5 s: 1 s after the last line, none
    now = 110;
    p.advance(2);  // 10 s, 5 done: 2 s per run, 5 left → 10 s
    now = 111;
  }  // finish: the count and the time taken
  EXPECT_EQ(out.text(),
            "wtsim run: 2/10 runs, 16 s left\n"
            "wtsim run: 5/10 runs, 10 s left\n"
            "wtsim run: 5/10 runs in 11 s\n");
}

TEST(Progress, AShortCommandPrintsNothingAndNoneStyleNever) {
  Captured a, b;
  double now = 0;
  {
    Progress p(ProgressStyle::bar, "x", 3, "runs", a.f, [&] { return now; });
    for (int i = 0; i < 3; ++i) p.advance();
    now = 1.5;
  }
  EXPECT_EQ(a.text(), "");
  {
    Progress p(ProgressStyle::none, "x", 3, "runs", b.f, [&] { return now; });
    now = 100;
    p.advance();
  }
  EXPECT_EQ(b.text(), "");
}

TEST(Progress, TheBarIsRedrawnInPlaceAndTheLastOneStays) {
  Captured out;
  double now = 0;
  {
    Progress p(ProgressStyle::bar, "wtsim sweep", 4, "runs", out.f, [&] { return now; });
    now = 3;
    p.advance(2);  // half: 12 of 24 marks, 3 s left
    now = 6;
    p.advance(2);
  }
  EXPECT_EQ(out.text(),
            "\r\033[Kwtsim sweep [############............] 2/4 runs, 3 s left"
            "\r\033[Kwtsim sweep [########################] 4/4 runs, 0 s left"
            "\r\033[Kwtsim sweep [########################] 4/4 runs in 6 s\n");
}

TEST(FormatDuration, SecondsMinutesHours) {
  EXPECT_EQ(format_duration(12.4), "12 s");
  EXPECT_EQ(format_duration(65), "1:05");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(-3), "0 s");
}

}  // namespace
}  // namespace wtsim::sim
