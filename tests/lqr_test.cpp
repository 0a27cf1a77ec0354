// Checks of the linear-control design library against closed forms and independent identities:
// Riccati equations, LQR gains, zero-order hold, pole placement, integral action, bad inputs,
// and the robot's upright balance.
#include "twip/linear/lqr.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "support/numbers.hpp"
#include "support/robots.hpp"
#include "twip/linear/linearize.hpp"
#include "twip/linear/state_space.hpp"
#include "twip/linear/transfer_function.hpp"

namespace twip::control {
using namespace ::twip::linear;  // the Riccati, ZOH and placement tools under test
namespace {

using namespace twip::test;

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd M1(double v) { return MatrixXd::Constant(1, 1, v); }

MatrixXd Randn(int rows, int cols, std::mt19937& gen) {
  std::normal_distribution<double> normal(0, 1);
  MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) M(i, j) = normal(gen);
  return M;
}

double SpectralRadius(const MatrixXd& A) {
  double rho = 0;
  for (const Complex z : linear::Eigenvalues(A)) rho = std::max(rho, std::abs(z));
  return rho;
}

// Residuals recomputed here from the equations as written in the header, independently of the
// library's own evaluation, relative to ||X||_F as the brief defines them.
double CareResidualOverX(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                         const MatrixXd& N, const MatrixXd& X) {
  const MatrixXd XBN = X * B + N;
  const MatrixXd Res = A.transpose() * X + X * A - XBN * R.inverse() * XBN.transpose() + Q;
  return Res.norm() / X.norm();
}

double DareResidualOverX(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                         const MatrixXd& N, const MatrixXd& X) {
  const MatrixXd AXBN = A.transpose() * X * B + N;
  const MatrixXd Res = A.transpose() * X * A -
                       AXBN * (R + B.transpose() * X * B).inverse() * AXBN.transpose() + Q - X;
  return Res.norm() / X.norm();
}

// ---------------------------------------------------------------------------------------------
// Continuous Riccati equation: closed forms.

// Double integrator p'' = u, Q = diag(q1, q2), R = r. Writing X = [[x1, x2], [x2, x3]], the CARE
// entries are (1,1): q1 - x2^2/r = 0, (1,2): x1 - x2 x3/r = 0, (2,2): 2 x2 + q2 - x3^2/r = 0, so
// x2 = sqrt(q1 r), x3 = sqrt(r (q2 + 2 x2)), x1 = x2 x3 / r and K = [x2, x3]/r =
// [sqrt(q1/r), sqrt(q2/r + 2 sqrt(q1/r))]. The solver refines to round-off, so 1e-12 relative.
TEST(Lqr, DoubleIntegratorMatchesClosedForm) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  struct Weights {
    double q1, q2, r;
  };
  for (const Weights w :
       {Weights{1, 1, 1}, Weights{10, 0.5, 0.1}, Weights{1, 0, 1}, Weights{0.01, 100, 3}}) {
    SCOPED_TRACE("q1=" + std::to_string(w.q1) + " q2=" + std::to_string(w.q2) +
                 " r=" + std::to_string(w.r));
    const double x2 = std::sqrt(w.q1 * w.r);
    const double x3 = std::sqrt(w.r * (w.q2 + 2 * x2));
    MatrixXd X(2, 2), K(1, 2);
    X << x2 * x3 / w.r, x2, x2, x3;
    K << std::sqrt(w.q1 / w.r), std::sqrt(w.q2 / w.r + 2 * std::sqrt(w.q1 / w.r));
    const LqrResult res =
        Lqr(A, B, Eigen::Vector2d(w.q1, w.q2).asDiagonal().toDenseMatrix(), M1(w.r));
    EXPECT_LT(RelErr(res.X, X), 1e-12);
    EXPECT_LT(RelErr(res.K, K), 1e-12);
    EXPECT_LT(res.residual, 1e-14);
    // Closed loop s^2 + k2 s + k1: poles sum to -k2 and multiply to k1.
    ASSERT_EQ(res.closed_loop_poles.size(), 2u);
    const Complex sum = res.closed_loop_poles[0] + res.closed_loop_poles[1];
    const Complex prod = res.closed_loop_poles[0] * res.closed_loop_poles[1];
    EXPECT_NEAR(sum.real(), -K(1), 1e-12 * K(1));
    EXPECT_NEAR(prod.real(), K(0), 1e-12 * K(0));
    EXPECT_LT(RelErr(SolveContinuousAre(
                         A, B, Eigen::Vector2d(w.q1, w.q2).asDiagonal().toDenseMatrix(), M1(w.r)),
                     X),
              1e-12);
  }
}

// Scalar CARE 2 a x - b^2 x^2 / r + q = 0: the stabilising root is
// x = (a r + sqrt(a^2 r^2 + b^2 q r)) / b^2 (closed loop a - b^2 x / r = -sqrt(a^2 + b^2 q / r)).
// With q = 0 and a > 0 the mode is unobserved but unstable: x = 2 a r / b^2 mirrors it to -a.
// With q = 0 and a < 0, x = 0.
TEST(Lqr, ScalarCareMatchesClosedForm) {
  const double b = 1.5, r = 0.5;
  for (const double a : {-2.0, 0.0, 3.0}) {
    for (const double q : {2.0, 0.0}) {
      if (a == 0 && q == 0) continue;  // no stabilising solution; tested below
      SCOPED_TRACE("a=" + std::to_string(a) + " q=" + std::to_string(q));
      const double x = (a * r + std::sqrt(a * a * r * r + b * b * q * r)) / (b * b);
      const LqrResult res = Lqr(M1(a), M1(b), M1(q), M1(r));
      EXPECT_NEAR(res.X(0, 0), x, 1e-13 * std::max(1.0, x));
      EXPECT_NEAR(res.K(0, 0), b * x / r, 1e-13 * std::max(1.0, b * x / r));
      EXPECT_NEAR(res.closed_loop_poles[0].real(), -std::sqrt(a * a + b * b * q / r), 1e-12 * 3);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Discrete Riccati equation: closed forms.

// Scalar DARE x = a^2 x - a^2 b^2 x^2 / (r + b^2 x) + q = a^2 r x / (r + b^2 x) + q. Times
// (r + b^2 x): b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0. For q > 0 the roots have product
// -q r / b^2 < 0: the stabilising one is the positive root
// x = (-(r - a^2 r - q b^2) + sqrt((r - a^2 r - q b^2)^2 + 4 b^2 q r)) / (2 b^2).
// With q = 0, |a| > 1: x = r (a^2 - 1) / b^2 and the closed loop a r / (r + b^2 x) = 1/a
// (the unstable mode mirrored into the unit circle). Refined to round-off: 1e-13 relative.
TEST(Dlqr, ScalarDareMatchesClosedForm) {
  const double b = 0.8, r = 0.5;
  for (const double a : {0.5, 1.0, 1.7, -2.5}) {
    SCOPED_TRACE("a=" + std::to_string(a));
    const double q = 2;
    const double c = r - a * a * r - q * b * b;
    const double x = (-c + std::sqrt(c * c + 4 * b * b * q * r)) / (2 * b * b);
    const LqrResult res = Dlqr(M1(a), M1(b), M1(q), M1(r));
    EXPECT_NEAR(res.X(0, 0), x, 1e-13 * x);
    const double k = b * x * a / (r + b * b * x);
    EXPECT_NEAR(res.K(0, 0), k, 1e-13 * std::abs(k));
    EXPECT_NEAR(res.closed_loop_poles[0].real(), a - b * k, 1e-13);
    EXPECT_NEAR(SolveDiscreteAre(M1(a), M1(b), M1(q), M1(r))(0, 0), x, 1e-13 * x);
  }
  // q = 0: the doubling algorithm alone would return the non-stabilising x = 0 (the unstable mode
  // is unobserved); the library must still find the stabilising root.
  for (const double a : {2.0, -1.25}) {
    SCOPED_TRACE("q=0, a=" + std::to_string(a));
    const double x = r * (a * a - 1) / (b * b);
    const LqrResult res = Dlqr(M1(a), M1(b), M1(0), M1(r));
    EXPECT_NEAR(res.X(0, 0), x, 1e-12 * x);
    EXPECT_NEAR(res.closed_loop_poles[0].real(), 1 / a, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Random systems: residual and stability (no closed form; the residual is the defining
// property). A is made unstable for sure (continuous: trace(A) = 1 > 0, so some Re(lambda) > 0;
// discrete: spectral radius 1.3). Q = C'C is singular (rank about n/2), R is dense PD.
TEST(Lqr, RandomSystemsHaveSmallResidualAndStableClosedLoop) {
  std::mt19937 gen(20240611);
  for (const int n : {2, 3, 5, 8, 12}) {
    for (const int m : {1, 2, 3}) {
      SCOPED_TRACE("n=" + std::to_string(n) + " m=" + std::to_string(m));
      MatrixXd A = Randn(n, n, gen);
      A(0, 0) -= A.trace() - 1;
      const MatrixXd B = Randn(n, m, gen);
      const MatrixXd C = Randn(std::max(1, n / 2), n, gen);
      const MatrixXd Q = C.transpose() * C;
      const MatrixXd Rm = Randn(m, m, gen);
      const MatrixXd R = Rm * Rm.transpose() + MatrixXd::Identity(m, m);
      const LqrResult res = Lqr(A, B, Q, R);
      EXPECT_LT(res.residual, 1e-13);
      EXPECT_LT(CareResidualOverX(A, B, Q, R, MatrixXd::Zero(n, m), res.X), 1e-10);
      for (const Complex z : res.closed_loop_poles) EXPECT_LT(z.real(), 0);
      // X is the cost-to-go: symmetric positive semidefinite.
      EXPECT_EQ((res.X - res.X.transpose()).norm(), 0);
      EXPECT_GE(Eigen::SelfAdjointEigenSolver<MatrixXd>(res.X).eigenvalues().minCoeff(),
                -1e-12 * res.X.norm());
    }
  }
}

TEST(Dlqr, RandomSystemsHaveSmallResidualAndStableClosedLoop) {
  std::mt19937 gen(7);
  for (const int n : {2, 3, 5, 8, 12}) {
    for (const int m : {1, 2, 3}) {
      SCOPED_TRACE("n=" + std::to_string(n) + " m=" + std::to_string(m));
      MatrixXd A = Randn(n, n, gen);
      A *= 1.3 / SpectralRadius(A);
      const MatrixXd B = Randn(n, m, gen);
      const MatrixXd C = Randn(std::max(1, n / 2), n, gen);
      const MatrixXd Q = C.transpose() * C;
      const MatrixXd Rm = Randn(m, m, gen);
      const MatrixXd R = Rm * Rm.transpose() + MatrixXd::Identity(m, m);
      const LqrResult res = Dlqr(A, B, Q, R);
      EXPECT_LT(res.residual, 1e-13);
      EXPECT_LT(DareResidualOverX(A, B, Q, R, MatrixXd::Zero(n, m), res.X), 1e-10);
      for (const Complex z : res.closed_loop_poles) EXPECT_LT(std::abs(z), 1);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Cross term. Substituting u = v - R^-1 N' x turns x'Qx + 2x'Nu + u'Ru into
// x'(Q - N R^-1 N')x + v'Rv and A into A - B R^-1 N' (the same in discrete time), so both
// problems have the same X and K_N = K_0 + R^-1 N'. [[Q, N], [N', R]] = W W' is PSD by
// construction. Agreement to 1e-10 relative: two different Riccati solves, each refined to
// round-off, with conditioning well below 1e3.
TEST(Lqr, CrossTermEqualsTransformedProblem) {
  std::mt19937 gen(99);
  const int n = 6, m = 2;
  for (const bool discrete : {false, true}) {
    SCOPED_TRACE(discrete ? "discrete" : "continuous");
    MatrixXd A = Randn(n, n, gen);
    if (discrete) A *= 1.1 / SpectralRadius(A);
    const MatrixXd B = Randn(n, m, gen);
    const MatrixXd Wf = Randn(n + m, n + m, gen);
    const MatrixXd W = Wf * Wf.transpose();
    const MatrixXd Q = W.topLeftCorner(n, n), N = W.topRightCorner(n, m);
    const MatrixXd R = W.bottomRightCorner(m, m) + MatrixXd::Identity(m, m);
    const MatrixXd RiNt = R.inverse() * N.transpose();
    const MatrixXd At = A - B * RiNt;
    MatrixXd Qt = Q - N * RiNt;
    Qt = 0.5 * (Qt + Qt.transpose());
    const LqrResult with_n = discrete ? Dlqr(A, B, Q, R, N) : Lqr(A, B, Q, R, N);
    const LqrResult reduced = discrete ? Dlqr(At, B, Qt, R) : Lqr(At, B, Qt, R);
    EXPECT_LT(RelErr(with_n.X, reduced.X), 1e-10);
    EXPECT_LT(RelErr(with_n.K, reduced.K + RiNt), 1e-10);
    EXPECT_LT(with_n.residual, 1e-13);
    EXPECT_LT(discrete ? DareResidualOverX(A, B, Q, R, N, with_n.X)
                       : CareResidualOverX(A, B, Q, R, N, with_n.X),
              1e-10);
  }
}

// ---------------------------------------------------------------------------------------------
// Zero-order hold: closed forms. Double integrator: exp([[0,1,0],[0,0,1],[0,0,0]] dt) is
// I + M dt + M^2 dt^2/2 (M nilpotent), so Ad = [[1, dt], [0, 1]], Bd = [dt^2/2; dt]. Scalar:
// Ad = e^(a dt), Bd = (e^(a dt) - 1)/a b. Pade to full precision: 1e-14 relative.
TEST(DiscretizeZoh, MatchesClosedForms) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (const double dt : {1e-3, 0.01, 0.5, 2.0}) {
    const DiscreteSystem d = DiscretizeZoh(A, B, dt);
    MatrixXd Ad(2, 2), Bd(2, 1);
    Ad << 1, dt, 0, 1;
    Bd << dt * dt / 2, dt;
    EXPECT_LT(RelErr(d.Ad, Ad), 1e-14);
    EXPECT_LT(RelErr(d.Bd, Bd), 1e-14);
    EXPECT_EQ(d.dt, dt);
  }
  for (const double a : {-3.0, 0.7}) {
    const double b = 2.5, dt = 0.1;
    const DiscreteSystem d = DiscretizeZoh(M1(a), M1(b), dt);
    EXPECT_NEAR(d.Ad(0, 0), std::exp(a * dt), 1e-14 * std::exp(a * dt));
    const double bd = std::expm1(a * dt) / a * b;
    EXPECT_NEAR(d.Bd(0, 0), bd, 1e-14 * std::abs(bd));
  }
}

// As dt -> 0 the sampled problem (Ad, Bd, Q dt, R dt) approaches the continuous one: X_d -> X_c
// and K_d -> K_c with an O(dt) error (Ad = I + A dt + O(dt^2), Bd = B dt + O(dt^2)). Checked on
// the double integrator, Q = I, R = 1: the error falls by a factor 2 +- 10% per halving of dt.
TEST(Dlqr, ApproachesLqrAsDtShrinksAtFirstOrder) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = M1(1);
  const LqrResult c = Lqr(A, B, Q, R);
  std::vector<double> err;
  for (const double dt : {0.02, 0.01, 0.005, 0.0025}) {
    const DiscreteSystem d = DiscretizeZoh(A, B, dt);
    const LqrResult dl = Dlqr(d.Ad, d.Bd, Q * dt, R * dt);
    EXPECT_LT(dl.residual, 1e-13);
    err.push_back(RelErr(dl.K, c.K));
    EXPECT_LT(RelErr(dl.X, c.X), 2 * dt);
  }
  EXPECT_LT(err.back(), 5e-3);
  for (std::size_t i = 1; i < err.size(); ++i) {
    EXPECT_NEAR(err[i - 1] / err[i], 2.0, 0.2) << "dt halving " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Pole placement.

// Max distance of each requested pole to the nearest achieved one, relative to the largest |pole|.
double PoleError(const MatrixXd& Acl, const std::vector<Complex>& want) {
  const std::vector<Complex> got = linear::Eigenvalues(Acl);
  double scale = 0, worst = 0;
  for (const Complex z : want) scale = std::max(scale, std::abs(z));
  for (const Complex z : want) {
    double best = 1e300;
    for (const Complex g : got) best = std::min(best, std::abs(g - z));
    worst = std::max(worst, best);
  }
  return worst / scale;
}

// SISO companion form A = [[0, 1], [-a0, -a1]], b = [0; 1]:
// A - b K = [[0, 1], [-a0 - k1, -a1 - k2]] has char. polynomial s^2 + (a1 + k2) s + (a0 + k1),
// so K = [c0 - a0, c1 - a1] for the target s^2 + c1 s + c0. K is unique for one input: 1e-12
// relative.
TEST(PlacePoles, SisoCompanionFormMatchesClosedForm) {
  const double a0 = -2, a1 = 0.5;  // unstable
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, -a0, -a1;
  B << 0, 1;
  struct Case {
    std::vector<Complex> poles;
    double c1, c0;
  };
  for (const Case& c : {Case{{{-2, 1}, {-2, -1}}, 4, 5}, Case{{-1, -3}, 4, 3},
                        Case{{-2, -2}, 4, 4}}) {  // the last: a double pole (Jordan chain)
    const MatrixXd K = PlacePoles(A, B, c.poles);
    ASSERT_EQ(K.rows(), 1);
    ASSERT_EQ(K.cols(), 2);
    EXPECT_NEAR(K(0, 0), c.c0 - a0, 1e-12 * 5);
    EXPECT_NEAR(K(0, 1), c.c1 - a1, 1e-12 * 5);
  }
}

// SISO, general 2x2: Ackermann's formula K = [0 1] C^-1 p(A), C = [b, A b], p the target
// polynomial, written out by hand: for C = [[c11, c12], [c21, c22]], [0 1] C^-1 =
// [-c21, c11] / det C.
TEST(PlacePoles, SisoGeneralMatchesAckermann) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 2, 3, 4;
  B << 1, -0.5;
  const double c1 = 3, c0 = 2.5;  // poles -1.5 +- 0.5i
  const MatrixXd AB = A * B;
  const double c11 = B(0), c21 = B(1), c12 = AB(0), c22 = AB(1);
  const double det = c11 * c22 - c12 * c21;
  Eigen::RowVector2d last(-c21 / det, c11 / det);
  const MatrixXd pA = A * A + c1 * A + c0 * MatrixXd::Identity(2, 2);
  const MatrixXd K_ack = last * pA;
  const MatrixXd K = PlacePoles(A, B, {{-1.5, 0.5}, {-1.5, -0.5}});
  EXPECT_LT(RelErr(K, K_ack), 1e-12);
}

// MIMO random systems: the achieved poles equal the requested ones to 1e-8 relative (the
// placement is well conditioned: distinct poles, the best-conditioned eigenvector matrix kept),
// including a pole that equals an eigenvalue of A (needs the preliminary feedback), and results
// repeat exactly (deterministic).
TEST(PlacePoles, MimoRandomSystemsAchieveRequestedPoles) {
  std::mt19937 gen(5);
  struct Case {
    int n, m;
    std::vector<Complex> poles;
  };
  const std::vector<Case> cases = {
      {3, 2, {-1, -2, -3}},
      {6, 2, {{-1, 2}, {-1, -2}, -0.5, -3, {-2, 0.5}, {-2, -0.5}}},
      {9, 3, {-1, -1.5, -2, -2.5, -3, {-0.7, 1}, {-0.7, -1}, {-4, 3}, {-4, -3}}},
      {5, 1, {-1, -2, -3, {-1, 1}, {-1, -1}}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE("n=" + std::to_string(c.n) + " m=" + std::to_string(c.m));
    const MatrixXd A = Randn(c.n, c.n, gen), B = Randn(c.n, c.m, gen);
    const MatrixXd K = PlacePoles(A, B, c.poles);
    EXPECT_LT(PoleError(A - B * K, c.poles), 1e-8);
    EXPECT_EQ(PlacePoles(A, B, c.poles), K);  // bit-identical on a repeat
  }
  // A requested pole at an open-loop eigenvalue (-1): the Sylvester equation with K0 = 0 is
  // singular there.
  MatrixXd A = Eigen::Vector3d(-1, 2, 3).asDiagonal();
  const MatrixXd B = Randn(3, 2, gen);
  const std::vector<Complex> poles = {-1, -4, -5};
  EXPECT_LT(PoleError(A - B * PlacePoles(A, B, poles), poles), 1e-8);
}

// A 4-fold pole with 2 inputs (two Jordan chains of length 2). The eigenvalues of such a
// closed loop are sensitive (~sqrt(eps)), so check the characteristic polynomial instead:
// (s + 1)^4 = s^4 + 4 s^3 + 6 s^2 + 4 s + 1, coefficients to 1e-9.
TEST(PlacePoles, RepeatedPoleGivesExactCharacteristicPolynomial) {
  std::mt19937 gen(11);
  const MatrixXd A = Randn(4, 4, gen), B = Randn(4, 2, gen);
  const MatrixXd K = PlacePoles(A, B, {-1, -1, -1, -1});
  linear::StateSpace s;
  s.A = A - B * K;
  s.B = MatrixXd::Zero(4, 1);
  s.C = MatrixXd::Zero(1, 4);
  s.D = MatrixXd::Zero(1, 1);
  const linear::Polynomial p = linear::CharacteristicPolynomial(s, 0);
  const std::vector<double> want = {1, 4, 6, 4, 1};
  ASSERT_EQ(p.coeffs.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(p.coeffs[k], want[k], 1e-9) << k;
}

TEST(PlacePoles, RejectsUncontrollableAndBadPoles) {
  const MatrixXd A = Eigen::Vector2d(1, 2).asDiagonal();
  ExpectThrowWith(
      [&] {
        PlacePoles(A, Eigen::Vector2d(1, 0), {-1, -2});
      },
      "PlacePoles: (A, B) is not controllable (controllability rank 1 of 2)");
  const Eigen::Vector2d b(1, 1);
  ExpectThrowWith([&] { PlacePoles(A, b, {{-1, 1}, -2}); }, "has no conjugate partner");
  ExpectThrowWith([&] { PlacePoles(A, b, {-1}); }, "1 poles requested, need 2");
}

// ---------------------------------------------------------------------------------------------
// Integral action. Double integrator with the integral z of the position: states [p, v, z],
// z' = p, so z''' = u. With Q = diag(0, 0, 1), R = 1 the LQR poles are the stable roots of
// 1 + G(-s) G(s) = 1 - 1/s^6 = 0 (symmetric root locus, G = 1/s^3): -1, -1/2 +- i sqrt(3)/2,
// i.e. s^3 + 2 s^2 + 2 s + 1, and the chain's closed loop is s^3 + k_v s^2 + k_p s + k_z, so
// K = [k_p, k_v, k_z] = [2, 2, 1] exactly (to round-off: 1e-12).
TEST(AugmentWithIntegrators, TripleIntegratorButterworth) {
  MatrixXd A(2, 2), B(2, 1), Ci(1, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Ci << 1, 0;
  const Augmented aug = AugmentWithIntegrators(A, B, Ci);
  MatrixXd Aa(3, 3), Ba(3, 1);
  Aa << 0, 1, 0, 0, 0, 0, 1, 0, 0;
  Ba << 0, 1, 0;
  EXPECT_EQ(aug.A, Aa);
  EXPECT_EQ(aug.B, Ba);
  const LqrResult res = Lqr(aug.A, aug.B, Eigen::Vector3d(0, 0, 1).asDiagonal(), M1(1));
  EXPECT_LT(RelErr(res.K, Eigen::RowVector3d(2, 2, 1)), 1e-12);
  ExpectThrowWith([&] { AugmentWithIntegrators(A, B, MatrixXd::Ones(1, 3)); },
                  "AugmentWithIntegrators: Ci is 1x3, needs 1x2");
}

// ---------------------------------------------------------------------------------------------
// Bad inputs: each names the function and the argument.
TEST(Lqr, RejectsBadArguments) {
  const MatrixXd A = Eigen::Vector2d(1, -1).asDiagonal();
  const MatrixXd B = Eigen::Vector2d(1, 1);
  const MatrixXd I2 = MatrixXd::Identity(2, 2);
  ExpectThrowWith([&] { Lqr(A, B, Eigen::Vector2d(1, -0.5).asDiagonal(), M1(1)); },
                  "Lqr: Q is not positive semidefinite (smallest eigenvalue -0.5)");
  MatrixXd Qa = I2;
  Qa(0, 1) = 0.1;
  ExpectThrowWith([&] { Lqr(A, B, Qa, M1(1)); }, "Lqr: Q is not symmetric");
  ExpectThrowWith([&] { Lqr(A, B, I2, M1(0)); },
                  "Lqr: R is not positive definite (smallest eigenvalue 0)");
  ExpectThrowWith([&] { Dlqr(A, B, I2, M1(-2)); },
                  "Dlqr: R is not positive definite (smallest eigenvalue -2)");
  ExpectThrowWith([&] { Lqr(A, MatrixXd::Ones(3, 1), I2, M1(1)); },
                  "Lqr: B is 3x1, needs 2 rows (states)");
  ExpectThrowWith([&] { Lqr(A, B, MatrixXd::Identity(3, 3), M1(1)); }, "Lqr: Q is 3x3, needs 2x2");
  ExpectThrowWith([&] { Lqr(A, B, I2, I2); }, "Lqr: R is 2x2, needs 1x1");
  ExpectThrowWith([&] { Lqr(MatrixXd::Ones(2, 3), B, I2, M1(1)); },
                  "Lqr: A is 2x3, must be square");
  MatrixXd An = A;
  An(1, 1) = std::nan("");
  ExpectThrowWith([&] { SolveContinuousAre(An, B, I2, M1(1)); },
                  "SolveContinuousAre: A has non-finite entries");
  // [[Q, N], [N', R]] = [[1, 2], [2, 1]] has eigenvalue -1 although Q and R are fine.
  ExpectThrowWith([&] { Lqr(M1(1), M1(1), M1(1), M1(1), M1(2)); },
                  "Lqr: the joint weight [[Q, N], [N', R]] is not positive semidefinite "
                  "(smallest eigenvalue -1)");
  ExpectThrowWith([&] { Lqr(A, B, I2, M1(1), MatrixXd::Ones(1, 2)); }, "Lqr: N is 1x2, needs 2x1");
  // x1' = x1 is unstable and not reached by u: not stabilisable. (x2 alone would be fine.)
  const MatrixXd Bu = Eigen::Vector2d(0, 1);
  ExpectThrowWith([&] { Lqr(A, Bu, I2, M1(1)); },
                  "Lqr: (A, B) is not stabilisable: the uncontrollable mode at s = 1 is not "
                  "asymptotically stable");
  ExpectThrowWith([&] { Dlqr(Eigen::Vector2d(1.5, 0.5).asDiagonal(), Bu, I2, M1(1)); },
                  "Dlqr: (A, B) is not stabilisable: the uncontrollable mode at z = 1.5");
  // Stabilisable, with a stable uncontrollable mode: A = diag(-1, 1), B = [0; 1], Q = I, R = 1.
  // X decouples (x12 = 0): x11 from -2 x11 + 1 = 0, x22 from 2 x22 - x22^2 + 1 = 0.
  const MatrixXd As = Eigen::Vector2d(-1, 1).asDiagonal();
  const LqrResult ok = Lqr(As, Bu, I2, M1(1));
  EXPECT_NEAR(ok.X(0, 0), 0.5, 1e-14);
  EXPECT_NEAR(ok.X(1, 1), 1 + std::sqrt(2.0), 1e-13);
  EXPECT_NEAR(ok.X(0, 1), 0, 1e-14);
  // An integrator that Q does not see: X = 0 leaves the pole at 0, there is no stabilising X.
  ExpectThrowWith([&] { Lqr(M1(0), M1(1), M1(0), M1(1)); }, "Lqr: no stabilising solution");
  ExpectThrowWith([&] { Dlqr(M1(1), M1(1), M1(0), M1(1)); }, "Dlqr: no stabilising solution");
  ExpectThrowWith([&] { DiscretizeZoh(A, B, 0); },
                  "DiscretizeZoh: dt must be finite and > 0, got 0");
  ExpectThrowWith([&] { DiscretizeZoh(A, B, -0.1); }, "DiscretizeZoh: dt must be finite and > 0");
}

// ---------------------------------------------------------------------------------------------
// The robot balancing upright (preset ghaffari2015, modified model, torque inputs).
//
// Linearised at rest about u = 0, y' = u sin(theta) has a zero row and column (y is neither
// reached nor influences anything), and phi1, phi2 are integrals of the speeds tied to x by the
// rolling constraints, so the 9-state (A, B) is not stabilisable: the library must say so. The
// subsystem S = (x, theta, gamma, u, theta_dot, gamma_dot) is closed (no row in S depends on a
// state outside S) and controllable; upright it has an unstable pitch pole. LQR with Q = I,
// R = I stabilises it; residual at round-off (1e-13).
TEST(Lqr, RobotUprightBalance) {
  const linear::StateSpace full =
      linear::LinearizeTorquePlant(Table5(), Variant::kModified, State{}, Input{});
  ExpectThrowWith([&] { Lqr(full.A, full.B, MatrixXd::Identity(9, 9), MatrixXd::Identity(2, 2)); },
                  "Lqr: (A, B) is not stabilisable: the uncontrollable mode at s = 0 is not");

  const std::vector<int> S = {kX, kTheta, kGamma, kU, kThetaDot, kGammaDot};
  const int n = static_cast<int>(S.size());
  MatrixXd A(n, n), B(n, 2);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = full.A(S[i], S[j]);
    B.row(i) = full.B.row(S[i]);
    for (int j = 0; j < kStateSize; ++j) {
      if (std::find(S.begin(), S.end(), j) == S.end()) {
        EXPECT_EQ(full.A(S[i], j), 0) << "row " << S[i] << " depends on state " << j;
      }
    }
  }
  linear::StateSpace sub;
  sub.A = A;
  sub.B = B;
  sub.C = MatrixXd::Zero(0, n);
  sub.D = MatrixXd::Zero(0, 2);
  EXPECT_EQ(linear::ControllabilityRank(sub), n);
  EXPECT_GT(linear::Eigenvalues(A).back().real(), 0) << "upright should be unstable";

  const LqrResult res = Lqr(A, B, MatrixXd::Identity(n, n), MatrixXd::Identity(2, 2));
  EXPECT_LT(res.residual, 1e-13);
  EXPECT_LT(CareResidualOverX(A, B, MatrixXd::Identity(n, n), MatrixXd::Identity(2, 2),
                              MatrixXd::Zero(n, 2), res.X),
            1e-10);
  for (const Complex z : res.closed_loop_poles) EXPECT_LT(z.real(), 0);

  // The same, sampled at 200 Hz.
  const DiscreteSystem d = DiscretizeZoh(A, B, 0.005);
  const LqrResult dres =
      Dlqr(d.Ad, d.Bd, MatrixXd::Identity(n, n) * 0.005, MatrixXd::Identity(2, 2) * 0.005);
  EXPECT_LT(dres.residual, 1e-13);
  for (const Complex z : dres.closed_loop_poles) EXPECT_LT(std::abs(z), 1);
  // O(dt) close to the continuous design: the fastest closed-loop pole (about 23 1/s) times dt
  // is 0.12; measured 0.042.
  EXPECT_LT(RelErr(dres.K, res.K), 0.08);
}

}  // namespace
}  // namespace twip::control
