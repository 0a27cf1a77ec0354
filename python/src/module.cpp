// twip._twip: the extension module of the Python package (python/twip). Thin bindings over the
// library; python/twip/*.py add the Python conveniences (result objects, pandas, the environment).
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "common.hpp"
#include "twip/common/errors.hpp"
#include "twip/report/report.hpp"
#include "twip/scenario/scenario.hpp"

namespace twip::python {

namespace {

PyObject* g_scenario_error = nullptr;
PyObject* g_spec_error = nullptr;
PyObject* g_report_error = nullptr;

// Raises `type` with message `what` and the attributes given (the exception object is made first
// so that its attributes can be set).
void Raise(PyObject* type, const char* what, const py::dict& attributes) {
  py::object exc = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", what));
  if (!exc) return;  // the call set its own error
  for (auto item : attributes) py::setattr(exc, item.first, item.second);
  PyErr_SetObject(type, exc.ptr());
}

}  // namespace

void BindErrors(py::module_& m) {
  g_scenario_error = PyErr_NewExceptionWithDoc(
      "twip.ScenarioError",
      "A scenario that cannot be used. str() is 'FILE:LINE: KEY: message' as the command line "
      "prints it; the attributes file, line (0: none), key and message hold the parts.",
      PyExc_ValueError, nullptr);
  g_spec_error = PyErr_NewExceptionWithDoc(
      "twip.SpecError",
      "Values that violate a requirement (parameters, weights, poles). The attribute errors is a "
      "list of (field, message) pairs; str() names the first field.",
      PyExc_ValueError, nullptr);
  g_report_error = PyErr_NewExceptionWithDoc(
      "twip.ReportError",
      "A run folder that cannot be read into a report; the message names the file.",
      PyExc_ValueError, nullptr);
  m.add_object("ScenarioError", py::handle(g_scenario_error));
  m.add_object("SpecError", py::handle(g_spec_error));
  m.add_object("ReportError", py::handle(g_report_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const scenario::ScenarioError& e) {
      py::dict a;
      a["file"] = e.file;
      a["line"] = e.line;
      a["key"] = e.key;
      a["message"] = e.message;
      Raise(g_scenario_error, e.what(), a);
    } catch (const SpecError& e) {
      py::list errors;
      for (const FieldError& f : e.errors()) errors.append(py::make_tuple(f.field, f.message));
      py::dict a;
      a["errors"] = errors;
      Raise(g_spec_error, e.what(), a);
    } catch (const report::ReportError& e) {
      Raise(g_report_error, e.what(), py::dict());
    }
  });
}

py::array_t<double, py::array::c_style> AsDoubles(const py::handle& obj, const char* what) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + ": expected an array of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::type_error(std::string(what) + ": expected real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  return py::array_t<double, py::array::c_style>::ensure(a);
}

std::string ShapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::object JsonToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

Variant VariantFromName(const std::string& name) {
  const std::optional<Variant> v = ParseVariant(name);
  if (!v)
    throw py::value_error("variant: expected 'modified' or 'conventional', got '" + name + "'");
  return *v;
}

bool RunInterruptibly(const std::function<void(const std::atomic<bool>& stop)>& work,
                      const std::function<void()>& poll, bool raise_interrupt) {
  std::atomic<bool> stop{false};
  bool done = false;  // under `m`; the worker signals `finished` when it sets it
  std::mutex m;
  std::condition_variable finished;
  std::exception_ptr failure;
  std::optional<py::error_already_set> poll_error;  // the progress callback raised
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work(stop);
      } catch (...) {
        failure = std::current_exception();
      }
      {
        const std::lock_guard lock(m);
        done = true;
      }
      finished.notify_one();
    });
    while (true) {
      {
        std::unique_lock lock(m);
        if (finished.wait_for(lock, std::chrono::milliseconds(100), [&] { return done; })) break;
      }
      py::gil_scoped_acquire acquire;
      if (stop.load()) continue;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();  // raised again once the work has stopped
        interrupted = true;
        stop.store(true);
      } else if (poll) {
        try {
          poll();
        } catch (py::error_already_set& e) {
          poll_error = std::move(e);
          stop.store(true);
        }
      }
    }
    worker.join();
  }
  if (poll_error) throw std::move(*poll_error);
  if (failure) std::rethrow_exception(failure);
  if (interrupted && raise_interrupt) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return interrupted;
}

}  // namespace twip::python

PYBIND11_MODULE(_twip, m) {
  using namespace twip::python;
  m.doc() =
      "twip's C++ library: parameters, scenarios, simulation, linear analysis, array dynamics, "
      "sweeps. Use it through the package `twip`.";
  BindErrors(m);
  BindParams(m);
  BindRuns(m);
  BindLinear(m);
  BindArrays(m);
  BindSweeps(m);
  BindEnv(m);
}
