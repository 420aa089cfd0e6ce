#pragma once
// The one place the simulator starts worker threads: the batch, the trade sweep and the
// identification hand their independent items (runs, sweep points, sensor variants) to
// parallel_for(). Each item writes only its own slot, and the caller joins the slots in index
// order afterwards, which is why the output does not depend on --jobs.
#include <cstddef>
#include <functional>

namespace wtsim::sim {

/// Runs body(i) once for every i in [0, count) on min(jobs, count) threads, the calling thread
/// being one of them (jobs < 1 counts as 1; count 0 runs nothing). Items are handed out in index
/// order as threads come free, so with jobs > 1 they finish in any order.
/// An exception thrown by body(i) is kept and the other items still run; once every thread has
/// joined, the exception of the lowest failing index is rethrown, the same one for any jobs.
void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& body);

/// The threads the machine offers (std::thread::hardware_concurrency()), at least 1: the jobs
/// for "as many as there are cores".
int hardware_jobs();

}  // namespace wtsim::sim
