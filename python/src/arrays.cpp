// The dynamics on arrays: time derivatives, accelerations, energies, contact forces and RK4 steps
// for an (N, 9) array of states and an (N, 2) array of wheel torques. A 1-D state (9,) is one
// robot, computed by the scalar functions; a 2-D array by sim::CalcTimeDerivativesMany and
// sim::Rk4StepsMany in the SIMD lanes, bit for bit the same.
#include "twip/sim/arrays.hpp"

#include <pybind11/stl.h>

#include "common.hpp"
#include "twip/common/errors.hpp"

namespace twip::python {

namespace {

// States and inputs checked: x (9,) or (N, 9); u (2,) or (N, 2) with the same N, or (2,) for all.
struct Batch {
  py::array_t<double, py::array::c_style> x, u;
  bool one = false;  // a single state (9,)
  std::size_t n = 0;
  std::vector<double> u_repeated;  // a (2,) input (or none) repeated for every row
  std::span<const double> u_rows;  // 2 n torques: u's own buffer for (N, 2), else u_repeated

  Batch(const py::handle& xs, const py::handle& us, bool need_u) {
    x = AsDoubles(xs, "x");
    if (x.ndim() == 1 && x.shape(0) == kStateSize) {
      one = true, n = 1;
    } else if (x.ndim() == 2 && x.shape(1) == kStateSize) {
      n = static_cast<std::size_t>(x.shape(0));
    } else {
      throw py::value_error("x: expected states of shape (9,) or (N, 9), got " + ShapeText(x));
    }
    if (!need_u) return;
    if (us.is_none()) {
      u_repeated.assign(2 * n, 0.0);
      u_rows = u_repeated;
      return;
    }
    u = AsDoubles(us, "u");
    if (u.ndim() == 1 && u.shape(0) == 2) {
      u_repeated.resize(2 * n);
      for (std::size_t i = 0; i < n; ++i)
        u_repeated[2 * i] = u.at(0), u_repeated[2 * i + 1] = u.at(1);
      u_rows = u_repeated;
    } else if (!one && u.ndim() == 2 && u.shape(1) == 2 &&
               static_cast<std::size_t>(u.shape(0)) == n) {
      u_rows = {u.data(), 2 * n};
    } else {
      throw py::value_error("u: expected wheel torques of shape (2,)" +
                            std::string(one ? "" : " or (" + std::to_string(n) + ", 2)") +
                            " for x of shape " + ShapeText(x) + ", got " + ShapeText(u));
    }
  }
  std::span<const double> xs() const { return {x.data(), n * kStateSize}; }
  State Row(std::size_t i) const {
    State s;
    for (int c = 0; c < kStateSize; ++c) s[c] = x.data()[i * kStateSize + c];
    return s;
  }
  Input InputRow(std::size_t i) const { return {u_rows[2 * i], u_rows[2 * i + 1]}; }
  // An output of `cols` columns per row, (cols,) for a single state.
  py::array_t<double> Out(py::ssize_t cols) const {
    if (one) return py::array_t<double>(cols);
    return py::array_t<double>({static_cast<py::ssize_t>(n), cols});
  }
};

py::array_t<double> TimeDerivatives(const Params& p, const std::string& variant,
                                    const py::handle& xs, const py::handle& us) {
  const Variant v = VariantFromName(variant);
  Batch b(xs, us, true);
  py::array_t<double> out = b.Out(kStateSize);
  double* o = out.mutable_data();
  if (b.one) {
    ThrowIfErrors(Validate(p));
    const State d = CalcTimeDerivatives(p, v, b.Row(0), b.InputRow(0));
    std::copy(d.data(), d.data() + kStateSize, o);
    return out;
  }
  py::gil_scoped_release release;
  sim::CalcTimeDerivativesMany(p, v, b.xs(), b.u_rows, {o, b.n * kStateSize});
  return out;
}

}  // namespace

void BindArrays(py::module_& m) {
  m.def("_time_derivatives", &TimeDerivatives, py::arg("robot"), py::arg("variant"), py::arg("x"),
        py::arg("u"));
  // One state only: N states are the rows 6..8 of _time_derivatives (python/twip/dynamics.py).
  m.def(
      "_accelerations",
      [](const Params& p, const std::string& variant, const py::handle& xs, const py::handle& us) {
        const Variant v = VariantFromName(variant);
        Batch b(xs, us, true);
        if (!b.one) throw py::value_error("x: _accelerations takes one state (9,)");
        ThrowIfErrors(Validate(p));
        py::array_t<double> out = b.Out(3);
        double* o = out.mutable_data();
        const AccelerationsT<double> a = CalcAccelerations(p, v, b.Row(0), b.InputRow(0));
        o[0] = a.u_dot, o[1] = a.theta_ddot, o[2] = a.gamma_ddot;
        return out;
      },
      py::arg("robot"), py::arg("variant"), py::arg("x"), py::arg("u"));
  m.def(
      "_energies",
      [](const Params& p, const py::handle& xs) {
        Batch b(xs, py::none(), false);
        ThrowIfErrors(Validate(p));
        py::array_t<double> out = b.Out(3);
        double* o = out.mutable_data();
        py::gil_scoped_release release;
        for (std::size_t i = 0; i < b.n; ++i) {
          const EnergyT<double> e = CalcEnergy(p, b.Row(i));
          o[3 * i] = e.kinetic, o[3 * i + 1] = e.potential, o[3 * i + 2] = e.total();
        }
        return out;
      },
      py::arg("robot"), py::arg("x"));
  m.def(
      "_contact_forces",
      [](const Params& p, const std::string& variant, const py::handle& xs, const py::handle& us) {
        const Variant v = VariantFromName(variant);
        Batch b(xs, us, true);
        ThrowIfErrors(Validate(p));
        py::array_t<double> out = b.Out(8);
        double* o = out.mutable_data();
        py::gil_scoped_release release;
        for (std::size_t i = 0; i < b.n; ++i) {
          const ContactForces f = CalcContactForces(p, v, b.Row(i), b.InputRow(i));
          const double row[8] = {f.N1, f.N2, f.Fx1, f.Fx2, f.Fy1, f.Fy2, f.mu1, f.mu2};
          std::copy(row, row + 8, o + 8 * i);
        }
        return out;
      },
      py::arg("robot"), py::arg("variant"), py::arg("x"), py::arg("u"));
  m.def(
      "_rk4",
      [](const Params& p, const std::string& variant, const py::handle& xs, const py::handle& us,
         double h, long steps) {
        const Variant v = VariantFromName(variant);
        Batch b(xs, us, true);
        py::array_t<double> out = b.Out(kStateSize);
        double* o = out.mutable_data();
        std::copy(b.x.data(), b.x.data() + b.n * kStateSize, o);
        if (b.one) {
          State s = b.Row(0);
          if (!(h > 0 && std::isfinite(h)) || steps < 0)
            throw py::value_error("rk4: need a finite step h > 0 and steps >= 0");
          sim::Rk4Steps(p, v, s, b.InputRow(0), h, steps);
          std::copy(s.data(), s.data() + kStateSize, o);
          return out;
        }
        py::gil_scoped_release release;
        sim::Rk4StepsMany(p, v, {o, b.n * kStateSize}, b.u_rows, h, steps);
        return out;
      },
      py::arg("robot"), py::arg("variant"), py::arg("x"), py::arg("u"), py::arg("h"),
      py::arg("steps"));
}

}  // namespace twip::python
