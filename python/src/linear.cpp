// Linear analysis: linearisation at steady motions, state-space systems with their poles, zeros,
// transfer functions, frequency and step responses, and the state-feedback designs.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "common.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/lqr.hpp"
#include "twip/linear/minimal.hpp"
#include "twip/linear/responses.hpp"
#include "twip/linear/state_space.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip::python {

namespace {

using linear::StateSpace;

// A channel given by index or by name.
int InputOf(const StateSpace& s, const py::handle& h) {
  if (py::isinstance<py::str>(h)) return linear::InputIndex(s, h.cast<std::string>());
  const int i = h.cast<int>();
  if (i < 0 || i >= s.inputs())
    throw py::index_error("input " + std::to_string(i) + " out of range (the system has " +
                          std::to_string(s.inputs()) + ")");
  return i;
}
int OutputOf(const StateSpace& s, const py::handle& h) {
  if (py::isinstance<py::str>(h)) return linear::OutputIndex(s, h.cast<std::string>());
  const int i = h.cast<int>();
  if (i < 0 || i >= s.outputs())
    throw py::index_error("output " + std::to_string(i) + " out of range (the system has " +
                          std::to_string(s.outputs()) + ")");
  return i;
}

Eigen::MatrixXd Matrix(const py::handle& h, const char* what) {
  py::array_t<double, py::array::c_style> a = AsDoubles(h, what);
  if (a.ndim() == 1) {  // a vector as a diagonal weight is common: diag(q)
    throw py::value_error(std::string(what) + ": expected a 2-D matrix, got shape (" +
                          std::to_string(a.shape(0)) + ",); use numpy.diag for a diagonal");
  }
  if (a.ndim() != 2)
    throw py::value_error(std::string(what) + ": expected a 2-D matrix, got " +
                          std::to_string(a.ndim()) + " dimensions");
  return a.cast<Eigen::MatrixXd>();
}
Eigen::MatrixXd OptionalMatrix(const py::handle& h, const char* what) {
  return h.is_none() ? Eigen::MatrixXd() : Matrix(h, what);
}

}  // namespace

void BindLinear(py::module_& m) {
  py::class_<linear::TransferFunction>(
      m, "TransferFunction",
      "num(s) / den(s), coefficients from the highest power down; den is monic.")
      .def_property_readonly(
          "num", [](const linear::TransferFunction& t) { return t.num.coeffs; },
          "numerator coefficients, highest power first")
      .def_property_readonly(
          "den", [](const linear::TransferFunction& t) { return t.den.coeffs; },
          "denominator coefficients, highest power first (monic)")
      .def(
          "__call__",
          [](const linear::TransferFunction& t, std::complex<double> s) {
            return t.num(s) / t.den(s);
          },
          py::arg("s"), "G(s)")
      .def(
          "format",
          [](const linear::TransferFunction& t, int digits) {
            return linear::FormatTransferFunction(t, digits);
          },
          py::arg("digits") = 4, "The paper's form, e.g. '(2.963e+04 s^2 - 3.003e+05) / (...)'")
      .def("__str__",
           [](const linear::TransferFunction& t) { return linear::FormatTransferFunction(t); })
      .def("__repr__", [](const linear::TransferFunction& t) {
        return "twip.TransferFunction(" + linear::FormatTransferFunction(t) + ")";
      });

  py::class_<linear::Bode>(m, "Bode", "Frequency response of one channel.")
      .def_readonly("omega", &linear::Bode::omega, "[rad/s]")
      .def_readonly("magnitude", &linear::Bode::magnitude, "|G(j omega)|")
      .def_readonly("magnitude_db", &linear::Bode::magnitude_db, "20 log10 |G| [dB]")
      .def_readonly("phase_deg", &linear::Bode::phase_deg, "arg G, unwrapped [deg]");

  py::class_<linear::TimeResponse>(m, "TimeResponse",
                                   "Sampled response: row k of y and x is time t[k].")
      .def_readonly("t", &linear::TimeResponse::t, "[s]")
      .def_readonly("y", &linear::TimeResponse::y, "outputs, (times, outputs)")
      .def_readonly("x", &linear::TimeResponse::x, "states, (times, states)");

  py::class_<linear::StepInfo>(m, "StepInfo", "Step-response characteristics of one output.")
      .def_readonly("final_value", &linear::StepInfo::final_value)
      .def_readonly("rise_time", &linear::StepInfo::rise_time, "10-90 % [s]")
      .def_readonly("settling_time", &linear::StepInfo::settling_time, "2 % band [s]")
      .def_readonly("overshoot_percent", &linear::StepInfo::overshoot_percent)
      .def_readonly("undershoot_percent", &linear::StepInfo::undershoot_percent)
      .def_readonly("peak_time", &linear::StepInfo::peak_time, "[s]")
      .def_readonly("settles", &linear::StepInfo::settles);

  py::class_<StateSpace>(
      m, "StateSpace", py::dynamic_attr(),
      "Continuous-time LTI system x' = A x + B u, y = C x + D u with named, unit-carrying "
      "signals. Channels are given by index or by name.")
      .def(
          py::init([](const py::handle& A, const py::handle& B, const py::handle& C,
                      const py::handle& D, std::vector<std::string> state_names,
                      std::vector<std::string> input_names, std::vector<std::string> output_names) {
            StateSpace s;
            s.A = Matrix(A, "A");
            s.B = Matrix(B, "B");
            s.C = Matrix(C, "C");
            s.D = Matrix(D, "D");
            s.state_names = std::move(state_names);
            s.input_names = std::move(input_names);
            s.output_names = std::move(output_names);
            s.Validate();
            return s;
          }),
          py::arg("A"), py::arg("B"), py::arg("C"), py::arg("D"),
          py::arg("state_names") = std::vector<std::string>{},
          py::arg("input_names") = std::vector<std::string>{},
          py::arg("output_names") = std::vector<std::string>{})
      .def_readonly("A", &StateSpace::A)
      .def_readonly("B", &StateSpace::B)
      .def_readonly("C", &StateSpace::C)
      .def_readonly("D", &StateSpace::D)
      .def_readonly("state_names", &StateSpace::state_names)
      .def_readonly("input_names", &StateSpace::input_names)
      .def_readonly("output_names", &StateSpace::output_names)
      .def_readonly("state_units", &StateSpace::state_units)
      .def_readonly("input_units", &StateSpace::input_units)
      .def_readonly("output_units", &StateSpace::output_units)
      .def_property_readonly("states", &StateSpace::states)
      .def_property_readonly("inputs", &StateSpace::inputs)
      .def_property_readonly("outputs", &StateSpace::outputs)
      .def("poles", &linear::Poles, "Eigenvalues of A [1/s], sorted by real, then imaginary part.")
      .def(
          "zeros",
          [](const StateSpace& s, const py::handle& in, const py::handle& out) {
            return linear::Zeros(s, InputOf(s, in), OutputOf(s, out));
          },
          py::arg("input"), py::arg("output"),
          "Transmission zeros of one channel [1/s] (the cancelled ones included).")
      .def(
          "tf",
          [](const StateSpace& s, const py::handle& in, const py::handle& out, bool minimal) {
            const int i = InputOf(s, in), o = OutputOf(s, out);
            if (!minimal) return linear::ToTransferFunction(s, i, o);
            return linear::ToTransferFunction(linear::MinimalChannel(s, i, o), 0, 0);
          },
          py::arg("input"), py::arg("output"), py::arg("minimal") = true,
          "Transfer function of one channel; minimal: of its minimal realisation (the "
          "cancellations done, as `twip tf` and the appendix print it).")
      .def(
          "minimal",
          [](const StateSpace& s, const py::handle& in, const py::handle& out) {
            return linear::MinimalChannel(s, InputOf(s, in), OutputOf(s, out));
          },
          py::arg("input"), py::arg("output"),
          "The channel's controllable and observable part (Kalman decomposition).")
      .def(
          "dc_gain", [](const StateSpace& s) { return linear::DcGain(s); },
          "G(0), (outputs, inputs); +-inf for integrators.")
      .def(
          "frequency_response",
          [](const StateSpace& s, std::complex<double> z) {
            return linear::FrequencyResponse(s, z);
          },
          py::arg("s"), "G(s) = C (sI - A)^-1 B + D, (outputs, inputs).")
      .def(
          "bode",
          [](const StateSpace& s, const py::handle& in, const py::handle& out,
             const py::object& omega) {
            std::vector<double> w;
            if (omega.is_none())
              w = linear::LogSpace(1e-2, 1e3, 400);
            else
              w = omega.cast<std::vector<double>>();
            return linear::BodeResponse(s, InputOf(s, in), OutputOf(s, out), w);
          },
          py::arg("input"), py::arg("output"), py::arg("omega") = py::none(),
          "Bode data at omega [rad/s] (default: 400 points from 1e-2 to 1e3).")
      .def(
          "step",
          [](const StateSpace& s, const py::handle& in, double t_end, double dt) {
            return linear::StepResponse(s, InputOf(s, in), t_end, dt);
          },
          py::arg("input"), py::arg("t_end") = 2.0, py::arg("dt") = 1e-3,
          "Unit-step response of every output and state (exact zero-order-hold sampling).")
      .def(
          "impulse",
          [](const StateSpace& s, const py::handle& in, double t_end, double dt) {
            return linear::ImpulseResponse(s, InputOf(s, in), t_end, dt);
          },
          py::arg("input"), py::arg("t_end") = 2.0, py::arg("dt") = 1e-3)
      .def(
          "step_info",
          [](const StateSpace& s, const py::handle& in, const py::handle& out, double t_end,
             double dt) {
            return linear::StepCharacteristics(linear::StepResponse(s, InputOf(s, in), t_end, dt),
                                               OutputOf(s, out));
          },
          py::arg("input"), py::arg("output"), py::arg("t_end") = 10.0, py::arg("dt") = 1e-3)
      .def("controllability_rank",
           [](const StateSpace& s) { return linear::ControllabilityRank(s); })
      .def("observability_rank", [](const StateSpace& s) { return linear::ObservabilityRank(s); })
      .def(
          "subsystem",
          [](const StateSpace& s, const std::vector<py::object>& ins,
             const std::vector<py::object>& outs) {
            std::vector<int> i, o;
            for (const auto& h : ins) i.push_back(InputOf(s, h));
            for (const auto& h : outs) o.push_back(OutputOf(s, h));
            return linear::SubSystem(s, i, o);
          },
          py::arg("inputs"), py::arg("outputs"), "The chosen inputs and outputs, in that order.")
      .def("__repr__", [](const StateSpace& s) {
        return "twip.StateSpace(" + std::to_string(s.states()) + " states, " +
               std::to_string(s.inputs()) + " inputs, " + std::to_string(s.outputs()) + " outputs)";
      });

  m.def(
      "_linearize",
      [](const Params& p, const std::optional<drive::MotorParams>& motor,
         const std::string& variant, double u0, double theta_dot0) {
        Eigen::VectorXd x0;
        std::array<double, 2> in0{};
        StateSpace s = linear::LinearizeAtSteadyMotion(
            p, motor ? &*motor : nullptr, VariantFromName(variant), u0, theta_dot0, &x0, &in0);
        return py::make_tuple(s, x0, in0);
      },
      py::arg("robot"), py::arg("motor"), py::arg("variant"), py::arg("u"), py::arg("theta_dot"));
  m.def(
      "_linearize_at",
      [](const Params& p, const std::optional<drive::MotorParams>& motor,
         const std::string& variant, const Eigen::VectorXd& x0, std::array<double, 2> in0) {
        const Variant v = VariantFromName(variant);
        if (motor) return linear::LinearizeVoltagePlant(p, *motor, v, x0, {in0[0], in0[1]});
        if (x0.size() != kStateSize)
          throw py::value_error("x0: expected 9 states, got " + std::to_string(x0.size()));
        return linear::LinearizeTorquePlant(p, v, State(x0), Input{in0[0], in0[1]});
      },
      py::arg("robot"), py::arg("motor"), py::arg("variant"), py::arg("x0"), py::arg("input0"));

  py::class_<linear::LqrResult>(m, "LqrResult", "An LQR design; the control law is u = -K x.")
      .def_readonly("K", &linear::LqrResult::K, "gain (inputs, states)")
      .def_readonly("X", &linear::LqrResult::X, "stabilising Riccati solution")
      .def_readonly("closed_loop_poles", &linear::LqrResult::closed_loop_poles,
                    "eigenvalues of A - B K")
      .def_readonly("residual", &linear::LqrResult::residual,
                    "normalised Riccati residual (of the order of the unit round-off)");
  m.def(
      "_lqr",
      [](const py::handle& A, const py::handle& B, const py::handle& Q, const py::handle& R,
         const py::handle& N, bool discrete) {
        const Eigen::MatrixXd a = Matrix(A, "A"), b = Matrix(B, "B"), q = Matrix(Q, "Q"),
                              r = Matrix(R, "R"), n = OptionalMatrix(N, "N");
        return discrete ? linear::Dlqr(a, b, q, r, n) : linear::Lqr(a, b, q, r, n);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N"), py::arg("discrete"));
  m.def(
      "_place",
      [](const py::handle& A, const py::handle& B, const std::vector<std::complex<double>>& p) {
        return linear::PlacePoles(Matrix(A, "A"), Matrix(B, "B"), p);
      },
      py::arg("A"), py::arg("B"), py::arg("poles"));
  m.def(
      "_discretize",
      [](const py::handle& A, const py::handle& B, double dt) {
        const linear::DiscreteSystem d = linear::DiscretizeZoh(Matrix(A, "A"), Matrix(B, "B"), dt);
        return py::make_tuple(d.Ad, d.Bd);
      },
      py::arg("A"), py::arg("B"), py::arg("dt"));
  m.def(
      "eigenvalues", [](const py::handle& M) { return linear::Eigenvalues(Matrix(M, "M")); },
      py::arg("M"), "Eigenvalues of a real square matrix, sorted by real then imaginary part.");
}

}  // namespace twip::python
