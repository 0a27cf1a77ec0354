// Internal to src/sweep: the thread pool that runs a sweep's groups and a region of attraction's
// cells on every core.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

namespace twip::sweep {

/// Resolves a thread count: 0 means std::thread::hardware_concurrency() (at least 1).
int ThreadCount(int requested);

/// Calls fn(i) for i = 0..n-1 on `threads` threads (0: hardware_concurrency), indices handed out
/// in increasing order; stops handing out new indices once *stop is true (runs in flight finish).
/// `tick` (optional) is called about every `tick_interval` s on the calling thread while it waits.
/// Returns how many indices were handed out (all of them finished). The first exception thrown
/// by fn stops the hand-out and is rethrown here once every thread has finished.
std::int64_t ParallelFor(std::int64_t n, int threads, const std::function<void(std::int64_t)>& fn,
                         const std::atomic<bool>* stop = nullptr,
                         const std::function<void()>& tick = {}, double tick_interval = 0.5);

}  // namespace twip::sweep
