// What the binding files share: the module's parts, array conversion with clear errors, and the
// names of enumerations as Python strings.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "twip/model/dynamics.hpp"

namespace twip::python {

namespace py = pybind11;

// One function per binding file, called by module.cpp in this order.
void BindErrors(py::module_& m);
void BindParams(py::module_& m);
void BindRuns(py::module_& m);
void BindLinear(py::module_& m);
void BindArrays(py::module_& m);
void BindSweeps(py::module_& m);
void BindEnv(py::module_& m);

// A C-contiguous float64 copy (or view) of `obj`, of dtype kind bool, int, unsigned or float;
// anything else raises TypeError naming the argument and its dtype.
py::array_t<double, py::array::c_style> AsDoubles(const py::handle& obj, const char* what);

// "(4, 9)", "(9,)": an array's shape as numpy prints it, for errors.
std::string ShapeText(const py::array& a);

// A JSON value of the library (summary.json, comparison.json, ...) as Python dicts and lists.
py::object JsonToPython(const nlohmann::json& j);

// The variant named "modified" or "conventional"; ValueError otherwise.
Variant VariantFromName(const std::string& name);

// Runs `work(stop)` on its own thread while this one, with the GIL released, waits for it and
// wakes every 0.1 s to call `poll` with the GIL held and to check for signals: Ctrl-C sets `stop`,
// and once `work` has returned KeyboardInterrupt is raised, or, with raise_interrupt false, true is
// returned (the caller raises it with the partial result). `work`'s exception is rethrown here, and
// so is `poll`'s (it stops the work too).
bool RunInterruptibly(const std::function<void(const std::atomic<bool>& stop)>& work,
                      const std::function<void()>& poll, bool raise_interrupt = true);

}  // namespace twip::python
