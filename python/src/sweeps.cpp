// Parameter sweeps and regions of attraction from Python: the library's thread pools with the GIL
// released, a progress callback, and Ctrl-C stopping them with the finished runs kept.
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>

#include "common.hpp"
#include "run_types.hpp"
#include "twip/report/roa_page.hpp"
#include "twip/sweep/roa.hpp"
#include "twip/sweep/sweep.hpp"

namespace twip::python {

namespace {

py::object Sweep(const std::string& file, const std::string& text, const std::filesystem::path& dir,
                 int threads, long long runs, bool lanes, const py::object& progress) {
  sweep::SweepSpec spec = text.empty() ? sweep::LoadSweep(file) : sweep::ParseSweep(text, file);
  sweep::SweepPlan plan(std::move(spec));
  if (runs != 0) plan.SetRuns(runs);
  plan.SetLanes(lanes);
  std::atomic<std::int64_t> done{0}, total{0};
  std::atomic<double> elapsed{0};
  nlohmann::json summary;
  RunInterruptibly(
      [&](const std::atomic<bool>& stop) {
        sweep::SweepRunOptions o;
        o.threads = threads;
        o.stop = &stop;
        o.progress = [&](std::int64_t d, std::int64_t t, double e) {
          done.store(d), total.store(t), elapsed.store(e);
        };
        summary = sweep::RunSweep(plan, dir, o);
      },
      [&] {
        if (!progress.is_none() && total.load() > 0)
          progress(done.load(), total.load(), elapsed.load());
      });
  return JsonToPython(summary);
}

// One field of every cell of a map, in cell order, as a list.
template <class T>
auto CellField(T sweep::RoaCell::*member) {
  return [member](const sweep::RoaResult& r) {
    std::vector<T> v;
    for (const sweep::RoaCell& c : r.cells) v.push_back(c.*member);
    return v;
  };
}

}  // namespace

void BindSweeps(py::module_& m) {
  m.def("_sweep", &Sweep, py::arg("file"), py::arg("text"), py::arg("out"), py::arg("threads"),
        py::arg("runs"), py::arg("lanes"), py::arg("progress"));

  py::class_<sweep::RoaResult>(m, "_RoaResult")
      .def_property_readonly("gamma", CellField(&sweep::RoaCell::gamma))
      .def_property_readonly("gamma_dot", CellField(&sweep::RoaCell::gamma_dot))
      .def_property_readonly("recovered", CellField(&sweep::RoaCell::recovered))
      .def_property_readonly("fraction", CellField(&sweep::RoaCell::fraction))
      .def_property_readonly("errors", CellField(&sweep::RoaCell::errors))
      .def_property_readonly("run", CellField(&sweep::RoaCell::run))
      .def_property_readonly("positive_edge",
                             [](const sweep::RoaResult& r) {
                               return py::make_tuple(r.positive.recovered, r.positive.failed);
                             })
      .def_property_readonly("negative_edge",
                             [](const sweep::RoaResult& r) {
                               return py::make_tuple(r.negative.recovered, r.negative.failed);
                             })
      .def_readonly("runs", &sweep::RoaResult::runs)
      .def_readonly("wall_time", &sweep::RoaResult::wall_time)
      .def_readonly("interrupted", &sweep::RoaResult::interrupted);

  py::class_<sweep::RoaOptions>(m, "_RoaOptions")
      .def(py::init<>())
      .def_readwrite("gamma_max", &sweep::RoaOptions::gamma_max)
      .def_readwrite("rate_max", &sweep::RoaOptions::rate_max)
      .def_readwrite("n", &sweep::RoaOptions::n)
      .def_readwrite("uncertainty", &sweep::RoaOptions::uncertainty)
      .def_readwrite("samples", &sweep::RoaOptions::samples)
      .def_readwrite("seed", &sweep::RoaOptions::seed)
      .def_readwrite("tolerance", &sweep::RoaOptions::tolerance)
      .def_readwrite("final_pitch", &sweep::RoaOptions::final_pitch)
      .def_readwrite("threads", &sweep::RoaOptions::threads);

  m.def(
      "_roa",
      [](const PyScenario& s, sweep::RoaOptions o, const py::object& progress) {
        std::atomic<std::int64_t> runs{0};
        o.runs_done = &runs;
        const std::int64_t grid = static_cast<std::int64_t>(o.n) * (o.rate_max > 0 ? o.n : 1) *
                                  (o.uncertainty.empty() ? 1 : 1 + o.samples);
        sweep::RoaResult r;
        const bool interrupted = RunInterruptibly(
            [&](const std::atomic<bool>& stop) {
              o.stop = &stop;
              r = sweep::ComputeRoa(s.text, s.source, s.base_dir, s.overrides, o);
            },
            [&] {
              if (!progress.is_none()) progress(runs.load(), grid);
            },
            false);
        return py::make_tuple(r, interrupted);
      },
      py::arg("scenario"), py::arg("options"), py::arg("progress"));
  m.def(
      "_roa_json",
      [](const sweep::RoaResult& r, const sweep::RoaOptions& o, const std::string& source) {
        return JsonToPython(sweep::RoaJson(r, o, source));
      },
      py::arg("result"), py::arg("options"), py::arg("source"));
  m.def(
      "_roa_save",
      [](const std::filesystem::path& dir, const sweep::RoaResult& r, const sweep::RoaOptions& o,
         const std::string& source,
         const std::string& command) { report::WriteRoa(dir, r, o, source, command); },
      py::arg("dir"), py::arg("result"), py::arg("options"), py::arg("source"), py::arg("command"));
}

}  // namespace twip::python
