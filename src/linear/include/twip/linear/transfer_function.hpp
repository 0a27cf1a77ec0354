// Polynomials and SISO transfer functions of state-space systems, and their text form.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "twip/linear/state_space.hpp"

namespace twip::linear {

/// Polynomial in s, coefficients from the highest power down (as the paper and MATLAB print them).
struct Polynomial {
  std::vector<double> coeffs;
  /// Highest power with a nonzero coefficient (leading zeros are ignored); -1 for the zero or
  /// empty polynomial.
  int degree() const;
  /// Value at s (Horner's rule); 0 for the empty polynomial.
  Complex operator()(Complex s) const;
};

/// leading * prod_i (s - roots_i). The roots must be closed under conjugation (as eigenvalues of
/// a real matrix are); the coefficients are then real, and an imaginary part above 1e-8 of that
/// coefficient's round-off scale (the same product over |roots_i|) throws std::invalid_argument.
/// leading = 0 gives the zero polynomial {0}.
Polynomial PolyFromRoots(std::span<const Complex> roots, double leading = 1.0);

/// Roots, sorted like Poles: eigenvalues of the balanced companion matrix. Leading zero
/// coefficients are dropped; trailing zero coefficients give roots exactly at 0. Throws
/// std::invalid_argument for the zero polynomial or non-finite coefficients.
std::vector<Complex> Roots(const Polynomial& p);

/// num/den with a monic denominator (the paper's form). Not minimal: pole-zero cancellations are
/// kept, so the denominator is the characteristic polynomial of A (degree = states()).
struct TransferFunction {
  Polynomial num, den;
};

/// det(sI - A), monic, from the poles; coefficients are cleaned like ToTransferFunction's
/// denominator (so an integrator gives an exactly zero constant coefficient).
Polynomial CharacteristicPolynomial(const StateSpace& sys, double zero_tol = 1e-9);

/// SISO transfer function of one channel, computed from poles (eigenvalues of A), transmission
/// zeros (Rosenbrock pencil) and the gain from the first nonzero Markov parameter C A^k B (or D) —
/// a numerically sound method; coefficients below `zero_tol` times the polynomial's largest
/// |coefficient| are set to 0 (removes round-off like the paper's printed "-7.894e-11 s").
///
/// The clean-up zeroes a coefficient only if it is also round-off-sized against its own error
/// scale, zero_tol * |gain| (e_k + R e_(k-1)), e_k the elementary symmetric functions of the
/// roots' moduli and R the largest |pole| (for num: |pole| or |zero|), the size of the roots'
/// own round-off being ~eps R even for a root at 0. This keeps the genuinely small coefficients of
/// a polynomial with widely spread roots (e.g. s^3 in (s+1e-4)(s+1e5)^3, 3e-10 of the largest), and
/// still removes cancellations such as the s term of s^2 + 4 or an integrator's constant. The
/// leading coefficients are exact and kept (den's 1; num's h_r), so den.coeffs has states()+1
/// entries and num.coeffs has states()-r+1 with r = RelativeDegree; an identically zero channel has
/// num {0}. zero_tol also decides the relative degree (AnalyzeChannel); zero_tol = 0 keeps every
/// computed coefficient, and then only exact zeros count there too.
TransferFunction ToTransferFunction(const StateSpace& sys, int input, int output,
                                    double zero_tol = 1e-9);

/// Text like the paper prints it, e.g. "(2.963e+04 s^2 - 3.003e+05) / (s^5 + 473.8 s^4 + 4402 s^3 -
/// 5994 s^2 - 3.423e+04 s)", `digits` significant digits (default 4).
///
/// Coefficients are printf "%.*g"; zero terms are omitted, a coefficient that prints as "1" is
/// omitted before a power of `var`, and the zero polynomial prints "0". digits must be 1..17.
std::string FormatPolynomial(const Polynomial& p, int digits = 4, std::string_view var = "s");
/// "(num) / (den)"; a single-term numerator or denominator is not parenthesised, and a
/// denominator that is exactly 1 (a static gain) is not printed.
std::string FormatTransferFunction(const TransferFunction& tf, int digits = 4);

}  // namespace twip::linear
