// twip: the command line over the library. Each subcommand parses, calls the library, prints.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli/sweep_commands.hpp"
#include "reproduce/reproduce.hpp"
#include "twip/analysis/compare.hpp"
#include "twip/common/text.hpp"
#include "twip/drive/dc_motor.hpp"
#include "twip/io/linear_output.hpp"
#include "twip/io/output.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/responses.hpp"
#include "twip/report/figures.hpp"
#include "twip/report/report.hpp"
#include "twip/scenario/scenario.hpp"
#include "twip/sim/simulate.hpp"

namespace {

using twip::scenario::Scenario;

// Exit codes: 0 success (a run that ends on an event included), 1 the run failed numerically or
// an output could not be written, 2 bad input (command line or scenario).
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

struct ScenarioArgs {
  std::string path;  // empty: the built-in default (the paper's Table 6 case)
  std::vector<std::string> sets;
};

void AddScenarioArgs(CLI::App* cmd, ScenarioArgs& a) {
  cmd->add_option("scenario", a.path, "scenario file (TOML); default: the built-in Table 6 case");
  cmd->add_option("--set", a.sets,
                  "override a scenario field, KEY=VALUE (e.g. model.variant=conventional)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

Scenario Load(const ScenarioArgs& a) {
  if (a.path.empty())
    return twip::scenario::Parse(twip::scenario::DefaultText(), "<built-in>", a.sets);
  return twip::scenario::Load(a.path, a.sets);
}

std::filesystem::path OutDir(const std::string& out, const Scenario& sc) {
  return out.empty() ? std::filesystem::path("results") / sc.name : std::filesystem::path(out);
}

std::string FormatComparison(const twip::analysis::RunComparison& c) {
  std::ostringstream os;
  os.precision(6);
  os << "modified vs conventional over " << c.t_end << " s (" << c.samples << " samples):\n"
     << "  final distance between the robots " << c.final_distance << " m; max " << c.max_distance
     << " m at t = " << c.t_max_distance << " s; RMS " << c.rms_distance << " m\n"
     << "  final heading difference " << c.final_heading_difference << " rad\n";
  const auto circle = [&](const char* name, const twip::analysis::CircleFit& f) {
    os << "  " << name << " path: best circle radius " << f.radius << " m, centre (" << f.cx << ", "
       << f.cy << "), RMS off-circle " << f.rms_residual << " m (max " << f.max_residual << " m)\n";
  };
  circle("modified    ", c.path_a);
  circle("conventional", c.path_b);
  return os.str();
}

// A run that failed numerically: its reason on stderr (also with -q), exit code 1.
int ReportFailure(const Scenario& sc, const twip::sim::SimulationResult& r) {
  std::cerr << "twip: error: " << sc.name << " (" << twip::VariantName(sc.run.plant.variant)
            << "): the run failed: " << twip::numerics::OdeStatusName(r.status) << ": " << r.message
            << "\n";
  return kExitFailed;
}

int RunReport(const std::vector<std::string>& dirs, const std::string& out,
              const std::string& title, const std::string& figures, bool quiet) {
  const std::vector<std::filesystem::path> paths(dirs.begin(), dirs.end());
  const std::filesystem::path file =
      out.empty() ? twip::report::DefaultReportPath(paths) : std::filesystem::path(out);
  const std::vector<twip::report::Run> runs = twip::report::ReadRuns(paths);
  std::size_t figure_count = 0;
  if (!figures.empty()) {
    const std::vector<twip::report::Figure> figs = twip::report::RunFigures(runs);
    twip::report::WriteFigures(figs, figures);
    figure_count = figs.size();
  }
  twip::report::WriteReport(runs, file, {.title = title});
  if (!quiet) {
    std::cout << "report written to " << file.string() << "\n";
    if (!figures.empty())
      std::cout << figure_count << " figures (SVG and PNG) written to " << figures << "/\n";
  }
  return 0;
}

int RunReproduce(const std::string& name, const std::string& out, const std::string& figures,
                 bool quiet) {
  const twip::reproduce::ReproductionResult r =
      twip::reproduce::Reproduce(name, {.out_dir = out, .figures_dir = figures});
  if (!quiet) {
    std::cout << r.text << "written to " << r.dir.string()
              << "/ (report.html, reproduction.json)\n";
    if (!figures.empty())
      std::cout << r.figure_count << " figures (SVG and PNG) written to " << figures << "/\n";
  }
  return 0;
}

int RunSimulate(const ScenarioArgs& a, const std::string& out, bool quiet, bool error_estimate,
                bool report) {
  const Scenario sc = Load(a);
  const twip::sim::SimulationResult r = twip::scenario::Simulate(sc);
  std::optional<twip::sim::IntegrationError> err;
  if (error_estimate) err = twip::sim::EstimateIntegrationError(sc.run, r);
  const auto dir = OutDir(out, sc);
  twip::io::WriteRun(dir, sc, r, err ? &*err : nullptr);
  if (report) twip::report::WriteReport({dir}, dir / "report.html", {});
  if (!quiet) {
    std::cout << twip::io::FormatSummaryText(sc, r);
    if (err) {
      std::cout << "  integration error vs " << err->reference << ": position " << err->max_position
                << " m, angles " << err->max_angle << " rad, speed " << err->max_speed
                << " m/s, rates " << err->max_rate << " rad/s\n";
    }
    std::cout << "  written to " << dir.string() << "/" << (report ? " (with report.html)" : "")
              << "\n";
  }
  if (!r.ok()) return ReportFailure(sc, r);
  return 0;
}

int RunCompare(const ScenarioArgs& a, const std::string& out, bool quiet, bool report) {
  const twip::io::Comparison c = twip::io::Compare(Load(a));
  const auto dir = OutDir(out, c.modified);
  twip::io::WriteComparison(dir, c);
  if (report)
    twip::report::WriteReport({dir / "modified", dir / "conventional"}, dir / "report.html", {});
  if (!quiet) {
    std::cout << twip::io::FormatSummaryText(c.modified, c.modified_run)
              << twip::io::FormatSummaryText(c.conventional, c.conventional_run)
              << FormatComparison(c.comparison) << "  written to " << dir.string() << "/"
              << (report ? " (with report.html)" : "") << "\n";
  }
  if (!c.modified_run.ok()) return ReportFailure(c.modified, c.modified_run);
  if (!c.conventional_run.ok()) return ReportFailure(c.conventional, c.conventional_run);
  return 0;
}

int RunPresets(const std::string& name) {
  if (name.empty()) {
    for (const twip::Preset& p : twip::Presets())
      std::cout << p.name << "\n    " << p.source << "\n";
    return 0;
  }
  const twip::Preset* p = twip::FindPreset(name);
  if (!p) {
    std::cerr << "twip: error: unknown preset '" << name << "' (known:";
    for (const twip::Preset& q : twip::Presets()) std::cerr << " " << q.name;
    std::cerr << ")\n";
    return kExitBadInput;
  }
  std::cout << "# " << p->source << "\n[robot]\npreset = \"" << p->name << "\"\n";
  for (const twip::ParamField& f : twip::ParamFields()) {
    const std::string v = twip::common::FormatShortest(p->params.*f.member);
    std::printf("%-15s = %-22s # [%s] %s\n", std::string(f.name).c_str(), v.c_str(),
                std::string(f.unit).c_str(), std::string(f.description).c_str());
  }
  if (const twip::drive::MotorPreset* m = twip::drive::FindMotorPreset(name)) {
    std::cout << "\n# " << m->source << "\n[motor]\npreset = \"" << m->name << "\"\n";
    for (const twip::drive::MotorParamField& f : twip::drive::MotorParamFields()) {
      const std::string v = twip::common::FormatShortest(m->params.*f.member);
      std::printf("%-15s = %-22s # [%s] %s\n", std::string(f.name).c_str(), v.c_str(),
                  std::string(f.unit).c_str(), std::string(f.description).c_str());
    }
    std::printf(
        "%-15s = %-22s # which side of the gear the back-EMF constant is on\n", "back_emf_side",
        ("\"" + std::string(twip::drive::BackEmfSideName(m->params.back_emf_side)) + "\"").c_str());
  }
  return 0;
}

// ---- Linear analysis: linearize, tf, bode, step ------------------------------------------------

struct LinearArgs {
  ScenarioArgs scenario;
  std::string preset;          // instead of a scenario: a robot preset (and its motor preset)
  std::string at = "upright";  // upright | initial | u=U[,theta_dot=W]
  std::string input;           // torque | voltage; default: voltage when a motor is known
  std::string variant = "modified";
  std::string outputs = "wheel_angle,gamma,theta";
  std::string inputs;  // default: all
  std::string out;     // bode/step CSV file; default stdout
  bool json = false, impulse = false;
  double w_min = 1e-2, w_max = 1e3, t_end = 2.0, dt = 1e-3;
  int points = 400;
};

void AddLinearArgs(CLI::App* cmd, LinearArgs& a) {
  AddScenarioArgs(cmd, a.scenario);
  cmd->add_option("--preset", a.preset,
                  "use a parameter preset (robot and its motor) instead of a scenario");
  cmd->add_option(
         "--at", a.at,
         "operating point: upright, initial (the scenario's initial state), or u=U[,theta_dot=W]")
      ->capture_default_str();
  cmd->add_option("--input", a.input,
                  "torque or voltage inputs (default: voltage when the robot has a motor)")
      ->check(CLI::IsMember({"torque", "voltage"}));
  cmd->add_option("--variant", a.variant, "modified or conventional (with --preset)")
      ->check(CLI::IsMember({"modified", "conventional"}))
      ->capture_default_str();
  cmd->add_option("--outputs", a.outputs, "comma-separated outputs")->capture_default_str();
  cmd->add_option("--inputs", a.inputs, "comma-separated inputs (default: all)");
}

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) v.push_back(item);
  return v;
}

// Thrown for bad command-line values of the linear commands (exit code 2).
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

twip::linear::StateSpace BuildLinearModel(const LinearArgs& a) {
  using namespace twip;
  Params p;
  Variant variant = *ParseVariant(a.variant);
  std::optional<drive::MotorParams> motor;
  std::optional<Scenario> sc;
  if (!a.preset.empty()) {
    if (!a.scenario.path.empty()) throw BadInput("give either a scenario or --preset, not both");
    const Preset* pr = FindPreset(a.preset);
    if (!pr) {
      std::string names;
      for (const Preset& q : Presets())
        names += std::string(names.empty() ? "" : ", ") + std::string(q.name);
      throw BadInput("unknown preset '" + a.preset + "' (available: " + names + ")");
    }
    p = pr->params;
    if (const auto* mp = drive::FindMotorPreset(a.preset)) motor = mp->params;
  } else {
    sc = Load(a.scenario);
    p = sc->run.plant.robot;
    variant = sc->run.plant.variant;
    motor = sc->run.plant.motor;  // the scenario's [motor] table, with its overrides
  }
  const bool voltage = a.input.empty() ? motor.has_value() : a.input == "voltage";
  if (voltage && !motor)
    throw BadInput("voltage inputs need a motor: this robot has no motor preset");

  // Operating point.
  double u0 = 0, td0 = 0;
  const bool initial = a.at == "initial";
  if (initial && !sc) throw BadInput("--at initial needs a scenario");
  if (!initial && a.at != "upright") {
    for (const std::string& kv : SplitList(a.at)) {
      const auto eq = kv.find('=');
      const std::string key = kv.substr(0, eq);
      double v = 0;
      const std::string val = eq == std::string::npos ? "" : kv.substr(eq + 1);
      const auto r = std::from_chars(val.data(), val.data() + val.size(), v);
      if (eq == std::string::npos || r.ec != std::errc() || r.ptr != val.data() + val.size())
        throw BadInput("--at " + a.at + ": expected upright, initial or u=U[,theta_dot=W]");
      if (key == "u")
        u0 = v;
      else if (key == "theta_dot")
        td0 = v;
      else
        throw BadInput("--at " + a.at + ": unknown key '" + key + "' (expected u, theta_dot)");
    }
  }
  try {
    linear::StateSpace sys;
    if (voltage) {
      Eigen::VectorXd x0;
      drive::VoltageInput v0{};
      if (initial) {
        x0 = Eigen::VectorXd::Zero(drive::DrivenStateSize(*motor));
        x0.head<kStateSize>() = sc->run.initial;
        if (sc->run.input.quantity == InputQuantity::kVoltage) {
          const InputValues v = sc->run.input.signal.At(0.0);
          v0 = {v.ch1, v.ch2};
        }
        linear::CheckEquilibrium(p, *motor, variant, x0, v0);
        sys = linear::LinearizeVoltagePlant(p, *motor, variant, x0, v0);
      } else {
        sys = linear::LinearizeAtSteadyMotion(p, &*motor, variant, u0, td0);
      }
    } else {
      State x0;
      Input u{};
      if (initial) {
        x0 = sc->run.initial;
        if (sc->run.input.quantity == InputQuantity::kTorque) {
          const InputValues v = sc->run.input.signal.At(0.0);
          u = {v.ch1, v.ch2};
        }
        linear::CheckEquilibrium(p, variant, x0, u);
        sys = linear::LinearizeTorquePlant(p, variant, x0, u);
      } else {
        sys = linear::LinearizeAtSteadyMotion(p, nullptr, variant, u0, td0);
      }
    }
    return sys;
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("operating point ") + a.at + ": " + e.what());
  }
}

std::vector<twip::io::Channel> Channels(const twip::linear::StateSpace& sys, const LinearArgs& a) {
  std::vector<int> ins, outs;
  try {
    if (a.inputs.empty()) {
      for (int i = 0; i < sys.inputs(); ++i) ins.push_back(i);
    } else {
      for (const auto& n : SplitList(a.inputs)) ins.push_back(twip::linear::InputIndex(sys, n));
    }
    for (const auto& n : SplitList(a.outputs)) outs.push_back(twip::linear::OutputIndex(sys, n));
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  if (outs.empty() || ins.empty())
    throw BadInput(std::string(outs.empty() ? "--outputs" : "--inputs") +
                   ": no name given (a comma-separated list, e.g. --outputs gamma,theta)");
  std::vector<twip::io::Channel> ch;
  for (int o : outs)
    for (int i : ins) ch.push_back({i, o});
  return ch;
}

void Emit(const std::string& text, const std::string& out) {
  if (out.empty()) {
    std::cout << text;
  } else {
    twip::io::WriteFileAtomically(out, text);
  }
}

int RunLinear(const std::string& what, const LinearArgs& a) {
  const twip::linear::StateSpace sys = BuildLinearModel(a);
  if (what == "linearize") {
    Emit(a.json ? twip::io::StateSpaceJson(sys).dump(2) + "\n" : twip::io::FormatStateSpace(sys),
         a.out);
    return 0;
  }
  const auto ch = Channels(sys, a);
  if (what == "tf") {
    Emit(a.json ? twip::io::TransferFunctionsJson(sys, ch).dump(2) + "\n"
                : twip::io::FormatTransferFunctions(sys, ch),
         a.out);
  } else if (what == "bode") {
    if (!(a.w_min > 0 && a.w_max > a.w_min && a.points >= 2))
      throw BadInput("need 0 < --wmin < --wmax and --points >= 2");
    Emit(twip::io::FormatBodeCsv(sys, ch, twip::linear::LogSpace(a.w_min, a.w_max, a.points)),
         a.out);
  } else {
    if (!(a.dt > 0 && a.t_end > 0)) throw BadInput("need --dt > 0 and --t-end > 0");
    Emit(twip::io::FormatStepCsv(sys, ch, a.t_end, a.dt, a.impulse), a.out);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"twip: model, simulate and analyse two-wheeled inverted-pendulum robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "twip 0.1.0");

  ScenarioArgs sim_args, cmp_args, show_args;
  std::string sim_out, cmp_out, preset_name;
  bool quiet = false, error_estimate = false, sim_report = false, cmp_report = false;
  std::vector<std::string> report_dirs;
  std::string report_out, report_title, report_figures;
  std::string repro_name, repro_out, repro_figures;

  auto* sim =
      app.add_subcommand("simulate", "simulate a scenario; write timeseries.csv and summary.json");
  AddScenarioArgs(sim, sim_args);
  sim->add_option("-o,--output", sim_out, "output folder (default: results/NAME)");
  sim->add_flag("-q,--quiet", quiet, "print nothing on success");
  sim->add_flag("--error-estimate", error_estimate,
                "also run a tighter reference and report the global integration error");
  sim->add_flag("--report", sim_report, "also write DIR/report.html (see `twip report`)");

  auto* cmp =
      app.add_subcommand("compare", "run the modified and the conventional model side by side");
  AddScenarioArgs(cmp, cmp_args);
  cmp->add_option("-o,--output", cmp_out, "output folder (default: results/NAME)");
  cmp->add_flag("-q,--quiet", quiet, "print nothing on success");
  cmp->add_flag("--report", cmp_report, "also write DIR/report.html with both runs overlaid");

  auto* rep = app.add_subcommand("report",
                                 "write one self-contained HTML report of one or more run folders");
  rep->add_option("runs", report_dirs, "run folders (written by simulate or compare)")->required();
  rep->add_option(
      "-o,--output", report_out,
      "HTML file (default: RUN_DIR/report.html for one run, else report.html beside the first)");
  rep->add_option("--title", report_title, "page title");
  rep->add_option("--figures", report_figures,
                  "also write each plot as SVG and PNG into this folder");
  rep->add_flag("-q,--quiet", quiet, "print nothing on success");

  auto* repro = app.add_subcommand(
      "reproduce", "run every experiment of a paper; one HTML report with claims and verdicts");
  repro->add_option("paper", repro_name, "ghaffari2015 | appendix-a")
      ->required()
      ->check(CLI::IsMember({"ghaffari2015", "appendix-a"}));
  repro->add_option("-o,--output", repro_out, "output folder (default: results/reproduce-PAPER)");
  repro->add_option("--figures", repro_figures,
                    "also write each figure as SVG and PNG into this folder");
  repro->add_flag("-q,--quiet", quiet, "print nothing on success");

  auto* pre = app.add_subcommand("presets", "list the parameter presets, or print one as TOML");
  pre->add_option("name", preset_name, "preset to print");

  auto* show = app.add_subcommand("scenario",
                                  "print a scenario fully resolved (preset, overrides, defaults)");
  AddScenarioArgs(show, show_args);
  bool show_reference = false;
  show->add_flag("--reference", show_reference,
                 "print the reference of every table and key instead (docs/scenario-reference.md)");

  LinearArgs lin_args, tf_args, bode_args, step_args;
  auto* lin =
      app.add_subcommand("linearize", "exact linearisation (state space) about an operating point");
  AddLinearArgs(lin, lin_args);
  lin->add_flag("--json", lin_args.json, "JSON instead of text");
  auto* tf =
      app.add_subcommand("tf", "transfer functions, poles, zeros and DC gains of the linear model");
  AddLinearArgs(tf, tf_args);
  tf->add_flag("--json", tf_args.json, "JSON instead of text");
  auto* bode = app.add_subcommand("bode", "frequency responses as CSV");
  AddLinearArgs(bode, bode_args);
  bode->add_option("--wmin", bode_args.w_min, "lowest frequency [rad/s]")->capture_default_str();
  bode->add_option("--wmax", bode_args.w_max, "highest frequency [rad/s]")->capture_default_str();
  bode->add_option("--points", bode_args.points, "log-spaced frequencies")->capture_default_str();
  bode->add_option("-o,--output", bode_args.out, "CSV file (default: standard output)");
  auto* step =
      app.add_subcommand("step", "unit-step (or impulse) responses of the linear model as CSV");
  AddLinearArgs(step, step_args);
  step->add_option("--t-end", step_args.t_end, "duration [s]")->capture_default_str();
  step->add_option("--dt", step_args.dt, "sample time [s]")->capture_default_str();
  step->add_option("-o,--output", step_args.out, "CSV file (default: standard output)");
  step->add_flag("--impulse", step_args.impulse, "unit-impulse instead of unit-step responses");

  const auto sweep_cmds = twip::cli::AddSweepCommands(app);  // sweep, roa

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
  if (const auto rc = twip::cli::RunSweepCommands(*sweep_cmds)) return *rc;
  try {
    if (*sim) return RunSimulate(sim_args, sim_out, quiet, error_estimate, sim_report);
    if (*cmp) return RunCompare(cmp_args, cmp_out, quiet, cmp_report);
    if (*rep) return RunReport(report_dirs, report_out, report_title, report_figures, quiet);
    if (*repro) return RunReproduce(repro_name, repro_out, repro_figures, quiet);
    if (*pre) return RunPresets(preset_name);
    if (*lin) return RunLinear("linearize", lin_args);
    if (*tf) return RunLinear("tf", tf_args);
    if (*bode) return RunLinear("bode", bode_args);
    if (*step) return RunLinear("step", step_args);
    if (*show) {
      if (show_reference) {
        std::cout << twip::scenario::ReferenceMarkdown();
        return 0;
      }
      const Scenario sc = Load(show_args);
      twip::scenario::CheckDesign(sc);
      std::cout << twip::scenario::ToToml(sc);
      return 0;
    }
  } catch (const BadInput& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const twip::report::ReportError& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const twip::scenario::ScenarioError& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "twip: error: " << e.what() << "\n";
    return kExitFailed;
  }
  return 0;
}
