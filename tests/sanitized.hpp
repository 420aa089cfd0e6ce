#pragma once
// Whether this test executable is a sanitizer build (WTSIM_SANITIZE: tools/test's asan stage, ASan
// and UBSan at -O1). There the arithmetic runs 15 to 22 times slower than in the release build
// (measured 2026-12-25 on Identify.FilterErrorIsOutputErrorInStillAir, one process alone: 6.3 s
// release, 98 s ASan, 136 s ASan + UBSan). A test whose worth is in many runs (seeds, cases,
// kills) flies fewer of them in that build, and asserts there what holds for any number:
// the sanitizers look for memory and undefined-behaviour errors on the code path, which a few runs
// take as well as many; the release stage asserts the statistic in full.
namespace wtsim::test {
#ifdef WTSIM_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
}  // namespace wtsim::test
