// Continuous-time linear time-invariant systems in state-space form and their basic analysis:
// poles, transmission zeros, controllability/observability ranks, frequency response, DC gain.
//
// Generic: nothing here knows about the robot. Units are carried as strings for reports; the
// numerics are unit-agnostic (time in whatever unit A uses, normally [s]).
// Every function validates its system first and throws std::invalid_argument on bad arguments
// (inconsistent sizes, non-finite entries, channel indices out of range, unknown names).
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace twip::linear {

using Complex = std::complex<double>;

/// Continuous-time LTI system x' = A x + B u, y = C x + D u, with named, unit-carrying signals.
///
/// Each name/unit list is either empty (unnamed) or has one entry per signal; names in a list
/// are unique. A is states x states, B states x inputs, C outputs x states, D outputs x inputs.
struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  std::vector<std::string> state_names, input_names, output_names;
  std::vector<std::string> state_units, input_units, output_units;

  int states() const { return static_cast<int>(A.rows()); }
  int inputs() const { return static_cast<int>(B.cols()); }
  int outputs() const { return static_cast<int>(C.rows()); }

  /// Throws std::invalid_argument on inconsistent matrix sizes, non-finite entries, name/unit
  /// lists of the wrong length or duplicate names.
  void Validate() const;
};

/// Index of the input called `name`; throws std::invalid_argument listing the valid names.
int InputIndex(const StateSpace& sys, std::string_view name);
/// Index of the output called `name`; throws std::invalid_argument listing the valid names.
int OutputIndex(const StateSpace& sys, std::string_view name);

/// The system seen from the chosen inputs to the chosen outputs (columns of B, D and rows of C,
/// D, in the given order, with their names and units); the state is unchanged.
StateSpace SubSystem(const StateSpace& sys, std::span<const int> inputs,
                     std::span<const int> outputs);

/// Diagonal similarity d that balances M (Parlett-Reinsch, powers of 2, so D^-1 M D is exact):
/// rows and columns of D^-1 M D have comparable norms, which makes eigenvalues better computed.
Eigen::VectorXd BalancingScale(const Eigen::MatrixXd& M);

/// Eigenvalues of a real square matrix (after balancing), sorted by real part, then imaginary
/// part; conjugate pairs have bit-identical real parts.
std::vector<Complex> Eigenvalues(const Eigen::MatrixXd& M);

/// Poles: eigenvalues of A [1/time unit], sorted by real part, then imaginary part.
std::vector<Complex> Poles(const StateSpace& sys);

/// Markov parameter h_k of one channel [output unit / input unit / time unit^k]: h_0 = D,
/// h_k = C A^(k-1) B for k >= 1 (the coefficients of G(s) = sum_k h_k s^-k).
double MarkovParameter(const StateSpace& sys, int input, int output, int k);

/// Zero structure of one SISO channel: what RelativeDegree, Zeros and ToTransferFunction share.
///
/// Method (Emami-Naeini & Van Dooren 1982, SISO case). A is balanced (exact diagonal similarity),
/// then, while the channel's feedthrough d is zero, an orthogonal change of coordinates makes the
/// output c x = rho x_n; on the zero-output manifold x_n = 0 the channel reduces to
/// (A11, b1, c <- A21, d <- b2) with one state fewer and the same finite zeros (y' = rho (A21 x1
/// + b2 u)). Each such step is one infinite zero removed, exactly, by an orthogonal transformation.
/// When d != 0 the remaining Rosenbrock pencil [[A_r, b_r], [c_r, d_r]] - s [[I, 0], [0, 0]] has
/// exactly one infinite eigenvalue, a simple one (its beta is a round-off-sized number), and it
/// is discarded as the eigenvalue of largest |alpha/beta|; the others are the n - r finite zeros
/// (real QZ, Eigen::GeneralizedEigenSolver, on the pencil with b_r, c_r scaled to the norm of A_r).
/// (Discarding by a threshold on beta in the unreduced pencil would be fragile: for r >= 1 the
/// infinite eigenvalue there is defective and round-off moves it to |s| ~ eps^(-1/(r+1)) only.)
///
/// Zero tests: the original D(output, input) exactly (it is data); a reduced feedthrough b2 when
/// |b2| <= zero_tol * |b| (b before the step: b2 is b's component along the output direction);
/// a reduced output row A21 when |A21| <= zero_tol * |A|_F, which means the channel is zero.
/// Limit: in a badly conditioned realisation (|A| far above the poles, e.g. a companion form in
/// dense coordinates) the round-off of b2 grows with each step and can pass zero_tol |b|; the
/// relative degree then comes out too low, with a round-off-sized h_r and a correspondingly huge
/// spurious zero. A larger zero_tol (or better coordinates) cures that.
struct ChannelZeros {
  int relative_degree = -1;  ///< r; -1 for an identically zero channel
  /// First nonzero Markov parameter h_r (D(output, input) when r = 0), the leading coefficient of
  /// det(sI-A) G(s), from the product of the rho's and the final d [output unit / input unit /
  /// time unit^r]; 0 for a zero channel.
  double leading_coefficient = 0;
  std::vector<Complex> zeros;  ///< the n - r finite transmission zeros, sorted like Poles
};
ChannelZeros AnalyzeChannel(const StateSpace& sys, int input, int output, double zero_tol = 1e-9);

/// Relative degree r of one SISO channel: 0 if D(output, input) != 0, else the smallest k >= 1
/// with a nonzero Markov parameter C A^(k-1) B; -1 for an identically zero channel.
/// Decided as in AnalyzeChannel (orthogonal reduction, not by thresholding C A^(k-1) B, whose
/// size says little about its round-off for non-normal A).
int RelativeDegree(const StateSpace& sys, int input, int output, double zero_tol = 1e-9);

/// SISO transmission zeros of the channel input -> output [1/time unit], sorted like Poles:
/// the finite generalized eigenvalues of the Rosenbrock pencil [[A,b],[c,d]] - s [[I,0],[0,0]],
/// computed as in AnalyzeChannel (the infinite ones are deflated exactly, by orthogonal
/// reduction, down to a single simple one, which is discarded). With pole-zero cancellations
/// these include the cancelled (decoupling) zeros: they are the roots of det(sI-A) G(s).
/// Returns {} for an identically zero channel (where every s would be a zero).
std::vector<Complex> Zeros(const StateSpace& sys, int input, int output, double zero_tol = 1e-9);

/// Rank of the controllability matrix [B AB ... A^(n-1)B], computed without forming it: the
/// orthogonal controllability staircase (SVD of B, then of the part of A that maps the reached
/// subspace out of itself, repeatedly). Done on scaled data (A balanced, then A and B each
/// divided by their Frobenius norm, which changes no rank); a direction counts as reached when
/// its singular value exceeds rtol.
int ControllabilityRank(const StateSpace& sys, double rtol = 1e-10);
/// Rank of the observability matrix [C; CA; ...; CA^(n-1)]: ControllabilityRank of (A^T, C^T).
int ObservabilityRank(const StateSpace& sys, double rtol = 1e-10);

/// Transfer matrix G(s) = C (sI-A)^-1 B + D (outputs x inputs), by an LU solve with partial
/// pivoting (never an explicit inverse). At a pole (s an eigenvalue of A) the entries are
/// inf/NaN; this is not checked.
Eigen::MatrixXcd FrequencyResponse(const StateSpace& sys, Complex s);

/// Steady-state gain G(0) = -C A^-1 B + D (outputs x inputs) [output unit / input unit].
///
/// If A is deemed nonsingular (the constant coefficient of det(sI-A) survives the zero_tol
/// clean-up of ToTransferFunction) it is an LU solve. Otherwise each entry is the limit of
/// G(s) for s -> 0+ from that channel's transfer function: finite where the zeros at s = 0
/// cancel the poles there (e.g. a position-independent output), 0 where they outnumber them,
/// and +-inf (sign of the limit from the right) where poles at 0 remain, as for an integrator.
/// A rational function always has such a limit, so NaN does not occur for a valid system.
Eigen::MatrixXd DcGain(const StateSpace& sys, double zero_tol = 1e-9);

}  // namespace twip::linear
