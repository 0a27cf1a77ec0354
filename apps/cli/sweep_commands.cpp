#include "cli/sweep_commands.hpp"

#include <unistd.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/keep_freed_memory.hpp"
#include "cli/validators.hpp"
#include "twip/io/output.hpp"
#include "twip/report/roa_page.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sweep/roa.hpp"
#include "twip/sweep/sweep.hpp"

namespace twip::cli {

struct SweepCommands {
  CLI::App* sweep = nullptr;
  CLI::App* roa = nullptr;
  // sweep
  std::string sweep_file, sweep_out;
  int threads = 0;
  long long runs = 0;
  bool quiet = false;
  bool no_lanes = false;
  // roa
  std::string roa_scenario, roa_out;
  std::vector<std::string> roa_sets, roa_uncertainty;
  sweep::RoaOptions roa_opt;
};

namespace {

constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};  // the signal that set g_stop
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

extern "C" void OnStopSignal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

// SIGINT (Ctrl-C), SIGTERM (kill, timeout, batch schedulers) and SIGHUP (a closed terminal) set
// g_stop while it is installed, so that long work ends cleanly with its finished rows; a second
// signal gets the default action (SA_RESETHAND).
class StopSignalGuard {
 public:
  static constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
  StopSignalGuard() {
    g_stop.store(false);
    g_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &sa, &old_[k]);
  }
  ~StopSignalGuard() {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &old_[k], nullptr);
  }

 private:
  struct sigaction old_[3]{};
};

// The exit code of work stopped by a signal: 128 + its number, as the shell reports a process
// the signal ended (130 for Ctrl-C).
int InterruptedExitCode() {
  const int sig = g_signal.load();
  return 128 + (sig != 0 ? sig : SIGINT);
}

std::string Duration(double s) {
  char buf[32];
  if (!(s >= 0) || s > 1e7) return "?";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, t / 60 % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

void Progress(std::int64_t done, std::int64_t total, double elapsed) {
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
  const double left = rate > 0 ? static_cast<double>(total - done) / rate : -1;
  std::fprintf(stderr, "\r%lld/%lld runs  %.1f runs/s  %s left   ", static_cast<long long>(done),
               static_cast<long long>(total), rate, Duration(left).c_str());
  std::fflush(stderr);
}

int RunSweepCommand(const SweepCommands& c) {
  KeepFreedMemory();
  sweep::SweepSpec spec = sweep::LoadSweep(c.sweep_file);
  sweep::SweepPlan plan(std::move(spec));
  if (c.runs != 0) plan.SetRuns(c.runs);
  plan.SetLanes(!c.no_lanes);
  const std::filesystem::path dir =
      c.sweep_out.empty()
          ? std::filesystem::path("results") / std::filesystem::path(c.sweep_file).stem()
          : std::filesystem::path(c.sweep_out);
  const bool tty = !c.quiet && isatty(STDERR_FILENO);
  StopSignalGuard guard;
  sweep::SweepRunOptions opt;
  opt.threads = c.threads;
  opt.stop = &g_stop;
  if (tty) opt.progress = Progress;
  const nlohmann::json s = sweep::RunSweep(plan, dir, opt);
  if (tty) std::fputs("\n", stderr);
  const bool interrupted = s["interrupted"].get<bool>();
  const auto& runs = s["runs"];
  if (!c.quiet) {
    std::printf(
        "%s: %lld of %lld runs (ok %lld, fell %lld, error %lld) in %.3f s, "
        "%.1f runs/s on %d threads%s\n",
        c.sweep_file.c_str(), runs["finished"].get<long long>(), runs["planned"].get<long long>(),
        runs["ok"].get<long long>(), runs["fell"].get<long long>(), runs["error"].get<long long>(),
        s["wall_time"].get<double>(),
        s["runs_per_second"].is_null() ? 0.0 : s["runs_per_second"].get<double>(),
        s["workers"].get<int>(), interrupted ? ", interrupted" : "");
    if (runs["error"].get<long long>() > 0 && !s["first_errors"].empty()) {
      std::printf("  first error (run %lld): %s\n", s["first_errors"][0]["index"].get<long long>(),
                  s["first_errors"][0]["message"].get<std::string>().c_str());
    }
    std::printf("  written to %s/\n", dir.string().c_str());
  }
  return interrupted ? InterruptedExitCode() : 0;
}

int RunRoaCommand(const SweepCommands& c) {
  KeepFreedMemory();
  sweep::RoaOptions o = c.roa_opt;
  for (const std::string& u : c.roa_uncertainty) {
    const auto eq = u.find('=');
    double v = 0;
    const std::string val = eq == std::string::npos ? "" : u.substr(eq + 1);
    const auto r = std::from_chars(val.data(), val.data() + val.size(), v);
    if (eq == std::string::npos || r.ec != std::errc() || r.ptr != val.data() + val.size())
      throw std::invalid_argument("--uncertainty " + u + ": expected KEY=STD, e.g. robot.m_ch=0.2");
    o.uncertainty.emplace_back(u.substr(0, eq), v);
  }
  std::ifstream f(c.roa_scenario, std::ios::binary);
  if (!f) throw scenario::ScenarioError(c.roa_scenario, 0, "", "cannot read the scenario file");
  std::ostringstream text;
  text << f.rdbuf();
  const std::filesystem::path path(c.roa_scenario);
  // Validate (and name the output folder) before anything runs.
  const scenario::Scenario base =
      scenario::Parse(text.str(), path.string(), c.roa_sets, path.parent_path());
  const std::filesystem::path dir = c.roa_out.empty()
                                        ? std::filesystem::path("results") / (base.name + "-roa")
                                        : std::filesystem::path(c.roa_out);
  StopSignalGuard guard;
  o.stop = &g_stop;
  const sweep::RoaResult r =
      sweep::ComputeRoa(text.str(), path.string(), path.parent_path(), c.roa_sets, o);
  const bool unc = !o.uncertainty.empty();
  const nlohmann::json j = sweep::RoaJson(r, o, path.string());
  char grid[96];
  std::snprintf(grid, sizeof grid, " --gamma-max %g --rate-max %g --n %d", o.gamma_max, o.rate_max,
                o.n);
  std::string command = "twip roa " + c.roa_scenario + grid;
  for (const std::string& s : c.roa_sets) command += " --set " + s;
  for (const std::string& u : c.roa_uncertainty) command += " --uncertainty " + u;
  if (!c.roa_uncertainty.empty()) command += " --samples " + std::to_string(o.samples);
  report::WriteRoa(dir, r, o, path.string(), command);
  if (!c.quiet) {
    const auto edge = [](const sweep::RoaEdge& e) {
      char buf[96];
      if (std::isnan(e.failed))
        std::snprintf(buf, sizeof buf, ">= %.4f rad (no failure up to --gamma-max)", e.recovered);
      else
        std::snprintf(buf, sizeof buf, "%.4f rad (fails at %.4f)", e.recovered, e.failed);
      return std::string(buf);
    };
    std::printf(
        "%s: region of attraction on a %d x %d grid, |gamma| <= %g rad, |gamma_dot| <= %g rad/s\n",
        base.name.c_str(), o.n, o.n, o.gamma_max, o.rate_max);
    std::printf("  recovered cells: %lld of %lld\n", j["cells_recovered"].get<long long>(),
                j["cells"].get<long long>());
    if (r.interrupted)
      std::printf("  largest recoverable initial pitch at zero rate: not searched (interrupted)\n");
    else
      std::printf("  largest recoverable initial pitch at zero rate: +%s, -%s\n",
                  edge(r.positive).c_str(), edge(r.negative).c_str());
    if (unc && !r.interrupted) {
      const auto& q = j["sample_largest_recoverable_pitch"];
      std::printf(
          "  with uncertainty (%d samples): mean recovery fraction %.3f (nominal %.3f); "
          "cells recovered by every sample %lld; "
          "largest pitch 5/50/95 %%: %.4f / %.4f / %.4f rad\n",
          o.samples, j["mean_recovery_fraction"].get<double>(),
          j["recovered_fraction"].get<double>(),
          j["cells_recovered_by_every_sample"].get<long long>(), q["q05"].get<double>(),
          q["q50"].get<double>(), q["q95"].get<double>());
    }
    std::printf(
        "  %lld runs in %.2f s%s; written to %s/ "
        "(report.html; PNG: /usr/bin/python3 tools/plot_roa.py %s)\n",
        static_cast<long long>(r.runs), r.wall_time, r.interrupted ? ", interrupted" : "",
        dir.string().c_str(), dir.string().c_str());
  }
  return r.interrupted ? InterruptedExitCode() : 0;
}

}  // namespace

std::shared_ptr<SweepCommands> AddSweepCommands(CLI::App& app) {
  auto c = std::make_shared<SweepCommands>();
  c->sweep = app.add_subcommand(
      "sweep", "run a grid or Monte Carlo sweep of closed-loop runs (docs/sweeps.md)");
  c->sweep->add_option("sweep_file", c->sweep_file, "sweep file (TOML)")->required();
  c->sweep->add_option("-o,--output", c->sweep_out, "output folder (default: results/SWEEP_STEM)");
  c->sweep->add_option("--threads", c->threads, "worker threads (default 0: every core)")
      ->check(twip::cli::WholeNumberAtLeast(0));
  c->sweep
      ->add_option("--runs", c->runs,
                   "run only N runs: Monte Carlo samples 0..N-1, or the grid's first N points")
      ->check(twip::cli::WholeNumberAtLeast(1));
  c->sweep->add_flag("-q,--quiet", c->quiet, "print nothing on success (and no progress line)");
  c->sweep->add_flag("--no-lanes", c->no_lanes,
                     "simulate every run on its own instead of 8 at a time in SIMD lanes "
                     "(same results; for comparison)");

  c->roa = app.add_subcommand("roa", "region of attraction over initial pitch and pitch rate");
  c->roa->add_option("scenario", c->roa_scenario, "closed-loop scenario file (TOML)")->required();
  c->roa->add_option("-o,--output", c->roa_out, "output folder (default: results/NAME-roa)");
  c->roa->add_option("--set", c->roa_sets, "override a scenario field, KEY=VALUE")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  c->roa
      ->add_option("--gamma-max", c->roa_opt.gamma_max,
                   "grid half-width of the initial pitch [rad]")
      ->capture_default_str();
  c->roa
      ->add_option("--rate-max", c->roa_opt.rate_max,
                   "grid half-width of the initial pitch rate [rad/s]")
      ->capture_default_str();
  c->roa->add_option("--n", c->roa_opt.n, "grid points per axis")->capture_default_str();
  c->roa
      ->add_option("--uncertainty", c->roa_uncertainty,
                   "uncertain parameter KEY=STD (normal about the scenario's value)")
      ->type_name("KEY=STD")
      ->allow_extra_args(false);
  c->roa
      ->add_option("--samples", c->roa_opt.samples,
                   "Monte Carlo parameter samples per cell (with --uncertainty)")
      ->capture_default_str();
  c->roa->add_option("--seed", c->roa_opt.seed, "seed of the parameter samples")
      ->capture_default_str();
  c->roa
      ->add_option("--final-pitch", c->roa_opt.final_pitch,
                   "recovered: |pitch| at the end at most this [rad]")
      ->capture_default_str();
  c->roa->add_option("--threads", c->roa_opt.threads, "worker threads (default 0: every core)")
      ->check(twip::cli::WholeNumberAtLeast(0));
  c->roa->add_flag("-q,--quiet", c->quiet, "print nothing on success");
  return c;
}

std::optional<int> RunSweepCommands(const SweepCommands& c) {
  if (!*c.sweep && !*c.roa) return std::nullopt;
  try {
    return *c.sweep ? RunSweepCommand(c) : RunRoaCommand(c);
  } catch (const scenario::ScenarioError& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitFailed;
  }
}

}  // namespace twip::cli
