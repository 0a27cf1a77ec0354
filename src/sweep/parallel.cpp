#include "parallel.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace twip::sweep {

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc > 0 ? static_cast<int>(hc) : 1;
}

std::int64_t ParallelFor(std::int64_t n, int threads, const std::function<void(std::int64_t)>& fn,
                         const std::atomic<bool>* stop, const std::function<void()>& tick,
                         double tick_interval) {
  if (n <= 0) return 0;
  const int k = static_cast<int>(std::min<std::int64_t>(ThreadCount(threads), n));
  std::atomic<std::int64_t> next{0}, started{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mu;
  std::condition_variable cv;
  int alive = k;
  const auto work = [&] {
    while (!(stop && stop->load()) && !failed.load()) {
      const std::int64_t i = next.fetch_add(1);
      if (i >= n) break;
      started.fetch_add(1);
      try {
        fn(i);
      } catch (...) {
        std::lock_guard lock(mu);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
    std::lock_guard lock(mu);
    --alive;
    cv.notify_all();
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(k));
  for (int t = 0; t < k; ++t) pool.emplace_back(work);
  {
    std::unique_lock lock(mu);
    const auto interval = std::chrono::duration<double>(tick_interval);
    while (alive > 0) {
      cv.wait_for(lock, interval, [&] { return alive == 0; });
      if (tick && alive > 0) {
        lock.unlock();
        tick();
        lock.lock();
      }
    }
  }
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return started.load();
}

}  // namespace twip::sweep
