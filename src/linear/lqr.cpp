#include "twip/linear/lqr.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>

#include "checks.hpp"
#include "matrix_equations.hpp"
#include "twip/linear/state_space.hpp"

namespace twip::linear {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kEps = std::numeric_limits<double>::epsilon();

using detail::CheckFinite;
using detail::CheckShape;
using detail::CheckSystem;
using detail::Fail;
using detail::Num;
using detail::SizeText;
using detail::SolveLyapunov;
using detail::SolveStein;
using detail::Sym;

double Norm1(const MatrixXd& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); }
// ---------------------------------------------------------------------------------------------
// Argument checks.

void CheckSymmetric(const char* who, const char* name, const MatrixXd& M) {
  const double asym = (M - M.transpose()).norm();
  if (asym > 1e-12 * M.norm()) {
    Fail(std::string(who) + ": " + name + " is not symmetric (||" + name + " - " + name +
         "'||_F / ||" + name + "||_F = " + Num(asym / M.norm()) + ")");
  }
}

// Smallest and largest-magnitude eigenvalue of a symmetric matrix.
std::pair<double, double> EigenRange(const MatrixXd& S) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(Sym(S), Eigen::EigenvaluesOnly);
  const VectorXd& ev = es.eigenvalues();
  return {ev.minCoeff(), ev.cwiseAbs().maxCoeff()};
}

// A Riccati problem with validated, symmetrised weights; N is zero when not given.
struct Problem {
  MatrixXd A, B, Q, R, N;
};

Problem ValidateRiccati(const char* who, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                        const MatrixXd& R, const MatrixXd& N) {
  CheckSystem(who, A, B);
  const Index n = A.rows(), m = B.cols();
  CheckShape(who, "Q", Q, n, n, "states x states");
  CheckShape(who, "R", R, m, m, "inputs x inputs");
  const bool has_n = N.size() != 0;
  if (has_n) CheckShape(who, "N", N, n, m, "states x inputs, or empty for none");
  CheckSymmetric(who, "Q", Q);
  CheckSymmetric(who, "R", R);
  const std::string w(who);
  if (const auto [lo, hi] = EigenRange(Q); lo < -1e-12 * hi) {
    Fail(w + ": Q is not positive semidefinite (smallest eigenvalue " + Num(lo) + ")");
  }
  // Positive definite in floating point: the smallest eigenvalue must not be round-off of the
  // largest, otherwise R^-1 is meaningless.
  if (const auto [lo, hi] = EigenRange(R); !(lo > 10 * static_cast<double>(m) * kEps * hi)) {
    Fail(w + ": R is not positive definite (smallest eigenvalue " + Num(lo) + ")");
  }
  Problem p{A, B, Sym(Q), Sym(R), has_n ? N : MatrixXd::Zero(n, m)};
  if (has_n) {
    MatrixXd W(n + m, n + m);
    W << p.Q, p.N, p.N.transpose(), p.R;
    if (const auto [lo, hi] = EigenRange(W); lo < -1e-12 * hi) {
      Fail(w +
           ": the joint weight [[Q, N], [N', R]] is not positive semidefinite (smallest "
           "eigenvalue " +
           Num(lo) + ")");
    }
  }
  return p;
}

// ---------------------------------------------------------------------------------------------
// Stabilisability: the uncontrollable modes, from an orthogonal controllability staircase (as in
// twip::linear::ControllabilityRank) whose last, unreached block carries exactly them. Orthogonal
// steps keep these eigenvalues accurate, unlike a PBH rank test at computed eigenvalues of A
// (which, at a multiple eigenvalue, are off by eps^(1/k)).
std::vector<Complex> UncontrollableModes(MatrixXd A, MatrixXd B) {
  const VectorXd d = linear::BalancingScale(A);
  A = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
  B = d.cwiseInverse().asDiagonal() * B;
  const double a = A.norm() > 0 ? A.norm() : 1.0;
  const double b = B.norm();
  if (b == 0) return linear::Eigenvalues(A);
  MatrixXd As = A / a;
  B /= b;
  while (As.rows() > 0) {
    const Index n = As.rows();
    Eigen::JacobiSVD<MatrixXd> svd(B, Eigen::ComputeFullU);
    const VectorXd& sv = svd.singularValues();
    Index rho = 0;
    while (rho < sv.size() && sv(rho) > 1e-10) ++rho;
    if (rho == 0) break;
    if (rho == n) return {};
    const MatrixXd& U = svd.matrixU();
    const MatrixXd T = U.transpose() * As * U;
    B = T.bottomLeftCorner(n - rho, rho);
    As = T.bottomRightCorner(n - rho, n - rho);
  }
  std::vector<Complex> modes = linear::Eigenvalues(As);
  for (Complex& z : modes) z *= a;  // undo the time scaling
  return modes;
}

void CheckStabilisable(const char* who, const MatrixXd& A, const MatrixXd& B, bool discrete) {
  const double tol = 1e-9;
  const double a = A.norm();
  for (Complex z : UncontrollableModes(A, B)) {
    // Report round-off-sized parts as 0 (a mode at exactly 0 comes out as +-1e-19 or so).
    const double zero = tol * (a > 0 ? a : 1.0);
    z = {std::abs(z.real()) <= zero ? 0.0 : z.real(), std::abs(z.imag()) <= zero ? 0.0 : z.imag()};
    const bool bad = discrete ? std::abs(z) >= 1 - tol : z.real() >= -tol * a;
    if (bad) {
      Fail(std::string(who) + ": (A, B) is not stabilisable: the uncontrollable mode at " +
           (discrete ? "z = " : "s = ") + Num(z) + " is not asymptotically stable");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Riccati residuals and gains, always in the original (A, B, Q, R, N) form.

struct Evaluated {
  MatrixXd K;      // gain for this X
  MatrixXd Res;    // Riccati residual matrix
  double rel = 0;  // normalised residual (see LqrResult::residual)
};

Evaluated EvaluateContinuous(const Problem& p, const MatrixXd& X) {
  Evaluated e;
  e.K = p.R.llt().solve(p.B.transpose() * X + p.N.transpose());
  const MatrixXd AtX = p.A.transpose() * X;
  const MatrixXd quad = (X * p.B + p.N) * e.K;
  e.Res = Sym(AtX + AtX.transpose() - quad + p.Q);
  const double scale = p.Q.norm() + 2 * AtX.norm() + quad.norm();
  e.rel = scale > 0 ? e.Res.norm() / scale : 0.0;
  return e;
}

Evaluated EvaluateDiscrete(const Problem& p, const MatrixXd& X) {
  Evaluated e;
  const MatrixXd BtX = p.B.transpose() * X;
  e.K = (p.R + BtX * p.B).llt().solve(BtX * p.A + p.N.transpose());
  const MatrixXd AtXA = p.A.transpose() * X * p.A;
  const MatrixXd quad = (BtX * p.A + p.N.transpose()).transpose() * e.K;
  e.Res = Sym(AtXA - X - quad + p.Q);
  const double scale = p.Q.norm() + X.norm() + AtXA.norm() + quad.norm();
  e.rel = scale > 0 ? e.Res.norm() / scale : 0.0;
  return e;
}

// Newton refinement in residual-correction form, X <- X + D with
//   continuous: Ac' D + D Ac = -Res(X),  discrete: D - Ac' D Ac = Res(X),  Ac = A - B K(X),
// while it reduces the residual; stops once a step gains less than a factor 2 (round-off level).
MatrixXd Refine(const Problem& p, MatrixXd X, bool discrete, Evaluated& e) {
  e = discrete ? EvaluateDiscrete(p, X) : EvaluateContinuous(p, X);
  for (int step = 0; step < 20 && e.rel > 0; ++step) {
    const MatrixXd Ac = p.A - p.B * e.K;
    const MatrixXd D = discrete ? SolveStein(Ac, e.Res) : SolveLyapunov(Ac, -e.Res);
    const MatrixXd Xn = Sym(X + D);
    if (!Xn.allFinite()) break;
    const Evaluated en = discrete ? EvaluateDiscrete(p, Xn) : EvaluateContinuous(p, Xn);
    if (!(en.rel < e.rel)) break;
    const bool slow = en.rel > 0.5 * e.rel;
    X = Xn;
    e = en;
    if (slow) break;
  }
  return X;
}

struct Solution {
  MatrixXd X;
  Evaluated e;
  std::vector<Complex> poles;
};

// The problem with the cross term removed: A - B R^-1 N', Q - N R^-1 N', G = B R^-1 B'.
struct Reduced {
  MatrixXd A, Q, G;
};

Reduced Reduce(const Problem& p) {
  const Eigen::LLT<MatrixXd> llt(p.R);
  return {p.A - p.B * llt.solve(p.N.transpose()), Sym(p.Q - p.N * llt.solve(p.N.transpose())),
          Sym(p.B * llt.solve(p.B.transpose()))};
}

[[noreturn]] void FailNoSolution(const char* who, const std::string& why) {
  Fail(std::string(who) + ": no stabilising solution of the Riccati equation: " + why);
}

void CheckClosedLoop(const char* who, const Solution& s, bool discrete) {
  for (const Complex z : s.poles) {
    if (discrete ? !(std::abs(z) < 1) : !(z.real() < 0)) {
      FailNoSolution(
          who, std::string("A - B K keeps a pole at ") + (discrete ? "z = " : "s = ") + Num(z) +
                   (discrete ? " (a mode on the unit circle" : " (a mode on the imaginary axis") +
                   " that Q - N R^-1 N' does not weight?)");
    }
  }
}

Solution Care(const char* who, const Problem& p) {
  CheckStabilisable(who, p.A, p.B, false);
  const Index n = p.A.rows();
  const Reduced r = Reduce(p);
  // Hamiltonian H = [[A, -G], [-Q, -A']]; its stable invariant subspace is range [I; X].
  MatrixXd Z(2 * n, 2 * n);
  Z << r.A, -r.G, -r.Q, -r.A.transpose();
  // Newton iteration for sign(H): Z <- (Z/c + c Z^-1)/2, c = |det Z|^(1/2n) (determinant
  // scaling) until close, then unscaled for clean quadratic convergence.
  bool scaled = true, converged = false;
  double change = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 100 && !converged; ++it) {
    const Eigen::PartialPivLU<MatrixXd> lu(Z);
    if (!(lu.rcond() > 1e-14)) {
      FailNoSolution(who,
                     "the Hamiltonian matrix has eigenvalues on (or numerically at) the "
                     "imaginary axis");
    }
    double c = 1;
    if (scaled) {
      const double log_det = lu.matrixLU().diagonal().cwiseAbs().array().log().sum();
      c = std::exp(log_det / static_cast<double>(2 * n));
    }
    const MatrixXd Zn = 0.5 * (Z / c + c * lu.inverse());
    change = Norm1(Zn - Z) / Norm1(Zn);
    Z = Zn;
    if (change < 1e-2) scaled = false;
    converged = change <= 1e-13;
  }
  // Stagnation at round-off (a few 1e-13) is fine: the Newton steps below finish the job.
  if (!(change <= 1e-8)) {
    FailNoSolution(who,
                   "the sign-function iteration did not converge (Hamiltonian eigenvalues "
                   "near the imaginary axis)");
  }
  // (sign(H) + I) [I; X] = 0: [W12; W22 + I] X = -[W11 + I; W21], least squares.
  MatrixXd M(2 * n, n), rhs(2 * n, n);
  M << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << -(Z.topLeftCorner(n, n) + MatrixXd::Identity(n, n)), -Z.bottomLeftCorner(n, n);
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(M);
  if (qr.rank() < n) FailNoSolution(who, "the stable invariant subspace is not a graph [I; X]");
  Solution s;
  s.X = Refine(p, Sym(qr.solve(rhs)), false, s.e);
  if (!s.X.allFinite() || !s.e.K.allFinite()) FailNoSolution(who, "the iteration diverged");
  s.poles = linear::Eigenvalues(p.A - p.B * s.e.K);
  CheckClosedLoop(who, s, false);
  return s;
}

// Structure-preserving doubling (Chu, Fan, Lin, Wang 2004) for X = A'XA - A'XB(R+B'XB)^-1B'XA + Q
// in the reduced form G = B R^-1 B': H_k -> X quadratically. Returns false if it fails.
bool Sda(const Reduced& r, MatrixXd& X) {
  const Index n = r.A.rows();
  MatrixXd A = r.A, G = r.G, H = r.Q;
  const MatrixXd I = MatrixXd::Identity(n, n);
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<MatrixXd> lu(I + G * H);
    if (!(lu.rcond() > 1e-14)) return false;
    const MatrixXd W_A = lu.solve(A);  // (I + G H)^-1 A
    const MatrixXd W_G = lu.solve(G);  // (I + G H)^-1 G, symmetric
    const MatrixXd Hn = Sym(H + A.transpose() * H * W_A);
    G = Sym(G + A * W_G * A.transpose());
    A = A * W_A;
    if (!Hn.allFinite() || !G.allFinite() || !A.allFinite()) return false;
    const double change = (Hn - H).norm();
    H = Hn;
    if (change <= 1e-14 * H.norm() || A.norm() <= kEps * (1 + H.norm())) break;
  }
  X = H;
  return true;
}

// Hewer's iteration from a stabilising gain K: X solves the Stein equation of the closed loop
// with the cost of u = -K x, then K <- K(X). Converges monotonically to the stabilising solution
// whenever one exists (needs no detectability, unlike SDA).
MatrixXd Hewer(const Problem& p, MatrixXd K) {
  MatrixXd X = MatrixXd::Zero(p.A.rows(), p.A.rows());
  for (int it = 0; it < 200; ++it) {
    const MatrixXd Ac = p.A - p.B * K;
    const MatrixXd NK = p.N * K;
    const MatrixXd Xn = SolveStein(Ac, Sym(p.Q - NK - NK.transpose() + K.transpose() * p.R * K));
    if (!Xn.allFinite()) return Xn;
    const double change = (Xn - X).norm();
    X = Xn;
    K = EvaluateDiscrete(p, X).K;
    if (change <= 1e-14 * X.norm()) break;
  }
  return X;
}

Solution Dare(const char* who, const Problem& p) {
  CheckStabilisable(who, p.A, p.B, true);
  const Index n = p.A.rows();
  const Reduced r = Reduce(p);
  Solution s;
  MatrixXd X0;
  bool ok = Sda(r, X0);
  if (ok) {
    s.X = Refine(p, X0, true, s.e);
    ok = s.X.allFinite() && s.e.K.allFinite();
    if (ok) s.poles = linear::Eigenvalues(p.A - p.B * s.e.K);
    ok = ok &&
         std::all_of(s.poles.begin(), s.poles.end(), [](Complex z) { return std::abs(z) < 1; });
  }
  if (!ok) {
    // SDA converges to the stabilising solution only when Q - N R^-1 N' detects every unstable
    // mode. Otherwise start Hewer's iteration from a gain that is stabilising for sure: the
    // design with the positive definite weight Q + ||Q|| I (+ I if Q = 0).
    Problem pd = p;
    pd.Q += (p.Q.norm() > 0 ? p.Q.norm() : 1.0) * MatrixXd::Identity(n, n);
    MatrixXd Xd;
    if (!Sda(Reduce(pd), Xd)) FailNoSolution(who, "the doubling iteration broke down");
    Evaluated ed;
    Xd = Refine(pd, Xd, true, ed);
    s.X = Hewer(p, ed.K);
    if (!s.X.allFinite()) {
      FailNoSolution(who,
                     "Hewer's iteration from a stabilising gain diverged (a mode on the unit "
                     "circle that Q - N R^-1 N' does not weight?)");
    }
    s.X = Refine(p, s.X, true, s.e);
    s.poles = linear::Eigenvalues(p.A - p.B * s.e.K);
  }
  CheckClosedLoop(who, s, true);
  return s;
}

LqrResult ToResult(Solution s) {
  return {std::move(s.e.K), std::move(s.X), std::move(s.poles), s.e.rel};
}

}  // namespace

Eigen::MatrixXd SolveContinuousAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                   const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                   const Eigen::MatrixXd& N) {
  constexpr const char* kWho = "SolveContinuousAre";
  return Care(kWho, ValidateRiccati(kWho, A, B, Q, R, N)).X;
}

Eigen::MatrixXd SolveDiscreteAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                 const Eigen::MatrixXd& N) {
  constexpr const char* kWho = "SolveDiscreteAre";
  return Dare(kWho, ValidateRiccati(kWho, A, B, Q, R, N)).X;
}

LqrResult Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R, const Eigen::MatrixXd& N) {
  constexpr const char* kWho = "Lqr";
  return ToResult(Care(kWho, ValidateRiccati(kWho, A, B, Q, R, N)));
}

LqrResult Dlqr(const Eigen::MatrixXd& Ad, const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& R, const Eigen::MatrixXd& N) {
  constexpr const char* kWho = "Dlqr";
  return ToResult(Dare(kWho, ValidateRiccati(kWho, Ad, Bd, Q, R, N)));
}

DiscreteSystem DiscretizeZoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt) {
  CheckSystem("DiscretizeZoh", A, B);
  if (!(dt > 0) || !std::isfinite(dt))
    Fail("DiscretizeZoh: dt must be finite and > 0, got " + Num(dt));
  const Index n = A.rows(), m = B.cols();
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * dt;
  M.topRightCorner(n, m) = B * dt;
  const MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m), dt};
}

Augmented AugmentWithIntegrators(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& Ci) {
  CheckSystem("AugmentWithIntegrators", A, B);
  const Index n = A.rows(), m = B.cols(), q = Ci.rows();
  if (q == 0) Fail("AugmentWithIntegrators: Ci has no rows (nothing to integrate)");
  CheckShape("AugmentWithIntegrators", "Ci", Ci, q, n, "integrated outputs x states");
  Augmented out{MatrixXd::Zero(n + q, n + q), MatrixXd::Zero(n + q, m)};
  out.A.topLeftCorner(n, n) = A;
  out.A.bottomLeftCorner(q, n) = Ci;
  out.B.topRows(n) = B;
  return out;
}

}  // namespace twip::linear
