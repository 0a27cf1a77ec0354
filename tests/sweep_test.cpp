// Sweeps: the sampler (order, linspace, distributions, truncation, determinism), sweep-file
// errors, run records and the ordered writer, and the region of attraction against independent
// expectations.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>

#include "support/files.hpp"
#include "support/robots.hpp"
#include "twip/common/random.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sweep/plan.hpp"
#include "twip/sweep/record.hpp"
#include "twip/sweep/roa.hpp"
#include "twip/sweep/sampler.hpp"
#include "twip/sweep/statistics.hpp"
#include "twip/sweep/sweep_file.hpp"
#include "twip/sweep/value.hpp"
#include "twip/sweep/writer.hpp"

namespace twip::sweep {
namespace {

using namespace twip::test;

// A sweep file placed in examples/ (so `scenario` resolves), parsed from text.
SweepSpec Parse(const std::string& text) {
  return ParseSweep(text, ExamplesDir() / "test_sweep.toml");
}

TEST(Sampler, SplitMix64ReferenceValues) {
  // First outputs of the reference implementation (Vigna, splitmix64.c) from state 0.
  std::uint64_t s = 0;
  EXPECT_EQ(common::SplitMix64(s), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(common::SplitMix64(s), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(common::SplitMix64(s), 0x06C45D188009454FULL);
}

TEST(Sampler, GridEnumeratesLastParameterFastest) {
  const SweepSpec spec = Parse(R"(
[sweep]
scenario = "balance_lqr.toml"
mode = "grid"
[[sweep.parameter]]
key = "initial.gamma"
values = [0.1, 0.2]
[[sweep.parameter]]
key = "model.variant"
values = ["modified", "conventional", "modified"]
[[sweep.parameter]]
key = "sensors.seed"
values = [1, 2]
)");
  ASSERT_EQ(spec.runs, 12);
  std::vector<std::string> got;
  for (std::int64_t i = 0; i < spec.runs; ++i) {
    const auto v = SampleRun(spec, i);
    got.push_back(TomlText(v[0]) + "|" + TomlText(v[1]) + "|" + TomlText(v[2]));
  }
  EXPECT_EQ(got[0], "0.1|\"modified\"|1");
  EXPECT_EQ(got[1], "0.1|\"modified\"|2");
  EXPECT_EQ(got[2], "0.1|\"conventional\"|1");
  EXPECT_EQ(got[5], "0.1|\"modified\"|2");
  EXPECT_EQ(got[6], "0.2|\"modified\"|1");
  EXPECT_EQ(got[11], "0.2|\"modified\"|2");
  // Integers stay integers, floats in shortest round-trip form.
  EXPECT_EQ(TomlText(Value::Integer(1000000)), "1000000");
  EXPECT_EQ(TomlText(Value::Float(0.1)), "0.1");
  EXPECT_EQ(CsvText(Value::String("a,b")), "\"a,b\"");
  // Strings as TOML basic strings: the short escapes, other control characters as \uXXXX.
  EXPECT_EQ(TomlText(Value::String("a\"b\\c\td\x01")), "\"a\\\"b\\\\c\\td\\u0001\"");
}

TEST(Sampler, LinspaceRange) {
  const SweepSpec spec = Parse(R"(
[sweep]
scenario = "balance_lqr.toml"
mode = "grid"
[[sweep.parameter]]
key = "initial.gamma"
range = [0.0, 0.6]
steps = 13
)");
  ASSERT_EQ(spec.runs, 13);
  for (int k = 0; k < 13; ++k) EXPECT_NEAR(SampleRun(spec, k)[0].f, 0.05 * k, 1e-15);
  EXPECT_EQ(SampleRun(spec, 0)[0].f, 0.0);
  EXPECT_EQ(SampleRun(spec, 12)[0].f, 0.6);  // the end exactly
  EXPECT_EQ(Linspace(2, 3, 1), std::vector<double>{2});
}

Parameter MakeParam(Distribution d) {
  Parameter p;
  p.key = "robot.m_ch";
  p.distribution = d;
  return p;
}

TEST(Sampler, UniformAndNormalMoments) {
  constexpr int kN = 200000;
  Parameter u = MakeParam(Distribution::kUniform);
  u.low = 2, u.high = 5;
  Parameter g = MakeParam(Distribution::kNormal);
  g.mean = 3.99, g.std = 0.2;
  double su = 0, su2 = 0, sg = 0, sg2 = 0, sg4 = 0;
  for (int i = 0; i < kN; ++i) {
    common::CounterStream r1(7, static_cast<std::uint64_t>(i), 0),
        r2(7, static_cast<std::uint64_t>(i), 1);
    const double a = Draw(u, r1).f, b = Draw(g, r2).f;
    ASSERT_GE(a, 2.0);
    ASSERT_LT(a, 5.0);
    su += a, su2 += a * a;
    const double z = (b - 3.99) / 0.2;
    sg += b, sg2 += b * b, sg4 += z * z * z * z;
  }
  const double mu = su / kN, vu = su2 / kN - mu * mu;
  // 5 sigma bounds: mean sigma = sd/sqrt(N); variance of a uniform's sample variance
  // ~ 0.8 var^2 / N.
  EXPECT_NEAR(mu, 3.5, 5 * std::sqrt(0.75 / kN));
  EXPECT_NEAR(vu, 0.75, 5 * std::sqrt(0.8 * 0.75 * 0.75 / kN));
  const double mg = sg / kN, vg = sg2 / kN - mg * mg;
  EXPECT_NEAR(mg, 3.99, 5 * 0.2 / std::sqrt(kN));
  EXPECT_NEAR(vg, 0.04, 5 * std::sqrt(2.0 / kN) * 0.04);
  EXPECT_NEAR(sg4 / kN, 3.0, 5 * std::sqrt(96.0 / kN));  // kurtosis of a normal
}

TEST(Sampler, IntegerUniformCoversTheRangeEvenly) {
  Parameter p = MakeParam(Distribution::kIntegerUniform);
  p.int_low = -3, p.int_high = 6;  // 10 values
  constexpr int kN = 100000;
  std::map<std::int64_t, int> count;
  for (int i = 0; i < kN; ++i) {
    common::CounterStream r(1, static_cast<std::uint64_t>(i), 0);
    const Value v = Draw(p, r);
    ASSERT_EQ(v.kind, Value::Kind::kInteger);
    ++count[v.i];
  }
  ASSERT_EQ(count.size(), 10u);
  EXPECT_EQ(count.begin()->first, -3);
  EXPECT_EQ(count.rbegin()->first, 6);
  double chi2 = 0;
  for (const auto& [v, c] : count) chi2 += (c - kN / 10.0) * (c - kN / 10.0) / (kN / 10.0);
  EXPECT_LT(chi2, 33.7);  // chi-square, 9 degrees of freedom: P(> 33.7) = 1e-4
}

TEST(Sampler, TruncatedNormalRespectsBoundsAndItsMean) {
  Parameter p = MakeParam(Distribution::kNormal);
  p.mean = 3.99, p.std = 0.5, p.has_low = true, p.low = 3.8, p.has_high = true, p.high = 4.5;
  constexpr int kN = 100000;
  double s = 0, s2 = 0;
  for (int i = 0; i < kN; ++i) {
    common::CounterStream r(3, static_cast<std::uint64_t>(i), 0);
    const double v = Draw(p, r).f;
    ASSERT_GE(v, 3.8);
    ASSERT_LE(v, 4.5);
    s += v, s2 += v * v;
  }
  // Mean of the truncated normal: mu + sigma (phi(a) - phi(b)) / (Phi(b) - Phi(a)).
  const double a = (3.8 - 3.99) / 0.5, b = (4.5 - 3.99) / 0.5;
  const auto phi = [](double z) {
    return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
  };
  const double expected = 3.99 + 0.5 * (phi(a) - phi(b)) / (NormalCdf(b) - NormalCdf(a));
  const double m = s / kN, sd = std::sqrt(s2 / kN - m * m);
  EXPECT_NEAR(m, expected, 5 * sd / std::sqrt(kN));
}

const char* kMonteCarlo = R"(
[sweep]
scenario = "balance_lqr.toml"
mode = "monte_carlo"
runs = 100
seed = 42
[[sweep.parameter]]
key = "robot.m_ch"
distribution = "normal"
mean = 3.99
std = 0.2
low = 3.0
[[sweep.parameter]]
key = "initial.gamma"
distribution = "uniform"
low = -0.3
high = 0.3
[[sweep.parameter]]
key = "sensors.seed"
distribution = "integer_uniform"
low = 1
high = 1000000
)";

TEST(Sampler, SampleDependsOnlyOnSeedAndIndex) {
  const SweepSpec spec = Parse(kMonteCarlo);
  std::vector<std::vector<Value>> forward, backward(100);
  for (std::int64_t i = 0; i < 100; ++i) forward.push_back(SampleRun(spec, i));
  for (std::int64_t i = 99; i >= 0; --i) backward[static_cast<std::size_t>(i)] = SampleRun(spec, i);
  EXPECT_EQ(forward, backward);
  std::set<double> distinct;
  for (const auto& v : forward) {
    distinct.insert(v[0].f);
    EXPECT_EQ(v[2].kind, Value::Kind::kInteger);
  }
  EXPECT_EQ(distinct.size(), 100u);
  // Another seed: other values.
  SweepSpec other = spec;
  other.seed = 43;
  EXPECT_NE(SampleRun(other, 0)[0].f, forward[0][0].f);
  // Parameter j's stream does not depend on the other parameters.
  SweepSpec fewer = spec;
  fewer.parameters.erase(fewer.parameters.begin() + 1);
  EXPECT_EQ(SampleRun(fewer, 5)[0], forward[5][0]);
}

// "FILE:LINE: KEY: ..." for a sweep file with a defect.
void ExpectError(const std::string& text, int line, const std::string& key,
                 const std::string& fragment) {
  try {
    SweepPlan plan(Parse(text));
    FAIL() << "no error for:\n" << text;
  } catch (const scenario::ScenarioError& e) {
    EXPECT_EQ(e.file, (ExamplesDir() / "test_sweep.toml").string()) << e.what();
    EXPECT_EQ(e.line, line) << e.what();
    EXPECT_EQ(e.key, key) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(SweepFile, ErrorsNameFileLineAndKey) {
  const std::string head =
      "[sweep]\nscenario = \"balance_lqr.toml\"\nmode = \"monte_carlo\"\nruns = 10\n";
  const std::string grid = "[sweep]\nscenario = \"balance_lqr.toml\"\nmode = \"grid\"\n";
  const std::string m_ch = "[[sweep.parameter]]\nkey = \"robot.m_ch\"\n";
  const std::string uniform = m_ch + "distribution = \"uniform\"\nlow = 1\nhigh = 2\n";
  ExpectError(head +
                  "[[sweep.parameter]]\nkey = \"robot.m_chh\"\n"
                  "distribution = \"uniform\"\nlow = 1\nhigh = 2\n",
              6, "sweep.parameter[1].key", "unknown key 'm_chh' in [robot]");
  ExpectError(head + m_ch + "distribution = \"normal\"\nmean = 4\nstd = -1\n", 9,
              "sweep.parameter[1].std", "must be > 0");
  ExpectError(head + m_ch + "distribution = \"gauss\"\n", 7, "sweep.parameter[1].distribution",
              "unknown distribution 'gauss'");
  ExpectError(head + uniform + "mean = 3\n", 10, "sweep.parameter[1].mean", "does not apply");
  ExpectError(head + m_ch + "distribution = \"uniform\"\nlow = 1\n", 5, "sweep.parameter[1].high",
              "missing key 'high'");
  ExpectError(head + m_ch + "distribution = \"normal\"\nmean = 4\nstd = 0.1\nlow = 5\n", 10,
              "sweep.parameter[1].low", "truncation bounds keep only");
  ExpectError(head + "sed = 3\n" + uniform, 5, "sweep.sed", "unknown key 'sed' in [sweep]");
  ExpectError(grid + "[[sweep.parameter]]\nkey = \"initial.gamma\"\nrange = [0, 1]\n", 4,
              "sweep.parameter[1].steps", "missing key 'steps'");
  // A range of +-1e308 is finite at both ends, but its points would be inf and NaN.
  ExpectError(grid +
                  "[[sweep.parameter]]\nkey = \"robot.m_ch\"\nrange = [-1e308, 1e308]\n"
                  "steps = 3\n",
              6, "sweep.parameter[1].range", "high - low overflows");
  ExpectError(grid +
                  "[[sweep.parameter]]\nkey = \"initial.gamma\"\n"
                  "values = [1]\ndistribution = \"uniform\"\n",
              7, "sweep.parameter[1].distribution", "needs mode = \"monte_carlo\"");
  ExpectError(
      "[sweep]\nscenario = \"missing.toml\"\nmode = \"grid\"\n"
      "[[sweep.parameter]]\nkey = \"initial.gamma\"\nvalues = [1]\n",
      2, "sweep.scenario", "cannot read the scenario file");
  ExpectError(
      "[sweep]\nscenario = \"ghaffari2015_table6.toml\"\nmode = \"grid\"\n"
      "[[sweep.parameter]]\nkey = \"initial.gamma\"\nvalues = [1]\n",
      2, "sweep.scenario", "has no [controller]");
  ExpectError(head + uniform + "[sweep.metrics]\ninclude = [\"peak_pitch\", \"pitch_rmss\"]\n", 11,
              "sweep.metrics.include", "unknown metric 'pitch_rmss'");
  ExpectError(head +
                  "set = [\"robot.m_ch=-1\"]\n[[sweep.parameter]]\nkey = \"initial.gamma\"\n"
                  "distribution = \"uniform\"\nlow = 0\nhigh = 0.1\n",
              5, "sweep.set", "robot.m_ch");
  ExpectError(head + uniform + uniform, 11, "sweep.parameter[2].key", "already swept");
  ExpectError("[sweep]\nscenario = \"balance_lqr.toml\"\nmode = = \"grid\"\n", 3, "",
              "TOML syntax error");
}

std::string ShortSweep(const std::string& params, int runs = 8) {
  return "[sweep]\nscenario = \"balance_lqr.toml\"\nmode = \"monte_carlo\"\nruns = " +
         std::to_string(runs) +
         "\nseed = 5\nset = [\"simulation.duration=0.5\", \"simulation.output_step=0.01\"]\n" +
         params;
}

TEST(SweepRun, InvalidSampleIsAnErrorRunNotAnErrorOfTheSweep) {
  SweepPlan plan(
      Parse(ShortSweep("[[sweep.parameter]]\nkey = \"robot.m_ch\"\n"
                       "distribution = \"uniform\"\nlow = -4\nhigh = 4\n")));
  int errors = 0, good = 0;
  for (std::int64_t i = 0; i < plan.runs(); ++i) {
    const RunRecord r = plan.Run(i);
    EXPECT_EQ(r.row, plan.Run(i).row);  // repeatable
    EXPECT_EQ(r.row.back(), '\n');
    if (r.outcome == Outcome::kError) {
      ++errors;
      EXPECT_NE(r.message.find("robot.m_ch"), std::string::npos) << r.message;
      EXPECT_NE(r.row.find(",error,"), std::string::npos) << r.row;
    } else {
      ++good;
      ASSERT_EQ(r.metrics.size(), plan.metrics().size());
      EXPECT_TRUE(r.metrics[0].has_value());
    }
  }
  EXPECT_GT(errors, 0);
  EXPECT_GT(good, 0);
  const std::string h = plan.CsvHeader();
  EXPECT_EQ(h.rfind("index,robot.m_ch,outcome,fall_time[s],peak_pitch[rad],", 0), 0u) << h;
  EXPECT_NE(h.find("pitch_rms[rad]"), std::string::npos) << h;
  EXPECT_NE(h.find("pitch_settling_time[s]"), std::string::npos) << h;
}

TEST(SweepRun, WriterPutsRowsInIndexOrderAndSummarises) {
  SweepPlan plan(
      Parse(ShortSweep("[[sweep.parameter]]\nkey = \"initial.gamma\"\n"
                       "distribution = \"uniform\"\nlow = -0.2\nhigh = 0.2\n"
                       "[sweep.metrics]\ninclude = [\"peak_pitch\", \"energy_drawn\"]\n",
                       6)));
  const auto dir =
      std::filesystem::temp_directory_path() / ("twip_sweep_writer_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::vector<RunRecord> recs;
  for (std::int64_t i = 0; i < 6; ++i) recs.push_back(plan.Run(i));
  {
    SweepWriter w(plan, dir);
    for (int i : {3, 1, 0, 5, 2}) w.Add(recs[static_cast<std::size_t>(i)]);  // 4 missing
    EXPECT_EQ(w.written(), 4);
    EXPECT_TRUE(std::filesystem::exists(dir / "runs.csv.partial"));
    const nlohmann::json s =
        w.Finish({.interrupted = true, .wall_time = 1, .parallelism = "threads", .workers = 1});
    EXPECT_TRUE(s["interrupted"].get<bool>());
    EXPECT_EQ(s["runs"]["finished"].get<int>(), 4);
    EXPECT_EQ(s["metrics"]["peak_pitch"]["n"].get<int>(), 4);
  }
  std::string expected = plan.CsvHeader();
  for (int i = 0; i < 4; ++i) expected += recs[static_cast<std::size_t>(i)].row;
  EXPECT_EQ(ReadFile(dir / "runs.csv"), expected);
  EXPECT_FALSE(std::filesystem::exists(dir / "runs.csv.partial"));
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sweep.toml"));
  // A record survives the trip through bytes (MPI).
  const RunRecord back = Deserialize(Serialize(recs[2]));
  EXPECT_EQ(back.row, recs[2].row);
  EXPECT_EQ(back.metrics, recs[2].metrics);
  std::filesystem::remove_all(dir);
}

TEST(SweepRun, Quantiles) {
  const std::vector<double> v{1, 2, 3, 4, 5};
  EXPECT_EQ(Quantile(v, 0), 1);
  EXPECT_EQ(Quantile(v, 0.5), 3);
  EXPECT_EQ(Quantile(v, 0.25), 2);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.95), 4.8);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

// ---- Region of attraction --------------------------------------------------------------------

RoaEdge ZeroRateEdge(const std::vector<std::string>& extra, double gamma_max) {
  const std::filesystem::path path = ExamplesDir() / "balance_lqr.toml";
  std::vector<std::string> o = {"simulation.duration=3", "simulation.output_step=0.01",
                                "estimator.type=true_state", "sensors.enabled=false"};
  o.insert(o.end(), extra.begin(), extra.end());
  RoaOptions opt;
  opt.gamma_max = gamma_max;
  opt.rate_max = 0;  // one row: gamma_dot = 0
  opt.n = 3;
  opt.tolerance = 1e-3;
  const RoaResult r = ComputeRoa(ReadFile(path), path.string(), path.parent_path(), o, opt);
  EXPECT_NEAR(r.positive.recovered, r.negative.recovered, 2e-3);  // the robot is symmetric
  return r.positive;
}

TEST(Roa, RefusesUnboundedOrOversizedGridsBeforeRunning) {
  // An infinite half-width made the zero-rate scan step forever; n = 100000 would allocate 1e10
  // cells (std::bad_alloc). Both are refused at once, naming the option.
  const std::filesystem::path path = ExamplesDir() / "balance_lqr.toml";
  const auto run = [&](const RoaOptions& o) {
    try {
      (void)ComputeRoa(ReadFile(path), path.string(), path.parent_path(), {}, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RoaOptions o;
  o.gamma_max = std::numeric_limits<double>::infinity();
  EXPECT_NE(run(o).find("finite --gamma-max"), std::string::npos) << run(o);
  o = RoaOptions{};
  o.n = 100000;
  EXPECT_EQ(run(o),
            "--n 100000 gives 1e+10 grid cells and 1e+10 runs; at most 1e6 cells and 1e8 runs are "
            "supported");
}

TEST(Roa, AnInterruptedMapRecordsOnlyTheCellsRun) {
  // Stopped before the first run: no cell was run, so roa.csv has no rows (it wrote every cell
  // as "not recovered"), and the edges are null (they said 0 rad).
  const std::filesystem::path path = ExamplesDir() / "balance_lqr.toml";
  const std::atomic<bool> stop{true};
  RoaOptions o;
  o.n = 3;
  o.stop = &stop;
  const RoaResult r = ComputeRoa(ReadFile(path), path.string(), path.parent_path(), {}, o);
  ASSERT_TRUE(r.interrupted);
  ASSERT_EQ(r.cells.size(), 9u);
  for (const RoaCell& c : r.cells) EXPECT_FALSE(c.run);
  EXPECT_EQ(RoaCsv(r, false), "gamma[rad],gamma_dot[rad/s],recovered\n");
  const nlohmann::json j = RoaJson(r, o, path.string());
  EXPECT_EQ(j["cells"], 0);
  EXPECT_EQ(j["cells_planned"], 9);
  EXPECT_TRUE(j["largest_recoverable_pitch_at_zero_rate"].is_null());
}

TEST(Roa, UnlimitedLqrOnTrueStateRecoversAlmostToHorizontal) {
  // With all the torque it asks for (a limit of 1e6 N m), the linear law brings the robot back
  // from just below the pitch limit of balance_lqr.toml (pi/2): no failure up to pi/2 - 0.006.
  const RoaEdge e = ZeroRateEdge({"controller.torque_limit=1e6"}, 1.565);
  EXPECT_TRUE(std::isnan(e.failed)) << "failed at " << e.failed;
  EXPECT_GE(e.recovered, 1.565);
}

// Independent bound. The planar equations at u = 0, gamma_dot = 0 with total wheel torque T
// (M = m_ch + 2 m_w + 2 I1w / r^2, J = I_yy + m_ch h^2):
//   M x'' + m_ch h cos(g) g'' = T / r,   m_ch h cos(g) x'' + J g'' - m_ch g h sin(g) = -T
// give (J - (m_ch h cos g)^2 / M) g'' = m_ch g h sin(g) - T (1 + m_ch h cos(g) / (r M)).
// The pitch can only start back towards upright if the largest torque makes g'' <= 0, so no
// controller recovers from beyond the root g* of T_max (1 + m_ch h cos g / (r M)) = m_ch g h sin g.
double StaticEdge(double torque_limit) {
  const Params p = Table5();
  EXPECT_EQ(p.J_rotor, 0.0);
  const double M = p.m_ch + 2 * p.m_w + 2 * p.I1w / (p.r_w * p.r_w);
  const double T = 2 * torque_limit;
  const auto f = [&](double g) {
    return p.m_ch * p.g * p.h * std::sin(g) - T * (1 + p.m_ch * p.h * std::cos(g) / (p.r_w * M));
  };
  double lo = 0, hi = std::numbers::pi / 2;
  for (int k = 0; k < 100; ++k) (f(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}

TEST(Roa, ShrinksMonotonicallyWithTheTorqueLimitAndStaysBelowTheStaticBound) {
  double previous = INFINITY;
  for (const double limit : {2.0, 1.2, 0.8, 0.5, 0.3}) {
    const RoaEdge e = ZeroRateEdge({"controller.torque_limit=" + std::to_string(limit)}, 1.5);
    const double bound = StaticEdge(limit);
    EXPECT_LT(e.recovered, previous) << "torque limit " << limit;
    EXPECT_GT(e.failed, e.recovered);
    EXPECT_LE(e.failed - e.recovered, 1.0001e-3);
    // The saturated LQR comes within 5 % of what any controller could do, never beyond it.
    EXPECT_LE(e.recovered, bound + 2e-3) << "torque limit " << limit;
    EXPECT_GE(e.recovered, 0.95 * bound) << "torque limit " << limit << ", bound " << bound;
    previous = e.recovered;
  }
}

}  // namespace
}  // namespace twip::sweep
