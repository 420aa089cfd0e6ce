// parallel_for: every item exactly once, results by slot independent of the thread count, the
// failure reported being the lowest failing index whatever the thread count.
#include "sim/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace wtsim::sim {
namespace {

TEST(ParallelFor, RunsEveryItemOnceForAnyJobs) {
  for (int jobs : {-3, 0, 1, 2, 3, 8, 64}) {
    for (std::size_t count : {0u, 1u, 2u, 7u, 100u}) {
      std::vector<std::atomic<int>> hits(count);
      parallel_for(count, jobs, [&](std::size_t i) { ++hits[i]; });
      for (std::size_t i = 0; i < count; ++i) EXPECT_EQ(hits[i].load(), 1) << "item " << i << ", jobs " << jobs;
    }
  }
}

TEST(ParallelFor, SlotResultsDoNotDependOnJobs) {
  // Each item writes i² to its slot: the vector is 0, 1, 4, ... for any thread count.
  for (int jobs : {1, 2, 5}) {
    std::vector<long> out(50, -1);
    parallel_for(out.size(), jobs, [&](std::size_t i) { out[i] = static_cast<long>(i * i); });
    for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i], static_cast<long>(i * i)) << "slot " << i;
  }
}

TEST(ParallelFor, UsesAtMostJobsThreadsAndTheCaller) {
  std::mutex m;
  std::set<std::thread::id> ids;
  parallel_for(40, 3, [&](std::size_t) {
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_LE(ids.size(), 3u);
  std::set<std::thread::id> one;
  parallel_for(10, 1, [&](std::size_t) { one.insert(std::this_thread::get_id()); });
  EXPECT_EQ(one, std::set<std::thread::id>{std::this_thread::get_id()}) << "jobs 1 runs on the caller";
}

TEST(ParallelFor, RethrowsTheLowestFailingIndexAfterRunningTheRest) {
  // Items 7, 3 and 12 fail; whichever thread meets which first, item 3's exception comes out,
  // and the other 17 items still ran.
  for (int jobs : {1, 2, 4}) {
    std::atomic<int> ran{0};
    std::string what;
    try {
      parallel_for(20, jobs, [&](std::size_t i) {
        if (i == 7 || i == 3 || i == 12) throw std::runtime_error("item " + std::to_string(i));
        ++ran;
      });
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    EXPECT_EQ(what, "item 3") << "jobs " << jobs;
    EXPECT_EQ(ran.load(), 17) << "jobs " << jobs;
  }
}

TEST(HardwareJobs, IsAtLeastOne) { EXPECT_GE(hardware_jobs(), 1); }

}  // namespace
}  // namespace wtsim::sim
