#include "twip/sweep/sweep.hpp"

#include <algorithm>
#include <chrono>

#include "parallel.hpp"

namespace twip::sweep {

nlohmann::json RunSweep(const SweepPlan& plan, const std::filesystem::path& dir,
                        const SweepRunOptions& options) {
  SweepWriter writer(plan, dir);
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const int threads = ThreadCount(options.threads);
  std::function<void()> tick;
  if (options.progress) {
    tick = [&] { options.progress(writer.written(), plan.runs(), elapsed()); };
  }
  ParallelFor(
      plan.groups(), threads,
      [&](std::int64_t g) {
        for (RunRecord& r : plan.RunGroup(g)) writer.Add(std::move(r));
      },
      options.stop, tick);
  if (options.progress) options.progress(writer.written(), plan.runs(), elapsed());
  RunInfo info;
  info.interrupted = writer.written() < plan.runs();
  info.wall_time = elapsed();
  info.parallelism = "threads";
  info.workers = static_cast<int>(std::min<std::int64_t>(threads, plan.groups()));
  return writer.Finish(info);
}

}  // namespace twip::sweep
