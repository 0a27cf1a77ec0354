#include "twip/io/linear_output.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "twip/common/text.hpp"
#include "twip/linear/minimal.hpp"
#include "twip/linear/responses.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip::io {

using linear::Bode;
using linear::Complex;
using linear::FormatTransferFunction;
using linear::StateSpace;
using linear::TimeResponse;
using linear::TransferFunction;
namespace {

// Poles and zeros within 1e-9 of the largest magnitude in the list are round-off of exact zeros
// (integrators, the wheel-angle and position states).
std::vector<Complex> Clean(std::vector<Complex> v, double scale) {
  for (Complex& z : v) {
    if (std::abs(z.real()) <= 1e-9 * scale) z.real(0.0);
    if (std::abs(z.imag()) <= 1e-9 * scale) z.imag(0.0);
  }
  return v;
}

double MaxAbs(const std::vector<Complex>& v) {
  double m = 1.0;
  for (Complex z : v) m = std::max(m, std::abs(z));
  return m;
}

std::string Name(const std::vector<std::string>& names, int i, const char* fallback) {
  return i < static_cast<int>(names.size()) ? names[i] : fallback + std::to_string(i);
}

std::string Unit(const std::vector<std::string>& units, int i) {
  return i < static_cast<int>(units.size()) ? units[i] : "";
}

std::string ChannelName(const StateSpace& s, Channel c) {
  return Name(s.input_names, c.input, "u") + " -> " + Name(s.output_names, c.output, "y");
}

void PrintMatrix(std::ostringstream& os, const char* title, const Eigen::MatrixXd& M,
                 const std::vector<std::string>& rows, const std::vector<std::string>& cols) {
  os << title << " (" << M.rows() << " x " << M.cols() << ")\n";
  char buf[64];
  os << std::string(12, ' ');
  for (int j = 0; j < M.cols(); ++j) {
    std::snprintf(buf, sizeof buf, " %11.11s", Name(cols, j, "#").c_str());
    os << buf;
  }
  os << "\n";
  for (int i = 0; i < M.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "%-12.12s", Name(rows, i, "#").c_str());
    os << buf;
    for (int j = 0; j < M.cols(); ++j) {
      // Entries below 1e-14 of the largest are round-off of exact zeros.
      const double v = std::abs(M(i, j)) <= 1e-14 * M.cwiseAbs().maxCoeff() ? 0.0 : M(i, j);
      std::snprintf(buf, sizeof buf, " %11.4g", v);
      os << buf;
    }
    os << "\n";
  }
}

}  // namespace

std::string FormatStateSpace(const StateSpace& s) {
  std::ostringstream os;
  os << "states:";
  for (int i = 0; i < s.states(); ++i)
    os << " " << Name(s.state_names, i, "x") << "[" << Unit(s.state_units, i) << "]";
  os << "\ninputs:";
  for (int i = 0; i < s.inputs(); ++i)
    os << " " << Name(s.input_names, i, "u") << "[" << Unit(s.input_units, i) << "]";
  os << "\noutputs:";
  for (int i = 0; i < s.outputs(); ++i)
    os << " " << Name(s.output_names, i, "y") << "[" << Unit(s.output_units, i) << "]";
  os << "\n\n";
  PrintMatrix(os, "A", s.A, s.state_names, s.state_names);
  PrintMatrix(os, "B", s.B, s.state_names, s.input_names);
  PrintMatrix(os, "C", s.C, s.output_names, s.state_names);
  PrintMatrix(os, "D", s.D, s.output_names, s.input_names);
  os << "\npoles:";
  for (Complex p : Poles(s)) os << "  " << common::FormatComplex(p, 6, true);
  os << "\ncontrollability rank " << ControllabilityRank(s) << " of " << s.states()
     << ", observability rank " << ObservabilityRank(s) << " of " << s.states() << "\n";
  return os.str();
}

nlohmann::json StateSpaceJson(const StateSpace& s) {
  auto mat = [](const Eigen::MatrixXd& M) {
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < M.rows(); ++i) {
      nlohmann::json r = nlohmann::json::array();
      for (int j = 0; j < M.cols(); ++j) r.push_back(M(i, j));
      rows.push_back(r);
    }
    return rows;
  };
  nlohmann::json poles = nlohmann::json::array();
  for (Complex p : Poles(s)) poles.push_back({p.real(), p.imag()});
  return {{"states", s.state_names},
          {"state_units", s.state_units},
          {"inputs", s.input_names},
          {"input_units", s.input_units},
          {"outputs", s.output_names},
          {"output_units", s.output_units},
          {"A", mat(s.A)},
          {"B", mat(s.B)},
          {"C", mat(s.C)},
          {"D", mat(s.D)},
          {"poles", poles},
          {"controllability_rank", ControllabilityRank(s)},
          {"observability_rank", ObservabilityRank(s)}};
}

std::string FormatTransferFunctions(const StateSpace& s, std::span<const Channel> channels) {
  std::ostringstream os;
  const Eigen::MatrixXd dc = DcGain(s);
  for (const Channel& c : channels) {
    const StateSpace m = MinimalChannel(s, c.input, c.output);
    const TransferFunction tf = ToTransferFunction(m, 0, 0);
    os << ChannelName(s, c) << " (order " << m.states() << " of " << s.states() << "):\n  "
       << FormatTransferFunction(tf) << "\n  poles:";
    const auto poles = Poles(m);
    const double scale = MaxAbs(poles);
    for (Complex p : Clean(poles, scale)) os << "  " << common::FormatComplex(p, 6, true);
    os << "\n  zeros:";
    const auto z = Clean(Zeros(m, 0, 0), std::max(scale, MaxAbs(Zeros(m, 0, 0))));
    if (z.empty()) os << " none";
    for (Complex v : z) os << "  " << common::FormatComplex(v, 6, true);
    os << "\n  DC gain: " << dc(c.output, c.input) << " " << Unit(s.output_units, c.output) << "/"
       << Unit(s.input_units, c.input) << "\n";
  }
  os << "poles of the whole model:";
  const auto all = Poles(s);
  for (Complex p : Clean(all, MaxAbs(all))) os << "  " << common::FormatComplex(p, 6, true);
  os << "\n";
  return os.str();
}

nlohmann::json TransferFunctionsJson(const StateSpace& s, std::span<const Channel> channels) {
  const Eigen::MatrixXd dc = DcGain(s);
  nlohmann::json out = nlohmann::json::array();
  auto cplx = [](const std::vector<Complex>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (Complex z : v) a.push_back({z.real(), z.imag()});
    return a;
  };
  for (const Channel& c : channels) {
    const StateSpace m = MinimalChannel(s, c.input, c.output);
    const TransferFunction tf = ToTransferFunction(m, 0, 0);
    const double g = dc(c.output, c.input);
    out.push_back({{"input", Name(s.input_names, c.input, "u")},
                   {"output", Name(s.output_names, c.output, "y")},
                   {"numerator", tf.num.coeffs},
                   {"denominator", tf.den.coeffs},
                   {"text", FormatTransferFunction(tf)},
                   {"order", m.states()},
                   {"zeros", cplx(Zeros(m, 0, 0))},
                   {"poles", cplx(Poles(m))},
                   {"dc_gain", std::isfinite(g) ? nlohmann::json(g)
                                                : nlohmann::json(common::FormatShortest(g))}});
  }
  return out;
}

std::string FormatBodeCsv(const StateSpace& s, std::span<const Channel> channels,
                          std::span<const double> omega) {
  std::vector<Bode> b;
  for (const Channel& c : channels) b.push_back(BodeResponse(s, c.input, c.output, omega));
  std::string out = "omega[rad/s]";
  for (const Channel& c : channels) {
    const std::string n =
        Name(s.input_names, c.input, "u") + "->" + Name(s.output_names, c.output, "y");
    out += "," + n + " |G|[dB]," + n + " arg G[deg]";
  }
  out += "\n";
  for (std::size_t k = 0; k < omega.size(); ++k) {
    out += common::FormatShortest(omega[k]);
    for (const Bode& r : b)
      out += "," + common::FormatShortest(r.magnitude_db[k]) + "," +
             common::FormatShortest(r.phase_deg[k]);
    out += "\n";
  }
  return out;
}

std::string FormatStepCsv(const StateSpace& s, std::span<const Channel> channels, double t_end,
                          double dt, bool impulse) {
  std::map<int, TimeResponse> by_input;
  for (const Channel& c : channels) {
    if (!by_input.count(c.input)) {
      by_input.emplace(c.input, impulse ? ImpulseResponse(s, c.input, t_end, dt)
                                        : StepResponse(s, c.input, t_end, dt));
    }
  }
  std::string out = "t[s]";
  for (const Channel& c : channels) {
    out += "," + Name(s.input_names, c.input, "u") + "->" + Name(s.output_names, c.output, "y") +
           "[" + Unit(s.output_units, c.output) + "]";
  }
  out += "\n";
  const TimeResponse& first = by_input.begin()->second;
  for (std::size_t k = 0; k < first.t.size(); ++k) {
    out += common::FormatShortest(first.t[k]);
    for (const Channel& c : channels)
      out += "," + common::FormatShortest(by_input.at(c.input).y(k, c.output));
    out += "\n";
  }
  return out;
}

}  // namespace twip::io
