// Linear state-feedback design: algebraic Riccati equations (continuous and discrete), LQR gains,
// zero-order-hold discretisation, pole placement and integral-action augmentation.
//
// Generic: nothing here knows about the robot. The numerics are unit-agnostic: time in whatever
// unit A uses (normally [s]), states and inputs in their own units; a gain K maps a state to an
// input [input unit / state unit], a Riccati solution X has the units of the cost weight Q times
// time (continuous) or of Q (discrete).
// Every function validates its arguments first and throws std::invalid_argument naming the
// function and the offending argument (sizes, non-finite entries, weights that are not
// symmetric semidefinite/definite, (A, B) not stabilisable or not controllable, dt <= 0), and
// also when no stabilising Riccati solution exists.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace twip::linear {

using Complex = std::complex<double>;

/// Stabilising solution X (symmetric, positive semidefinite) of the continuous algebraic Riccati
/// equation (CARE)
///     A' X + X A - (X B + N) R^-1 (B' X + N') + Q = 0,
/// i.e. the one for which A - B R^-1 (B' X + N') is Hurwitz.
/// A: n x n, B: n x m, Q: n x n symmetric PSD, R: m x m symmetric PD, N: n x m cross weight or
/// empty (0 x 0) for none; with N the joint weight [[Q, N], [N', R]] must be PSD.
///
/// Method: matrix sign function of the Hamiltonian (Newton iteration with determinant scaling)
/// for the stable invariant subspace, then Newton-Kleinman refinement steps, each a Lyapunov
/// equation solved by Bartels-Stewart (complex Schur form). Throws std::invalid_argument when
/// (A, B) is not stabilisable (an uncontrollable mode with Re >= 0) or no stabilising solution
/// exists (a mode on the imaginary axis that Q - N R^-1 N' does not see).
Eigen::MatrixXd SolveContinuousAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                   const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                   const Eigen::MatrixXd& N = Eigen::MatrixXd());

/// Stabilising solution X of the discrete algebraic Riccati equation (DARE)
///     X = A' X A - (A' X B + N) (R + B' X B)^-1 (B' X A + N') + Q,
/// i.e. the one for which A - B (R + B' X B)^-1 (B' X A + N') is Schur (|eigenvalues| < 1).
/// Arguments as for SolveContinuousAre (A, B the sampled Ad, Bd).
///
/// Method: structure-preserving doubling algorithm (SDA) on the problem with the cross term
/// removed, then Newton-Hewer refinement steps, each a Stein equation X - Ac' X Ac = C solved by
/// a Bartels-Stewart-type recursion (complex Schur form). Throws std::invalid_argument when
/// (A, B) is not stabilisable (an uncontrollable mode with |z| >= 1) or no stabilising solution
/// exists (an unobserved mode on the unit circle).
Eigen::MatrixXd SolveDiscreteAre(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                 const Eigen::MatrixXd& N = Eigen::MatrixXd());

/// Result of an LQR design; the control law is u = -K x.
struct LqrResult {
  Eigen::MatrixXd K;  ///< m x n state-feedback gain [input unit / state unit]
  Eigen::MatrixXd X;  ///< n x n stabilising Riccati solution (cost-to-go x' X x)
  /// Eigenvalues of A - B K, sorted by real part then imaginary part (twip::linear::Eigenvalues):
  /// in the open left half plane [1/time unit] (Lqr) or inside the unit circle (Dlqr).
  std::vector<Complex> closed_loop_poles;
  /// Normalised Riccati residual ||Res||_F / (||Q||_F + 2 ||A' X||_F + ||(X B + N) K||_F)
  /// (continuous; discrete: ||Res||_F / (||Q||_F + ||X||_F + ||A' X A||_F + ||(A' X B + N) K||_F)),
  /// Res the left-hand side minus the right-hand side evaluated at the returned X:
  /// dimensionless, of the order of the unit round-off for a backward-stable solution.
  double residual = 0;
};

/// Continuous-time LQR: minimises integral of x'Qx + 2x'Nu + u'Ru for x' = A x + B u.
/// K = R^-1 (B' X + N'), X from SolveContinuousAre (same arguments and exceptions).
LqrResult Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd());

/// Discrete-time LQR: minimises sum of x'Qx + 2x'Nu + u'Ru for x[k+1] = Ad x[k] + Bd u[k].
/// K = (R + Bd' X Bd)^-1 (Bd' X Ad + N'), X from SolveDiscreteAre (same arguments and
/// exceptions). Note the weights are per sample: to approximate a continuous design sampled at
/// dt use Q dt, R dt (and N dt).
LqrResult Dlqr(const Eigen::MatrixXd& Ad, const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd());

/// Sampled system x[k+1] = Ad x[k] + Bd u[k] with sample time dt [time unit of A].
struct DiscreteSystem {
  Eigen::MatrixXd Ad, Bd;
  double dt = 0;
};

/// Exact zero-order-hold discretisation of x' = A x + B u with the input held over each sample:
/// [[Ad, Bd], [0, I]] = exp([[A, B], [0, 0]] dt) (scaling-and-squaring Pade, Eigen's
/// MatrixFunctions). Throws std::invalid_argument for bad sizes, non-finite entries or
/// dt <= 0 (or non-finite).
DiscreteSystem DiscretizeZoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt);

/// Gain K (m x n) with eig(A - B K) = poles (n of them; complex ones in conjugate pairs; a pole
/// with |Im| <= 1e-12 |pole| counts as real). Continuous or discrete alike: it is linear algebra.
///
/// Method (robust for single and multiple inputs): K = G X^-1 with X solving the Sylvester
/// equation A X - X L = B G, L real block-diagonal with the requested poles (1x1 and 2x2
/// rotation-scaling blocks; a pole repeated more often than there are inputs is coupled into
/// Jordan chains, since A - B K cannot then be diagonalisable), G a deterministic pseudo-random
/// m x n matrix (fixed seeds, so results repeat). Of several G the one with the best-conditioned
/// X is kept; if a requested pole is an eigenvalue of A, a deterministic preliminary feedback
/// K0 moves A first (K = K0 + G X^-1). For one input K is unique (Ackermann's gain), computed
/// without the ill-conditioned controllability matrix.
/// Throws std::invalid_argument for bad sizes, non-finite entries, unpaired complex poles,
/// (A, B) not controllable (twip::linear::ControllabilityRank < n), or when the achieved poles
/// miss the requested ones by more than 1e-6 relative to max(|pole|, |eig(A)|) (poles of high
/// multiplicity are that sensitive).
Eigen::MatrixXd PlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const std::vector<Complex>& poles);

/// System augmented with integrators of selected outputs.
struct Augmented {
  Eigen::MatrixXd A, B;
};

/// States [x; z] with z' = Ci x (z the time integral of the outputs Ci x, q of them):
/// A_aug = [[A, 0], [Ci, 0]], B_aug = [[B], [0]]. A design on it gives K = [Kx Kz] for
/// u = -Kx x - Kz z. Throws std::invalid_argument for bad sizes or non-finite entries.
Augmented AugmentWithIntegrators(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& Ci);

}  // namespace twip::linear
