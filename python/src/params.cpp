// Robot and motor parameters: plain values with one property per field of the field tables
// (ParamFields, MotorParamFields), their presets and their validation.
#include <pybind11/stl.h>

#include "common.hpp"
#include "twip/common/errors.hpp"
#include "twip/common/text.hpp"
#include "twip/drive/dc_motor.hpp"

namespace twip::python {

namespace {

template <class T, class Field>
std::string Repr(const char* type, const T& value, std::span<const Field> fields) {
  std::string s = std::string(type) + "(";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) s += ", ";
    s += std::string(fields[i].name) + "=" + common::FormatShortest(value.*fields[i].member);
  }
  return s + ")";
}

// Sets the fields named in `kwargs` (ValueError for an unknown name, with a suggestion).
template <class T, class Field>
void SetFields(T& value, std::span<const Field> fields, const py::kwargs& kwargs,
               const char* type) {
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    const Field* f = nullptr;
    for (const Field& g : fields)
      if (g.name == key) f = &g;
    if (f) {
      if (!PyFloat_Check(item.second.ptr()) && !PyLong_Check(item.second.ptr()) &&
          !PyNumber_Check(item.second.ptr()))
        throw py::type_error(std::string(type) + ": " + key + ": expected a number, got " +
                             py::repr(item.second).template cast<std::string>());
      value.*f->member = item.second.template cast<double>();
      continue;
    }
    if constexpr (std::is_same_v<T, drive::MotorParams>) {
      if (key == "back_emf_side") {
        const std::string side = py::str(item.second);
        const auto s = drive::ParseBackEmfSide(side);
        if (!s) throw py::value_error("back_emf_side: expected 'motor_shaft' or 'wheel_side'");
        value.back_emf_side = *s;
        continue;
      }
    }
    std::vector<std::string_view> names;
    for (const Field& g : fields) names.push_back(g.name);
    const std::string hint = common::Suggest(key, names);
    throw py::type_error(std::string(type) + ": unknown field '" + key + "'" + hint);
  }
}

template <class T, class Field>
py::dict ToDict(const T& value, std::span<const Field> fields) {
  py::dict d;
  for (const Field& f : fields) d[py::str(std::string(f.name))] = value.*f.member;
  if constexpr (std::is_same_v<T, drive::MotorParams>)
    d["back_emf_side"] = std::string(drive::BackEmfSideName(value.back_emf_side));
  return d;
}

template <class T, class Field>
void BindFieldsOf(py::class_<T>& c, std::span<const Field> fields, const char* type) {
  for (const Field& f : fields) {
    const std::string doc = "[" + std::string(f.unit) + "] " + std::string(f.description);
    auto member = f.member;
    c.def_property(
        std::string(f.name).c_str(), [member](const T& v) { return v.*member; },
        [member](T& v, double x) { v.*member = x; }, doc.c_str());
  }
  c.def(py::init([fields, type](const py::kwargs& kwargs) {
          T v{};
          SetFields(v, fields, kwargs, type);
          return v;
        }),
        "Parameters from keyword arguments; fields not given keep the default of the C++ type "
        "(0, and g = 9.81 m/s^2 for a robot; n1 = 1 and no V_max limit for a motor).");
  c.def(
      "replace",
      [fields, type](const T& v, const py::kwargs& kwargs) {
        T w = v;
        SetFields(w, fields, kwargs, type);
        ThrowIfErrors(Validate(w));
        return w;
      },
      "A copy with the given fields changed, validated (SpecError names the field).");
  c.def(
      "validate", [](const T& v) { ThrowIfErrors(Validate(v)); },
      "Raises SpecError naming each violated requirement (positivity, finiteness, inertia "
      "triangle inequalities).");
  c.def(
      "errors",
      [](const T& v) {
        std::vector<std::pair<std::string, std::string>> out;
        for (const FieldError& e : Validate(v)) out.emplace_back(e.field, e.message);
        return out;
      },
      "The violated requirements as (field, message) pairs; empty for a valid set.");
  c.def(
      "to_dict", [fields](const T& v) { return ToDict(v, fields); }, "Every field by name.");
  c.def_static(
      "fields",
      [fields]() {
        std::vector<std::tuple<std::string, std::string, std::string>> out;
        for (const Field& f : fields)
          out.emplace_back(std::string(f.name), std::string(f.unit), std::string(f.description));
        return out;
      },
      "The fields as (name, unit, description), in the documented order.");
  c.def("__eq__", [fields](const T& a, const T& b) {
    for (const Field& f : fields)
      if (!(a.*f.member == b.*f.member)) return false;
    if constexpr (std::is_same_v<T, drive::MotorParams>) return a.back_emf_side == b.back_emf_side;
    return true;
  });
  c.def("__copy__", [](const T& v) { return v; });
  c.def("__deepcopy__", [](const T& v, py::dict) { return v; });
  c.def(py::pickle([fields](const T& v) { return ToDict(v, fields); },
                   [fields, type](py::dict d) {
                     T v{};
                     SetFields(v, fields, py::kwargs(d), type);
                     return v;
                   }));
}

}  // namespace

void BindParams(py::module_& m) {
  py::class_<Params> params(m, "Params",
                            "Physical parameters of the robot, SI units (docs/model.md). Frame 1: "
                            "X1 forward, Y1 along the axle to wheel 1 (left), Z1 up; the chassis "
                            "frame is pitched by gamma about Y1.");
  BindFieldsOf(params, ParamFields(), "Params");
  params.def("__repr__", [](const Params& p) { return Repr("twip.Params", p, ParamFields()); });
  params.def(
      "with_payload",
      [](const Params& p, double mass, double height) { return WithPayload(p, mass, height); },
      py::arg("mass"), py::arg("height"),
      "The robot with a point mass [kg] added on the chassis axis at `height` [m] above the "
      "axle (parallel-axis theorem for the inertias).");

  py::class_<drive::MotorParams> motor(
      m, "MotorParams",
      "One DC motor with its gear (both motors are identical), SI units (appendix A).");
  BindFieldsOf(motor, drive::MotorParamFields(), "MotorParams");
  motor.def_property(
      "back_emf_side",
      [](const drive::MotorParams& p) {
        return std::string(drive::BackEmfSideName(p.back_emf_side));
      },
      [](drive::MotorParams& p, const std::string& s) {
        const auto side = drive::ParseBackEmfSide(s);
        if (!side) throw py::value_error("back_emf_side: expected 'motor_shaft' or 'wheel_side'");
        p.back_emf_side = *side;
      },
      "which side of the gear the back-EMF constant K_e is on: 'motor_shaft' or 'wheel_side'");
  motor.def("__repr__", [](const drive::MotorParams& p) {
    std::string s = Repr("twip.MotorParams", p, drive::MotorParamFields());
    s.pop_back();
    return s + ", back_emf_side='" + std::string(drive::BackEmfSideName(p.back_emf_side)) + "')";
  });

  m.def(
      "presets",
      []() {
        py::dict d;
        for (const Preset& p : Presets()) d[py::str(std::string(p.name))] = p.params;
        return d;
      },
      "The built-in robots: {name: Params}. preset_source(name) tells where each comes from.");
  m.def(
      "preset",
      [](const std::string& name) {
        const Preset* p = FindPreset(name);
        if (!p) {
          std::vector<std::string_view> names;
          for (const Preset& q : Presets()) names.push_back(q.name);
          throw py::value_error("unknown preset '" + name +
                                "' (known: " + common::Join(names, ", ") + ")");
        }
        return p->params;
      },
      py::arg("name"), "The robot of a built-in preset.");
  m.def(
      "preset_source",
      [](const std::string& name) {
        const Preset* p = FindPreset(name);
        if (!p) throw py::value_error("unknown preset '" + name + "'");
        return std::string(p->source);
      },
      py::arg("name"), "Where a preset's numbers come from.");
  m.def(
      "motor_presets",
      []() {
        py::dict d;
        for (const drive::MotorPreset& p : drive::MotorPresets())
          d[py::str(std::string(p.name))] = p.params;
        return d;
      },
      "The built-in motors: {name: MotorParams}; a motor preset has the name of its robot.");
}

}  // namespace twip::python
