// The core of twip.VectorEnv: N closed loops stepped tick by tick (sim::TickStepper), each the
// loop of SimulateClosedLoop with the commands given by the caller. python/twip/env.py adds the
// Gymnasium conventions (spaces, rewards, auto-reset, randomisation).
#include <pybind11/stl.h>

#include <exception>
#include <optional>
#include <thread>

#include "common.hpp"
#include "run_types.hpp"
#include "twip/sim/tick_stepper.hpp"

namespace twip::python {

namespace {

class VecEnvCore {
 public:
  VecEnvCore(const PyScenario& s, int n, int threads)
      : template_(s.text, s.source, s.overrides, s.base_dir),
        steppers_(static_cast<std::size_t>(n)),
        threads_(threads > 0 ? threads
                             : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {
    if (n < 1)
      throw py::value_error("num_envs: must be at least 1 (got " + std::to_string(n) + ")");
    if (!s.sc.run.loop)
      throw py::value_error(
          "scenario: a VectorEnv needs a closed loop; give the scenario a [controller] table (its "
          "rate, delay, output and torque_limit are the environment's)");
  }

  // Starts env i's episode: the scenario with these overrides (ScenarioError if they are bad).
  void Reset(int i, const std::vector<std::string>& overrides) {
    const scenario::Scenario sc = template_.With(overrides);
    if (!sc.run.loop) throw py::value_error("scenario: no closed loop");
    At(i).emplace(sc.run);
  }

  // obs: the estimates (N, 9); state: the true states (N, 9); t (N).
  py::tuple Observe() const {
    const auto n = static_cast<py::ssize_t>(steppers_.size());
    py::array_t<double> obs({n, py::ssize_t{kStateSize}}), state({n, py::ssize_t{kStateSize}});
    py::array_t<double> t(n);
    auto o = obs.mutable_unchecked<2>();
    auto s = state.mutable_unchecked<2>();
    auto tt = t.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::optional<sim::TickStepper>& st = steppers_[static_cast<std::size_t>(i)];
      if (!st) throw py::value_error("VectorEnv: reset() before step()");
      const State x = st->TrueState();
      for (int c = 0; c < kStateSize; ++c) o(i, c) = st->Estimate()[c], s(i, c) = x[c];
      tt(i) = st->t();
    }
    return py::make_tuple(obs, state, t);
  }

  // One tick of every env under actions (N, 2); returns (ended, terminated) as bool arrays.
  py::tuple Step(const py::handle& actions) {
    py::array_t<double, py::array::c_style> a = AsDoubles(actions, "actions");
    const std::size_t n = steppers_.size();
    if (a.ndim() != 2 || static_cast<std::size_t>(a.shape(0)) != n || a.shape(1) != 2)
      throw py::value_error("actions: expected shape (" + std::to_string(n) + ", 2), got " +
                            ShapeText(a));
    for (const auto& st : steppers_)
      if (!st) throw py::value_error("VectorEnv: reset() before step()");
    py::array_t<bool> ended(static_cast<py::ssize_t>(n)), terminated(static_cast<py::ssize_t>(n));
    bool* e = ended.mutable_data();
    bool* term = terminated.mutable_data();
    const double* act = a.data();
    {
      py::gil_scoped_release release;
      // Each worker its share of the envs, those at the same tick 8 at a time in SIMD lanes.
      const auto work = [&](std::size_t lo, std::size_t hi) {
        std::vector<sim::TickStepper*> steppers;
        std::vector<InputValues> commands;
        for (std::size_t i = lo; i < hi; ++i) {
          steppers.push_back(&*steppers_[i]);
          commands.push_back({act[2 * i], act[2 * i + 1]});
        }
        sim::StepTogether(steppers, commands);
        for (std::size_t i = lo; i < hi; ++i) {
          e[i] = steppers_[i]->Done();
          term[i] = steppers_[i]->Terminated();
        }
      };
      const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(threads_), n);
      if (workers <= 1 || n < 16) {
        work(0, n);
      } else {
        std::vector<std::thread> pool;
        std::vector<std::exception_ptr> failure(workers);
        const std::size_t chunk = (n + workers - 1) / workers;
        const auto guarded = [&](std::size_t w) {
          try {
            work(std::min(n, w * chunk), std::min(n, (w + 1) * chunk));
          } catch (...) {
            failure[w] = std::current_exception();
          }
        };
        for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(guarded, w);
        guarded(0);
        for (auto& th : pool) th.join();
        for (const auto& f : failure)
          if (f) std::rethrow_exception(f);
      }
    }
    return py::make_tuple(ended, terminated);
  }

  int size() const { return static_cast<int>(steppers_.size()); }

 private:
  std::optional<sim::TickStepper>& At(int i) {
    if (i < 0 || static_cast<std::size_t>(i) >= steppers_.size())
      throw py::index_error("env index " + std::to_string(i) + " out of range");
    return steppers_[static_cast<std::size_t>(i)];
  }

  scenario::Template template_;
  std::vector<std::optional<sim::TickStepper>> steppers_;
  int threads_;
};

}  // namespace

void BindEnv(py::module_& m) {
  py::class_<VecEnvCore>(m, "_VecEnvCore")
      .def(py::init<const PyScenario&, int, int>(), py::arg("scenario"), py::arg("num_envs"),
           py::arg("threads"))
      .def("reset", &VecEnvCore::Reset, py::arg("i"), py::arg("overrides"))
      .def("observe", &VecEnvCore::Observe)
      .def("step", &VecEnvCore::Step, py::arg("actions"))
      .def_property_readonly("num_envs", &VecEnvCore::size);
}

}  // namespace twip::python
