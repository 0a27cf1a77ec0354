#include "twip/sweep/writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "twip/io/output.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sweep/statistics.hpp"

namespace twip::sweep {

SweepWriter::SweepWriter(const SweepPlan& plan, std::filesystem::path dir)
    : plan_(plan), dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create " + dir_.string() + ": " + ec.message());
  io::WriteFileAtomically(dir_ / "sweep.toml", plan_.spec().text);
  io::WriteFileAtomically(dir_ / "scenario.toml", plan_.base_text());
  const std::filesystem::path partial = dir_ / "runs.csv.partial";
  csv_ = std::fopen(partial.c_str(), "wb");
  if (!csv_)
    throw std::runtime_error("cannot write " + partial.string() + ": " + std::strerror(errno));
  const std::string header = plan_.CsvHeader();
  std::fwrite(header.data(), 1, header.size(), csv_);
  std::fflush(csv_);
  values_.resize(plan_.metrics().size());
  nan_counts_.assign(plan_.metrics().size(), 0);
}

SweepWriter::~SweepWriter() {
  if (csv_) std::fclose(csv_);
}

void SweepWriter::Write(const RunRecord& r) {
  std::fwrite(r.row.data(), 1, r.row.size(), csv_);
  in_lanes_ += r.in_lanes;
  steps_ += r.steps;
  switch (r.outcome) {
    case Outcome::kOk:
      ++ok_;
      break;
    case Outcome::kFell:
      ++fell_;
      fall_times_.push_back(r.fall_time);
      break;
    case Outcome::kError:
      ++error_;
      if (first_errors_.size() < 20) first_errors_.emplace_back(r.index, r.message);
      break;
  }
  for (std::size_t k = 0; k < r.metrics.size() && k < values_.size(); ++k) {
    if (!r.metrics[k]) continue;
    if (std::isnan(*r.metrics[k]))
      ++nan_counts_[k];
    else
      values_[k].push_back(*r.metrics[k]);
  }
}

void SweepWriter::Add(RunRecord r) {
  std::lock_guard lock(mu_);
  if (!csv_) return;
  if (r.index != next_) {
    pending_.emplace(r.index, std::move(r));
    return;
  }
  Write(r);
  ++next_;
  for (auto it = pending_.begin(); it != pending_.end() && it->first == next_;
       it = pending_.erase(it)) {
    Write(it->second);
    ++next_;
  }
  std::fflush(csv_);
  written_.store(next_);
}

namespace {
nlohmann::json Num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json Stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  nlohmann::json j;
  j["n"] = v.size();
  double sum = 0;
  for (double x : v) sum += x;
  j["mean"] = v.empty() ? nlohmann::json(nullptr) : Num(sum / static_cast<double>(v.size()));
  j["min"] = v.empty() ? nlohmann::json(nullptr) : Num(v.front());
  j["max"] = v.empty() ? nlohmann::json(nullptr) : Num(v.back());
  for (const auto& [name, q] :
       {std::pair{"q05", 0.05}, {"q25", 0.25}, {"q50", 0.5}, {"q75", 0.75}, {"q95", 0.95}})
    j[name] = Num(Quantile(v, q));
  return j;
}
}  // namespace

nlohmann::json SweepWriter::Finish(const RunInfo& info) {
  std::lock_guard lock(mu_);
  if (csv_) {
    // Rows after the first missing index are dropped, so the file is a prefix in index order.
    pending_.clear();
    const bool flushed = std::fflush(csv_) == 0;
    const bool closed = std::fclose(csv_) == 0;
    csv_ = nullptr;
    if (!flushed || !closed)
      throw std::runtime_error("cannot write " + (dir_ / "runs.csv.partial").string());
    std::error_code ec;
    std::filesystem::rename(dir_ / "runs.csv.partial", dir_ / "runs.csv", ec);
    if (ec)
      throw std::runtime_error("cannot rename " + (dir_ / "runs.csv.partial").string() + ": " +
                               ec.message());
  }
  const SweepSpec& spec = plan_.spec();
  nlohmann::json j;
  j["sweep"] = spec.file.string();
  j["scenario"] = spec.scenario.string();
  j["mode"] = spec.mode == Mode::kGrid ? "grid" : "monte_carlo";
  if (spec.mode == Mode::kMonteCarlo) j["seed"] = spec.seed;
  nlohmann::json params = nlohmann::json::array();
  for (const Parameter& p : spec.parameters) params.push_back(p.key);
  j["parameters"] = params;
  j["interrupted"] = info.interrupted;
  const std::int64_t finished = next_;
  j["runs"] = {{"planned", plan_.runs()},
               {"finished", finished},
               {"ok", ok_},
               {"fell", fell_},
               {"error", error_}};
  j["success_rate"] = finished > 0
                          ? nlohmann::json(static_cast<double>(ok_) / static_cast<double>(finished))
                          : nlohmann::json(nullptr);
  j["fall_time"] = Stats(fall_times_);
  j["fall_time"]["unit"] = "s";
  nlohmann::json metrics = nlohmann::json::object();
  for (std::size_t k = 0; k < plan_.metrics().size(); ++k) {
    nlohmann::json m = Stats(values_[k]);
    m["unit"] = plan_.metrics()[k].unit;
    m["nan"] = nan_counts_[k];
    metrics[plan_.metrics()[k].name] = m;
  }
  j["metrics"] = metrics;
  j["metrics_note"] =
      "statistics over the ok and fell runs; nan counts runs whose value is NaN "
      "(e.g. never settled)";
  nlohmann::json errors = nlohmann::json::array();
  for (const auto& [i, msg] : first_errors_) errors.push_back({{"index", i}, {"message", msg}});
  j["first_errors"] = errors;
  j["wall_time"] = info.wall_time;
  j["runs_per_second"] = info.wall_time > 0
                             ? nlohmann::json(static_cast<double>(finished) / info.wall_time)
                             : nlohmann::json(nullptr);
  j["parallelism"] = info.parallelism;
  j["workers"] = info.workers;
  j["integrator_steps"] = steps_;
  j["steps_per_second"] = info.wall_time > 0
                              ? nlohmann::json(static_cast<double>(steps_) / info.wall_time)
                              : nlohmann::json(nullptr);
  const std::string isa =
      plan_.lanes() ? std::string(sim::LaneIsaName(sim::ActiveLaneIsa())) : std::string("off");
  j["lanes"] = {
      {"runs", in_lanes_},
      {"width", sim::kLaneCount},
      {"isa", isa},
      {"note", "runs simulated in the SIMD lanes of a batch (same results as on their own)"}};
  io::WriteFileAtomically(dir_ / "summary.json", j.dump(2) + "\n");
  return j;
}

}  // namespace twip::sweep
