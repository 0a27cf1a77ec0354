#include "twip/sweep/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <sstream>
#include <stdexcept>
#include <thread>

#include "twip/io/output.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/batch.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip::sweep {

namespace {

std::string CsvField(std::string_view s) {
  std::string clean;
  clean.reserve(s.size());
  for (char c : s) clean += (c == '\n' || c == '\r') ? ' ' : c;
  if (clean.find_first_of(",\"") == std::string::npos) return clean;
  std::string out = "\"";
  for (char c : clean) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string ReadText(const std::filesystem::path& path, bool* ok) {
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  if (!f || std::filesystem::is_directory(path, ec)) {
    *ok = false;
    return std::filesystem::is_directory(path, ec) ? "is a directory" : std::strerror(errno);
  }
  std::ostringstream text;
  text << f.rdbuf();
  *ok = true;
  return text.str();
}

}  // namespace

std::string_view OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kOk: return "ok";
    case Outcome::kFell: return "fell";
    case Outcome::kError: return "error";
  }
  return "error";
}

std::vector<std::pair<Metric, double>> ClosedLoopMetrics(const sim::ClosedLoopSummary& s, bool voltage) {
  std::vector<std::pair<Metric, double>> m = {
      {{"peak_pitch", "rad"}, s.peak_pitch},
      {{"peak_torque", "N m"}, s.peak_torque},
      {{"saturation_time", "s"}, s.saturation_time},
      {{"energy_drawn", "J"}, s.energy_drawn},
  };
  if (voltage) {
    m.push_back({{"peak_voltage", "V"}, s.peak_voltage});
    m.push_back({{"peak_current", "A"}, s.peak_current});
  }
  for (const sim::TrackingMetric& t : s.tracking) {
    m.push_back({{t.name + "_rms", t.unit}, t.rms});
    m.push_back({{t.name + "_peak", t.unit}, t.peak});
    m.push_back({{t.name + "_final", t.unit}, t.final});
    m.push_back({{t.name + "_settling_time", "s"}, t.settling_time});
    m.push_back({{t.name + "_overshoot", "%"}, t.overshoot});
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
// Records as bytes

namespace {
template <class T>
void Put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void PutString(std::string& out, const std::string& s) {
  Put(out, static_cast<std::uint64_t>(s.size()));
  out += s;
}
struct Reader {
  std::string_view in;
  template <class T>
  T Get() {
    if (in.size() < sizeof(T)) throw std::runtime_error("truncated run record");
    T v;
    std::memcpy(&v, in.data(), sizeof v);
    in.remove_prefix(sizeof v);
    return v;
  }
  std::string GetString() {
    const auto n = Get<std::uint64_t>();
    if (in.size() < n) throw std::runtime_error("truncated run record");
    std::string s(in.substr(0, n));
    in.remove_prefix(n);
    return s;
  }
};
}  // namespace

std::string Serialize(const RunRecord& r) {
  std::string out;
  Put(out, r.index);
  Put(out, static_cast<std::int32_t>(r.outcome));
  Put(out, r.fall_time);
  Put(out, static_cast<std::uint64_t>(r.metrics.size()));
  for (const auto& m : r.metrics) {
    Put(out, static_cast<std::uint8_t>(m.has_value()));
    Put(out, m.value_or(0.0));
  }
  Put(out, static_cast<std::uint8_t>(r.in_lanes));
  Put(out, r.steps);
  PutString(out, r.message);
  PutString(out, r.row);
  return out;
}

RunRecord Deserialize(std::string_view bytes) {
  Reader rd{bytes};
  RunRecord r;
  r.index = rd.Get<std::int64_t>();
  r.outcome = static_cast<Outcome>(rd.Get<std::int32_t>());
  r.fall_time = rd.Get<double>();
  const auto n = rd.Get<std::uint64_t>();
  r.metrics.resize(n);
  for (auto& m : r.metrics) {
    const bool has = rd.Get<std::uint8_t>() != 0;
    const double v = rd.Get<double>();
    if (has) m = v;
  }
  r.in_lanes = rd.Get<std::uint8_t>() != 0;
  r.steps = rd.Get<std::int64_t>();
  r.message = rd.GetString();
  r.row = rd.GetString();
  return r;
}

// ---------------------------------------------------------------------------------------------
// The plan

SweepPlan::SweepPlan(SweepSpec spec) : spec_(std::move(spec)), runs_(spec_.runs) {
  const std::string file = spec_.file.string();
  bool ok = false;
  base_text_ = ReadText(spec_.scenario, &ok);
  if (!ok) {
    throw scenario::ScenarioError(file, spec_.scenario_line, "sweep.scenario",
                        "cannot read the scenario file " + spec_.scenario.string() + ": " + base_text_);
  }
  // The base scenario must be valid as it stands (its own errors name its file and line).
  // Its fixed overrides ([sweep] set) too: errors name the sweep file's line of `set`.
  scenario::Scenario probe;
  try {
    probe = scenario::Parse(base_text_, spec_.scenario.string(), spec_.set, spec_.scenario.parent_path());
  } catch (const scenario::ScenarioError& e) {
    if (e.file != "--set") throw;
    throw scenario::ScenarioError(file, spec_.set_line, "sweep.set", e.what());
  }
  if (!probe.run.loop) {
    throw scenario::ScenarioError(file, spec_.scenario_line, "sweep.scenario",
                        spec_.scenario.string() + " has no [controller]: a sweep runs closed-loop scenarios");
  }
  voltage_ = sim::DrivingQuantity(probe.run) == InputQuantity::kVoltage;
  template_.emplace(base_text_, spec_.scenario.string(), spec_.set, spec_.scenario.parent_path());
  // The metric columns: those of a probe run of one output step.
  probe.run.solver.duration = probe.run.solver.output_step;
  const sim::SimulationResult r = scenario::Simulate(probe);
  if (!r.closed_loop) throw std::logic_error("closed-loop run without a closed-loop summary");
  std::vector<Metric> all;
  for (auto& [m, v] : ClosedLoopMetrics(*r.closed_loop, voltage_)) all.push_back(m);
  if (spec_.metrics.empty()) {
    metrics_ = all;
  } else {
    for (const std::string& name : spec_.metrics) {
      const auto it = std::find_if(all.begin(), all.end(), [&](const Metric& m) { return m.name == name; });
      if (it == all.end()) {
        std::string list;
        for (const Metric& m : all) list += (list.empty() ? "" : ", ") + m.name;
        throw scenario::ScenarioError(file, spec_.metrics_line, "sweep.metrics.include",
                            "unknown metric '" + name + "' (available for this scenario: " + list + ")");
      }
      if (std::any_of(metrics_.begin(), metrics_.end(), [&](const Metric& m) { return m.name == name; }))
        throw scenario::ScenarioError(file, spec_.metrics_line, "sweep.metrics.include", "metric '" + name + "' is listed twice");
      metrics_.push_back(*it);
    }
  }
}

void SweepPlan::SetRuns(std::int64_t n) {
  if (n < 1) throw std::invalid_argument("--runs must be >= 1");
  if (spec_.mode == Mode::kGrid && n > spec_.runs) {
    throw std::invalid_argument("--runs " + std::to_string(n) + ": the grid has only " +
                                std::to_string(spec_.runs) + " points");
  }
  runs_ = n;
}

std::string SweepPlan::CsvHeader() const {
  std::string h = "index";
  // Appended piece by piece: "," + a temporary std::string triggers GCC 12's -Wrestrict false
  // positive inside libstdc++ at -O3.
  for (const Parameter& p : spec_.parameters) h.append(",").append(CsvField(p.key));
  h += ",outcome,fall_time[s]";
  for (const Metric& m : metrics_) h.append(",").append(m.name).append("[").append(m.unit).append("]");
  return h + ",message\n";
}

std::vector<std::string> SweepPlan::ParameterOverrides(const std::vector<Value>& values) const {
  std::vector<std::string> o;
  for (std::size_t j = 0; j < values.size(); ++j) o.push_back(spec_.parameters[j].key + "=" + TomlText(values[j]));
  return o;
}

std::vector<std::string> SweepPlan::Overrides(std::int64_t index) const {
  std::vector<std::string> o = spec_.set;
  for (std::string& v : ParameterOverrides(SampleRun(spec_, index))) o.push_back(std::move(v));
  return o;
}

// Run i's sampled values and scenario, or why it has none.
struct SweepPlan::Prepared {
  std::int64_t index = 0;
  std::vector<Value> values;
  std::optional<scenario::Scenario> sc;
  std::string error;
};

SweepPlan::Prepared SweepPlan::Prepare(std::int64_t index) const {
  Prepared p;
  p.index = index;
  try {
    p.values = SampleRun(spec_, index);
    // The scenario text was parsed once, with the [sweep] set overrides (template_).
    p.sc = template_->With(ParameterOverrides(p.values));
  } catch (const std::exception& e) {
    p.sc.reset();
    p.error = e.what();
  }
  return p;
}

RunRecord SweepPlan::MakeRecord(const Prepared& p, const sim::SimulationResult* res, std::string error) const {
  RunRecord r;
  r.index = p.index;
  if (res) r.steps = res->stats.steps_accepted;
  if (!res) {
    r.outcome = Outcome::kError;
    r.message = std::move(error);
  } else if (!res->ok()) {
    r.outcome = Outcome::kError;
    r.message = "the simulation failed: " + res->message;
  } else if (!res->closed_loop) {
    r.outcome = Outcome::kError;
    r.message = "the run has no closed loop (a parameter removed the controller?)";
  } else {
    const sim::ClosedLoopSummary& cl = *res->closed_loop;
    r.outcome = cl.fell ? Outcome::kFell : Outcome::kOk;
    r.fall_time = cl.fall_time;
    const auto got = ClosedLoopMetrics(cl, voltage_);
    r.metrics.resize(metrics_.size());
    for (std::size_t k = 0; k < metrics_.size(); ++k) {
      for (const auto& [m, v] : got) {
        if (m.name == metrics_[k].name) {
          r.metrics[k] = v;
          break;
        }
      }
    }
  }
  if (r.outcome == Outcome::kError) r.metrics.assign(metrics_.size(), std::nullopt);

  std::string row = std::to_string(p.index);
  for (std::size_t j = 0; j < spec_.parameters.size(); ++j) {
    row += ',';
    if (j < p.values.size()) row += CsvText(p.values[j]);
  }
  row += ',';
  row += OutcomeName(r.outcome);
  row += ',';
  if (r.outcome == Outcome::kFell) row += Shortest(r.fall_time);
  for (const auto& m : r.metrics) {
    row += ',';
    if (m) row += Shortest(*m);
  }
  row += ',';
  row += CsvField(r.message);
  row += '\n';
  r.row = std::move(row);
  return r;
}

RunRecord SweepPlan::RunOnItsOwn(const Prepared& p) const {
  if (!p.sc) return MakeRecord(p, nullptr, p.error);
  try {
    const sim::SimulationResult res = scenario::Simulate(*p.sc);
    return MakeRecord(p, &res, "");
  } catch (const std::exception& e) {
    return MakeRecord(p, nullptr, e.what());
  }
}

RunRecord SweepPlan::Run(std::int64_t index) const { return RunOnItsOwn(Prepare(index)); }

std::int64_t SweepPlan::groups() const { return (runs_ + kGroupSize - 1) / kGroupSize; }

std::vector<RunRecord> SweepPlan::RunGroup(std::int64_t group) const {
  const std::int64_t first = group * kGroupSize;
  const std::int64_t count = std::min<std::int64_t>(kGroupSize, runs_ - first);
  std::vector<Prepared> prepared;
  for (std::int64_t i = first; i < first + count; ++i) prepared.push_back(Prepare(i));
  std::vector<const sim::RunSpec*> runs;
  for (const Prepared& p : prepared) runs.push_back(lanes_ && p.sc ? &p.sc->run : nullptr);
  const std::vector<std::optional<sim::SimulationResult>> res = sim::SimulateGroupInLanes(runs);
  std::vector<std::optional<RunRecord>> records(prepared.size());
  for (std::size_t k = 0; k < prepared.size(); ++k) {
    if (!res[k]) continue;
    records[k] = MakeRecord(prepared[k], &*res[k], "");
    records[k]->in_lanes = true;
  }
  std::vector<RunRecord> out;
  for (std::size_t k = 0; k < prepared.size(); ++k)
    out.push_back(records[k] ? std::move(*records[k]) : RunOnItsOwn(prepared[k]));
  return out;
}

// ---------------------------------------------------------------------------------------------
// The writer

SweepWriter::SweepWriter(const SweepPlan& plan, std::filesystem::path dir)
    : plan_(plan), dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create " + dir_.string() + ": " + ec.message());
  WriteFileAtomically(dir_ / "sweep.toml", plan_.spec().text);
  WriteFileAtomically(dir_ / "scenario.toml", plan_.base_text());
  const std::filesystem::path partial = dir_ / "runs.csv.partial";
  csv_ = std::fopen(partial.c_str(), "wb");
  if (!csv_) throw std::runtime_error("cannot write " + partial.string() + ": " + std::strerror(errno));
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
    case Outcome::kOk: ++ok_; break;
    case Outcome::kFell: ++fell_; fall_times_.push_back(r.fall_time); break;
    case Outcome::kError:
      ++error_;
      if (first_errors_.size() < 20) first_errors_.emplace_back(r.index, r.message);
      break;
  }
  for (std::size_t k = 0; k < r.metrics.size() && k < values_.size(); ++k) {
    if (!r.metrics[k]) continue;
    if (std::isnan(*r.metrics[k])) ++nan_counts_[k];
    else values_[k].push_back(*r.metrics[k]);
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
  for (auto it = pending_.begin(); it != pending_.end() && it->first == next_; it = pending_.erase(it)) {
    Write(it->second);
    ++next_;
  }
  std::fflush(csv_);
  written_.store(next_);
}

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * f;
}

namespace {
nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json Stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  nlohmann::json j;
  j["n"] = v.size();
  double sum = 0;
  for (double x : v) sum += x;
  j["mean"] = v.empty() ? nlohmann::json(nullptr) : Num(sum / static_cast<double>(v.size()));
  j["min"] = v.empty() ? nlohmann::json(nullptr) : Num(v.front());
  j["max"] = v.empty() ? nlohmann::json(nullptr) : Num(v.back());
  for (const auto& [name, q] : {std::pair{"q05", 0.05}, {"q25", 0.25}, {"q50", 0.5}, {"q75", 0.75}, {"q95", 0.95}})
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
    if (!flushed || !closed) throw std::runtime_error("cannot write " + (dir_ / "runs.csv.partial").string());
    std::error_code ec;
    std::filesystem::rename(dir_ / "runs.csv.partial", dir_ / "runs.csv", ec);
    if (ec) throw std::runtime_error("cannot rename " + (dir_ / "runs.csv.partial").string() + ": " + ec.message());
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
  j["runs"] = {{"planned", plan_.runs()}, {"finished", finished}, {"ok", ok_}, {"fell", fell_}, {"error", error_}};
  j["success_rate"] = finished > 0 ? nlohmann::json(static_cast<double>(ok_) / static_cast<double>(finished))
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
  j["metrics_note"] = "statistics over the ok and fell runs; nan counts runs whose value is NaN (e.g. never settled)";
  nlohmann::json errors = nlohmann::json::array();
  for (const auto& [i, msg] : first_errors_) errors.push_back({{"index", i}, {"message", msg}});
  j["first_errors"] = errors;
  j["wall_time"] = info.wall_time;
  j["runs_per_second"] = info.wall_time > 0 ? nlohmann::json(static_cast<double>(finished) / info.wall_time)
                                            : nlohmann::json(nullptr);
  j["parallelism"] = info.parallelism;
  j["workers"] = info.workers;
  j["integrator_steps"] = steps_;
  j["steps_per_second"] = info.wall_time > 0 ? nlohmann::json(static_cast<double>(steps_) / info.wall_time)
                                             : nlohmann::json(nullptr);
  j["lanes"] = {{"runs", in_lanes_},
                {"width", sim::kLaneCount},
                {"isa", plan_.lanes() ? std::string(sim::LaneIsaName(sim::ActiveLaneIsa())) : std::string("off")},
                {"note", "runs simulated in the SIMD lanes of a batch (same results as on their own)"}};
  WriteFileAtomically(dir_ / "summary.json", j.dump(2) + "\n");
  return j;
}

// ---------------------------------------------------------------------------------------------
// Running on threads

void KeepFreedMemory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // blocks up to 256 MB from the heap, not mmap
  mallopt(M_TRIM_THRESHOLD, 1 << 30);    // and the heap's free top kept up to 1 GB
#endif
}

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

nlohmann::json RunSweep(const SweepPlan& plan, const std::filesystem::path& dir, const SweepRunOptions& options) {
  SweepWriter writer(plan, dir);
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const int threads = ThreadCount(options.threads);
  std::function<void()> tick;
  if (options.progress) tick = [&] { options.progress(writer.written(), plan.runs(), elapsed()); };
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
