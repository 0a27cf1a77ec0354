// Scenarios (read from files, text or overrides), simulation runs and their recorded signals, the
// MM/CM comparison, run folders and reports, and controllers written in Python.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "common.hpp"
#include "run_types.hpp"
#include "twip/io/output.hpp"
#include "twip/numerics/ode/types.hpp"
#include "twip/report/report.hpp"
#include "twip/sim/closed_loop.hpp"

namespace twip::python {

PyScenario PyScenario::Load(const std::filesystem::path& path,
                            const std::vector<std::string>& overrides) {
  PyScenario s;
  s.sc = scenario::Load(path, overrides);  // its errors, exactly as the command line's
  std::ifstream f(path, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  s.text = text.str();
  s.source = path.string();
  s.base_dir = path.parent_path();
  s.overrides = overrides;
  return s;
}

PyScenario PyScenario::Parse(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides,
                             const std::filesystem::path& base_dir) {
  PyScenario s;
  s.sc = scenario::Parse(text, source, overrides, base_dir);
  s.text = text;
  s.source = source;
  s.base_dir = base_dir;
  s.overrides = overrides;
  return s;
}

PyScenario PyScenario::With(const std::vector<std::string>& more) const {
  std::vector<std::string> all = overrides;
  all.insert(all.end(), more.begin(), more.end());
  return Parse(text, source, all, base_dir);
}

namespace {

// Every signal of a run as a (samples x signals) array, each value the one its CSV column holds.
py::array_t<double> SignalMatrix(const PyRun& r) {
  const auto signals = r.Signals();
  const std::size_t n = r.result.samples.size(), m = signals.size();
  py::array_t<double> a({n, m});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) v(i, j) = signals[j].get(r.result.samples[i]);
  return a;
}

// A controller written in Python: `compute(t, x_hat, ref)` at every tick, and `applied(commanded,
// applied)` after the limits when the object has one. Called with the GIL held (the run holds it
// throughout); a Python exception in either ends the run and propagates.
class PyController : public control::Controller {
 public:
  explicit PyController(py::object obj) : obj_(std::move(obj)) {
    if (py::hasattr(obj_, "compute")) {
      compute_ = obj_.attr("compute");
      if (py::hasattr(obj_, "applied")) applied_ = obj_.attr("applied");
    } else if (PyCallable_Check(obj_.ptr())) {
      compute_ = obj_;
    } else {
      throw py::type_error(
          "controller: expected a callable compute(t, x_hat, ref) -> (cmd1, cmd2), or an object "
          "with such a compute method");
    }
  }
  InputValues Compute(double t, const State& x_hat, const control::ReferenceValues& ref) override {
    py::array_t<double> x(kStateSize);
    std::copy(x_hat.data(), x_hat.data() + kStateSize, x.mutable_data());
    const py::object out = compute_(t, std::move(x), ref);
    return Commands(out, "controller");
  }
  void Applied(const InputValues& commanded, const InputValues& applied) override {
    if (applied_)
      applied_(py::make_tuple(commanded.ch1, commanded.ch2),
               py::make_tuple(applied.ch1, applied.ch2));
  }

 private:
  static InputValues Commands(const py::handle& out, const char* what) {
    if (PyTuple_Check(out.ptr()) && PyTuple_GET_SIZE(out.ptr()) == 2) {
      const double a = PyFloat_AsDouble(PyTuple_GET_ITEM(out.ptr(), 0));
      const double b = PyFloat_AsDouble(PyTuple_GET_ITEM(out.ptr(), 1));
      if (!PyErr_Occurred()) return {a, b};
      PyErr_Clear();
    } else {
      try {
        const auto v = py::cast<std::vector<double>>(out);
        if (v.size() == 2) return {v[0], v[1]};
      } catch (const py::cast_error&) {
      }
    }
    throw py::type_error(std::string(what) + ": must return two numbers (cmd1, cmd2), got " +
                         py::repr(out).cast<std::string>());
  }
  py::object obj_, compute_, applied_;
};

PyRun RunOf(const scenario::Scenario& sc, const sim::SimulationResult& result) {
  auto s = std::make_shared<PyScenario>();
  s->sc = sc;
  s->text = scenario::ToToml(sc);
  s->source = sc.source;
  PyRun r;
  r.scenario = std::move(s);
  r.result = result;
  return r;
}

PyRun Simulate(const PyScenario& s, const py::object& controller, bool error_estimate) {
  PyRun r;
  r.scenario = std::make_shared<PyScenario>(s);
  if (controller.is_none()) {
    py::gil_scoped_release release;
    r.result = scenario::Simulate(s.sc);
  } else {
    if (!s.sc.run.loop)
      throw py::value_error(
          "controller: the scenario has no closed loop; give it a [controller] table (its rate, "
          "delay, output and torque_limit are the Python controller's)");
    PyController c(controller);
    try {
      r.result = sim::SimulateClosedLoop(s.sc.run, c);
    } catch (const SpecError& e) {
      throw scenario::Locate(s.sc, e.errors().front());
    }
  }
  if (error_estimate) {
    py::gil_scoped_release release;
    r.error = sim::EstimateIntegrationError(s.sc.run, r.result);
  }
  return r;
}

}  // namespace

std::span<const sim::Signal> PyRun::Signals() const { return sim::Signals(result); }

void BindRuns(py::module_& m) {
  py::class_<control::ReferenceValues>(
      m, "Reference", "The references of a controller tick (what a controller tracks).")
      .def_readonly("gamma", &control::ReferenceValues::gamma, "[rad] pitch")
      .def_readonly("gamma_dot", &control::ReferenceValues::gamma_dot, "[rad/s] pitch rate")
      .def_readonly("xi", &control::ReferenceValues::xi,
                    "[m] travelled distance r_w (phi1 + phi2)/2")
      .def_readonly("u", &control::ReferenceValues::u, "[m/s] forward speed")
      .def_readonly("theta", &control::ReferenceValues::theta, "[rad] heading")
      .def_readonly("theta_dot", &control::ReferenceValues::theta_dot, "[rad/s] heading rate")
      .def_readonly("cross_track", &control::ReferenceValues::cross_track,
                    "[m] distance of the estimated position from the path (waypoints)")
      .def("__repr__", [](const control::ReferenceValues& r) {
        return "twip.Reference(gamma=" + std::to_string(r.gamma) + ", xi=" + std::to_string(r.xi) +
               ", u=" + std::to_string(r.u) + ", theta=" + std::to_string(r.theta) +
               ", theta_dot=" + std::to_string(r.theta_dot) + ")";
      });

  py::class_<PyScenario>(m, "_Scenario")
      .def_static("load", &PyScenario::Load, py::arg("path"), py::arg("overrides"))
      .def_static("parse", &PyScenario::Parse, py::arg("text"), py::arg("source"),
                  py::arg("overrides"), py::arg("base_dir"))
      .def_static("default_text", [] { return std::string(scenario::DefaultText()); })
      .def("with_overrides", &PyScenario::With)
      .def_readonly("text", &PyScenario::text)
      .def_readonly("source", &PyScenario::source)
      .def_readonly("overrides", &PyScenario::overrides)
      .def_property_readonly("base_dir", [](const PyScenario& s) { return s.base_dir; })
      .def_property_readonly("name", [](const PyScenario& s) { return s.sc.name; })
      .def_property_readonly("description", [](const PyScenario& s) { return s.sc.description; })
      .def_property_readonly("preset", [](const PyScenario& s) { return s.sc.preset; })
      .def_property_readonly("motor_preset", [](const PyScenario& s) { return s.sc.motor_preset; })
      .def_property_readonly("robot", [](const PyScenario& s) { return s.sc.run.plant.robot; })
      .def_property_readonly("motor", [](const PyScenario& s) { return s.sc.run.plant.motor; })
      .def_property_readonly(
          "variant",
          [](const PyScenario& s) { return std::string(VariantName(s.sc.run.plant.variant)); })
      .def_property_readonly("closed_loop",
                             [](const PyScenario& s) { return s.sc.run.loop.has_value(); })
      .def_property_readonly("initial",
                             [](const PyScenario& s) { return Eigen::VectorXd(s.sc.run.initial); })
      .def_property_readonly("duration",
                             [](const PyScenario& s) { return s.sc.run.solver.duration; })
      .def_property_readonly("output_step",
                             [](const PyScenario& s) { return s.sc.run.solver.output_step; })
      .def("to_toml", [](const PyScenario& s) { return scenario::ToToml(s.sc); });

  py::class_<PyRun>(m, "_Run")
      .def_property_readonly("columns",
                             [](const PyRun& r) {
                               std::vector<std::tuple<std::string, std::string, std::string>> c;
                               for (const sim::Signal& s : r.Signals())
                                 c.emplace_back(std::string(s.name),
                                                std::string(sim::SignalUnit(s, r.result)),
                                                std::string(s.description));
                               return c;
                             })
      .def("data", &SignalMatrix)
      .def_property_readonly("scenario", [](const PyRun& r) { return *r.scenario; })
      .def_property_readonly(
          "status",
          [](const PyRun& r) { return std::string(numerics::OdeStatusName(r.result.status)); })
      .def_property_readonly("ok", [](const PyRun& r) { return r.result.ok(); })
      .def_property_readonly("message", [](const PyRun& r) { return r.result.message; })
      .def_property_readonly("warnings", [](const PyRun& r) { return r.result.warnings; })
      .def_property_readonly("events",
                             [](const PyRun& r) {
                               py::list l;
                               for (const sim::SimulationEvent& e : r.result.events) {
                                 py::dict d;
                                 d["name"] = e.name;
                                 d["t"] = e.t;
                                 d["description"] = e.description;
                                 l.append(d);
                               }
                               return l;
                             })
      .def_property_readonly("wall_time", [](const PyRun& r) { return r.result.wall_time; })
      .def("summary",
           [](const PyRun& r) {
             return JsonToPython(
                 io::SummaryJson(r.scenario->sc, r.result, r.error ? &*r.error : nullptr));
           })
      .def("summary_text",
           [](const PyRun& r) { return io::FormatSummaryText(r.scenario->sc, r.result); })
      .def("csv", [](const PyRun& r) { return io::FormatCsv(r.result); })
      .def("save", [](const PyRun& r, const std::filesystem::path& dir) {
        io::WriteRun(dir, r.scenario->sc, r.result, r.error ? &*r.error : nullptr);
      });

  m.def("_simulate", &Simulate, py::arg("scenario"), py::arg("controller"),
        py::arg("error_estimate"));

  py::class_<io::Comparison>(m, "_Comparison")
      .def_property_readonly(
          "modified", [](const io::Comparison& c) { return RunOf(c.modified, c.modified_run); })
      .def_property_readonly(
          "conventional",
          [](const io::Comparison& c) { return RunOf(c.conventional, c.conventional_run); })
      .def("summary",
           [](const io::Comparison& c) { return JsonToPython(io::ComparisonJson(c.comparison)); })
      .def("save", [](const io::Comparison& c, const std::filesystem::path& dir) {
        io::WriteComparison(dir, c);
      });
  m.def(
      "_compare",
      [](const PyScenario& s) {
        py::gil_scoped_release release;
        return io::Compare(s.sc);
      },
      py::arg("scenario"));

  m.def(
      "write_report",
      [](const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
         const std::string& title) {
        py::gil_scoped_release release;
        report::WriteReport(dirs, out, {.title = title});
      },
      py::arg("run_dirs"), py::arg("out"), py::arg("title") = "",
      "Writes the HTML report of run folders (as `twip report DIR... -o OUT`).");
}

}  // namespace twip::python
