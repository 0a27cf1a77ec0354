#include "twip/linear/state_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

#include "checks.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip::linear {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

using detail::Fail;
void CheckLabels(const std::vector<std::string>& labels, Index count, const char* what,
                 bool unique) {
  if (!labels.empty() && static_cast<Index>(labels.size()) != count) {
    Fail(std::string("StateSpace: ") + what + " has " + std::to_string(labels.size()) +
         " entries, expected 0 or " + std::to_string(count));
  }
  if (!unique) return;
  std::set<std::string_view> seen;
  for (const std::string& name : labels) {
    if (!seen.insert(name).second)
      Fail(std::string("StateSpace: duplicate name '") + name + "' in " + what);
  }
}

int FindName(const std::vector<std::string>& names, std::string_view name, const char* what) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  std::string message = std::string("no ") + what + " named '" + std::string(name) + "'; ";
  if (names.empty()) {
    message += std::string("the system's ") + what + "s are unnamed";
  } else {
    message += std::string("valid ") + what + "s: ";
    for (std::size_t i = 0; i < names.size(); ++i) message += (i ? ", " : "") + names[i];
  }
  Fail(message);
}

void CheckChannel(const StateSpace& sys, int input, int output) {
  sys.Validate();
  if (input < 0 || input >= sys.inputs()) {
    Fail("input index " + std::to_string(input) + " out of range [0, " +
         std::to_string(sys.inputs()) + ")");
  }
  if (output < 0 || output >= sys.outputs()) {
    Fail("output index " + std::to_string(output) + " out of range [0, " +
         std::to_string(sys.outputs()) + ")");
  }
}

void CheckTolerance(double tol, const char* what) {
  if (!(tol >= 0) || !std::isfinite(tol)) Fail(std::string(what) + " must be finite and >= 0");
}

// D^-1 M D for the scale vector d (exact: d holds powers of 2).
MatrixXd Similar(const MatrixXd& M, const VectorXd& d) {
  return d.cwiseInverse().asDiagonal() * M * d.asDiagonal();
}

bool ComplexLess(const Complex& a, const Complex& b) {
  return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag());
}

// Orthogonal controllability staircase of (A, B): sum of the ranks of the successive blocks.
int StaircaseRank(MatrixXd A, MatrixXd B, double rtol) {
  CheckTolerance(rtol, "rtol");
  if (A.rows() == 0) return 0;
  const VectorXd d = BalancingScale(A);
  A = Similar(A, d);
  B = d.cwiseInverse().asDiagonal() * B;
  // Ranks are unchanged by scaling A (time scale) and B (input scale): make both O(1) so that
  // rtol is a relative tolerance.
  if (const double a = A.norm(); a > 0) A /= a;
  const double b = B.norm();
  if (b == 0) return 0;
  B /= b;
  int rank = 0;
  while (B.cols() > 0) {
    const Index n = A.rows();
    Eigen::JacobiSVD<MatrixXd> svd(B, Eigen::ComputeFullU);
    const VectorXd& sv = svd.singularValues();
    Index rho = 0;
    while (rho < sv.size() && sv(rho) > rtol) ++rho;
    if (rho == 0) break;
    rank += static_cast<int>(rho);
    if (rho == n) break;
    // In the basis U the reached subspace is the first rho coordinates; the next directions
    // reached are those A maps into the rest.
    const MatrixXd& U = svd.matrixU();
    const MatrixXd T = U.transpose() * A * U;
    B = T.bottomLeftCorner(n - rho, rho);
    A = T.bottomRightCorner(n - rho, n - rho);
  }
  return rank;
}

}  // namespace

void StateSpace::Validate() const {
  const Index n = A.rows();
  if (A.cols() != n) Fail("StateSpace: A is " + detail::SizeText(A) + ", must be square");
  if (B.rows() != n)
    Fail("StateSpace: B is " + detail::SizeText(B) + ", needs " + std::to_string(n) +
         " rows (states)");
  if (C.cols() != n)
    Fail("StateSpace: C is " + detail::SizeText(C) + ", needs " + std::to_string(n) +
         " columns (states)");
  if (D.rows() != C.rows() || D.cols() != B.cols()) {
    Fail("StateSpace: D is " + detail::SizeText(D) + ", needs " + std::to_string(C.rows()) + "x" +
         std::to_string(B.cols()) + " (outputs x inputs)");
  }
  if (!A.allFinite() || !B.allFinite() || !C.allFinite() || !D.allFinite()) {
    Fail("StateSpace: A, B, C and D must be finite");
  }
  CheckLabels(state_names, n, "state_names", true);
  CheckLabels(input_names, B.cols(), "input_names", true);
  CheckLabels(output_names, C.rows(), "output_names", true);
  CheckLabels(state_units, n, "state_units", false);
  CheckLabels(input_units, B.cols(), "input_units", false);
  CheckLabels(output_units, C.rows(), "output_units", false);
}

int InputIndex(const StateSpace& sys, std::string_view name) {
  sys.Validate();
  return FindName(sys.input_names, name, "input");
}

int OutputIndex(const StateSpace& sys, std::string_view name) {
  sys.Validate();
  return FindName(sys.output_names, name, "output");
}

StateSpace SubSystem(const StateSpace& sys, std::span<const int> inputs,
                     std::span<const int> outputs) {
  sys.Validate();
  for (int i : inputs) {
    if (i < 0 || i >= sys.inputs())
      Fail("SubSystem: input index " + std::to_string(i) + " out of range");
  }
  for (int o : outputs) {
    if (o < 0 || o >= sys.outputs())
      Fail("SubSystem: output index " + std::to_string(o) + " out of range");
  }
  const auto ni = static_cast<Index>(inputs.size());
  const auto no = static_cast<Index>(outputs.size());
  StateSpace r;
  r.A = sys.A;
  r.B.resize(sys.states(), ni);
  r.C.resize(no, sys.states());
  r.D.resize(no, ni);
  for (Index k = 0; k < ni; ++k) r.B.col(k) = sys.B.col(inputs[k]);
  for (Index j = 0; j < no; ++j) {
    r.C.row(j) = sys.C.row(outputs[j]);
    for (Index k = 0; k < ni; ++k) r.D(j, k) = sys.D(outputs[j], inputs[k]);
  }
  r.state_names = sys.state_names;
  r.state_units = sys.state_units;
  auto pick = [](const std::vector<std::string>& from, std::span<const int> idx) {
    std::vector<std::string> to;
    if (from.empty()) return to;
    for (int i : idx) to.push_back(from[i]);
    return to;
  };
  r.input_names = pick(sys.input_names, inputs);
  r.input_units = pick(sys.input_units, inputs);
  r.output_names = pick(sys.output_names, outputs);
  r.output_units = pick(sys.output_units, outputs);
  r.Validate();  // a repeated index would duplicate a name
  return r;
}

// Parlett-Reinsch as in EISPACK balanc / LAPACK dgebal (scaling only, no permutations).
Eigen::VectorXd BalancingScale(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols()) Fail("BalancingScale: matrix must be square");
  const Index n = M.rows();
  MatrixXd A = M;
  VectorXd d = VectorXd::Ones(n);
  constexpr double kRadix = 2.0;
  constexpr double kLimit = 0x1p200;  // keeps the scale far from overflow for absurd inputs
  bool converged = false;
  // Converges in a few sweeps; the cap only guards against cycling.
  for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
    converged = true;
    for (Index i = 0; i < n; ++i) {
      double c = 0, r = 0;
      for (Index j = 0; j < n; ++j) {
        if (j == i) continue;
        c += std::abs(A(j, i));
        r += std::abs(A(i, j));
      }
      if (c == 0 || r == 0) continue;
      const double s = c + r;
      double f = 1;
      while (c < r / kRadix && f < kLimit) {
        f *= kRadix;
        c *= kRadix * kRadix;
      }
      while (c >= r * kRadix && f > 1 / kLimit) {
        f /= kRadix;
        c /= kRadix * kRadix;
      }
      if ((c + r) / f < 0.95 * s) {
        converged = false;
        d(i) *= f;
        A.row(i) /= f;
        A.col(i) *= f;
      }
    }
  }
  return d;
}

std::vector<Complex> Eigenvalues(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols()) Fail("Eigenvalues: matrix must be square");
  if (!M.allFinite()) Fail("Eigenvalues: matrix must be finite");
  if (M.rows() == 0) return {};
  Eigen::EigenSolver<MatrixXd> es(Similar(M, BalancingScale(M)), false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("Eigenvalues: QR iteration did not converge");
  std::vector<Complex> ev(es.eigenvalues().begin(), es.eigenvalues().end());
  std::sort(ev.begin(), ev.end(), ComplexLess);
  return ev;
}

std::vector<Complex> Poles(const StateSpace& sys) {
  sys.Validate();
  return Eigenvalues(sys.A);
}

double MarkovParameter(const StateSpace& sys, int input, int output, int k) {
  CheckChannel(sys, input, output);
  if (k < 0) Fail("MarkovParameter: k must be >= 0");
  if (k == 0) return sys.D(output, input);
  VectorXd v = sys.B.col(input);
  for (int i = 1; i < k; ++i) v = sys.A * v;
  return sys.C.row(output).dot(v);
}

ChannelZeros AnalyzeChannel(const StateSpace& sys, int input, int output, double zero_tol) {
  CheckChannel(sys, input, output);
  CheckTolerance(zero_tol, "zero_tol");
  ChannelZeros out;
  const VectorXd scale = BalancingScale(sys.A);
  MatrixXd A = Similar(sys.A, scale);
  VectorXd b = scale.cwiseInverse().asDiagonal() * sys.B.col(input);
  Eigen::RowVectorXd c = sys.C.row(output) * scale.asDiagonal();
  double d = sys.D(output, input);
  double gain = 1;  // product of the rho's
  int r = 0;
  bool d_is_zero = (d == 0);  // the original D is data: exact test
  while (d_is_zero) {
    const Index n = A.rows();
    if (n == 0 || c.norm() == 0 || b.norm() == 0) return out;  // identically zero channel
    // Orthogonal U whose last column is c^T / rho (Householder), so that c U = [0 ... 0 rho].
    const Eigen::HouseholderQR<MatrixXd> qr(c.transpose());
    const MatrixXd Q = qr.householderQ();
    MatrixXd U(n, n);
    U.leftCols(n - 1) = Q.rightCols(n - 1);
    U.col(n - 1) = Q.col(0);
    const double rho = c.dot(Q.col(0));
    const MatrixXd At = U.transpose() * A * U;
    const VectorXd bt = U.transpose() * b;
    const double b_norm = b.norm();
    const double a_norm = A.norm();
    c = At.bottomLeftCorner(1, n - 1);
    d = bt(n - 1);
    A = At.topLeftCorner(n - 1, n - 1);
    b = bt.head(n - 1);
    gain *= rho;
    ++r;
    d_is_zero = std::abs(d) <= zero_tol * b_norm;                // d: b's component along the old c
    if (d_is_zero && c.norm() <= zero_tol * a_norm) return out;  // y^(r) = 0 on the manifold
  }
  out.relative_degree = r;
  out.leading_coefficient = gain * d;

  const Index m = A.rows();  // n - r finite zeros
  if (m == 0) return out;
  // The zeros do not change when b and c are scaled (d with them): bring both to |A|.
  const double target = A.norm() > 0 ? A.norm() : 1.0;
  if (const double nb = b.norm(); nb > 0) {
    b *= target / nb;
    d *= target / nb;
  }
  if (const double nc = c.norm(); nc > 0) {
    c *= target / nc;
    d *= target / nc;
  }
  MatrixXd M(m + 1, m + 1), N = MatrixXd::Zero(m + 1, m + 1);
  M << A, b, c, d;
  N.topLeftCorner(m, m).setIdentity();
  Eigen::GeneralizedEigenSolver<MatrixXd> qz;
  qz.compute(M, N, false);
  if (qz.info() != Eigen::Success) throw std::runtime_error("Zeros: QZ iteration did not converge");
  const Eigen::VectorXcd alpha = qz.alphas();
  const VectorXd beta = qz.betas();
  // Drop the one infinite eigenvalue: the largest |alpha/beta| (beta = 0 counts as infinite).
  auto modulus = [&](Index i) {
    return beta(i) == 0 ? std::numeric_limits<double>::infinity()
                        : std::abs(alpha(i)) / std::abs(beta(i));
  };
  Index infinite = 0;
  for (Index i = 1; i <= m; ++i) {
    if (modulus(i) > modulus(infinite)) infinite = i;
  }
  for (Index i = 0; i <= m; ++i) {
    if (i != infinite) out.zeros.push_back(alpha(i) / beta(i));
  }
  std::sort(out.zeros.begin(), out.zeros.end(), ComplexLess);
  return out;
}

int RelativeDegree(const StateSpace& sys, int input, int output, double zero_tol) {
  return AnalyzeChannel(sys, input, output, zero_tol).relative_degree;
}

std::vector<Complex> Zeros(const StateSpace& sys, int input, int output, double zero_tol) {
  return AnalyzeChannel(sys, input, output, zero_tol).zeros;
}

int ControllabilityRank(const StateSpace& sys, double rtol) {
  sys.Validate();
  return StaircaseRank(sys.A, sys.B, rtol);
}

int ObservabilityRank(const StateSpace& sys, double rtol) {
  sys.Validate();
  return StaircaseRank(sys.A.transpose(), sys.C.transpose(), rtol);
}

Eigen::MatrixXcd FrequencyResponse(const StateSpace& sys, Complex s) {
  sys.Validate();
  if (sys.states() == 0) return sys.D.cast<Complex>();
  Eigen::MatrixXcd M = -sys.A.cast<Complex>();
  M.diagonal().array() += s;
  const Eigen::MatrixXcd X = M.partialPivLu().solve(sys.B.cast<Complex>());
  return sys.C.cast<Complex>() * X + sys.D.cast<Complex>();
}

Eigen::MatrixXd DcGain(const StateSpace& sys, double zero_tol) {
  sys.Validate();
  CheckTolerance(zero_tol, "zero_tol");
  if (sys.states() == 0) return sys.D;
  const Polynomial den = CharacteristicPolynomial(sys, zero_tol);
  if (den.coeffs.back() != 0) return sys.D - sys.C * sys.A.partialPivLu().solve(sys.B);

  // A singular: per channel, the limit s -> 0+ of num/den from their lowest-order terms.
  auto lowest = [](const Polynomial& p) {  // (power, coefficient) of the lowest nonzero term
    const auto size = static_cast<int>(p.coeffs.size());
    for (int k = size - 1; k >= 0; --k) {
      if (p.coeffs[k] != 0) return std::pair{size - 1 - k, p.coeffs[k]};
    }
    return std::pair{-1, 0.0};
  };
  MatrixXd G(sys.outputs(), sys.inputs());
  for (int o = 0; o < sys.outputs(); ++o) {
    for (int i = 0; i < sys.inputs(); ++i) {
      const TransferFunction tf = ToTransferFunction(sys, i, o, zero_tol);
      const auto [p, a] = lowest(tf.num);
      const auto [q, b] = lowest(tf.den);
      if (p < 0 || p > q) {
        G(o, i) = 0;
      } else if (p == q) {
        G(o, i) = a / b;
      } else {
        G(o, i) = std::copysign(std::numeric_limits<double>::infinity(), a / b);
      }
    }
  }
  return G;
}

}  // namespace twip::linear
