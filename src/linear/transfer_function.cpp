#include "twip/linear/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "twip/common/text.hpp"

namespace twip::linear {
namespace {

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

// Zeroes the coefficients of p = gain * prod (s - roots_i) that are round-off: at or below
// zero_tol * max|coefficient| (the documented rule) AND at or below zero_tol * their own error
// scale, |gain| (e_k + R e_(k-1)), with e_k the elementary symmetric functions of |roots_i| and
// R the system's frequency scale, max |pole| (and |zero| for a numerator) (first-order change of
// the coefficient when every root moves by up to R: an exact root at 0 comes out as ~eps R, not as
// ~eps). The second condition keeps the genuinely small coefficients of polynomials with widely
// spread roots (a fast pole next to slow ones), which the first alone would erase. The leading
// coefficient is exact (1, or the Markov parameter) and kept. Also turns -0.0 into 0.0.
void Clean(Polynomial& p, std::span<const Complex> roots, double gain, double R, double zero_tol) {
  double largest = 0;
  for (double c : p.coeffs) largest = std::max(largest, std::abs(c));
  std::vector<double> e{1.0};  // e_k(|roots|), k = 0..m
  for (const Complex& r : roots) {
    e.push_back(0.0);
    for (std::size_t k = e.size() - 1; k > 0; --k) e[k] += std::abs(r) * e[k - 1];
  }
  for (std::size_t k = 1; k < p.coeffs.size() && k < e.size(); ++k) {
    const double own = std::abs(gain) * (e[k] + R * e[k - 1]);
    const double c = std::abs(p.coeffs[k]);
    if (c <= zero_tol * largest && c <= zero_tol * own) p.coeffs[k] = 0.0;
  }
}

double MaxModulus(std::span<const Complex> v) {
  double m = 0;
  for (const Complex& x : v) m = std::max(m, std::abs(x));
  return m;
}

// Monic prod (s - poles_i), cleaned with the frequency scale max(R, max |poles_i|).
Polynomial Denominator(std::span<const Complex> poles, double R, double zero_tol) {
  Polynomial den = PolyFromRoots(poles);
  Clean(den, poles, 1.0, std::max(R, MaxModulus(poles)), zero_tol);
  return den;
}

int NonzeroTerms(const Polynomial& p) {
  return static_cast<int>(
      std::count_if(p.coeffs.begin(), p.coeffs.end(), [](double c) { return c != 0; }));
}

}  // namespace

int Polynomial::degree() const {
  for (std::size_t i = 0; i < coeffs.size(); ++i) {
    if (coeffs[i] != 0) return static_cast<int>(coeffs.size() - 1 - i);
  }
  return -1;
}

Complex Polynomial::operator()(Complex s) const {
  Complex v = 0;
  for (double c : coeffs) v = v * s + c;
  return v;
}

Polynomial PolyFromRoots(std::span<const Complex> roots, double leading) {
  if (!std::isfinite(leading)) Fail("PolyFromRoots: leading coefficient must be finite");
  if (leading == 0) return Polynomial{{0.0}};
  // The same recursion over |roots| bounds every partial product's magnitude: the scale against
  // which the imaginary round-off of a conjugate-closed set is judged.
  std::vector<Complex> p{1.0};
  std::vector<double> scale{1.0};
  for (const Complex& r : roots) {
    if (!std::isfinite(r.real()) || !std::isfinite(r.imag()))
      Fail("PolyFromRoots: roots must be finite");
    p.push_back(0.0);
    scale.push_back(0.0);
    for (std::size_t k = p.size() - 1; k > 0; --k) {
      p[k] -= r * p[k - 1];
      scale[k] += std::abs(r) * scale[k - 1];
    }
  }
  Polynomial out;
  out.coeffs.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (std::abs(p[k].imag()) > 1e-8 * scale[k]) {
      Fail("PolyFromRoots: roots are not closed under complex conjugation (coefficient of s^" +
           std::to_string(p.size() - 1 - k) + " has imaginary part " + std::to_string(p[k].imag()) +
           ")");
    }
    out.coeffs[k] = leading * p[k].real();
  }
  return out;
}

std::vector<Complex> Roots(const Polynomial& p) {
  for (double c : p.coeffs) {
    if (!std::isfinite(c)) Fail("Roots: coefficients must be finite");
  }
  const auto first =
      std::find_if(p.coeffs.begin(), p.coeffs.end(), [](double c) { return c != 0; });
  if (first == p.coeffs.end()) Fail("Roots: the zero polynomial has no isolated roots");
  const auto last =
      std::find_if(p.coeffs.rbegin(), p.coeffs.rend(), [](double c) { return c != 0; }).base();
  const auto at_zero = static_cast<std::size_t>(p.coeffs.end() - last);  // exact roots at s = 0
  const auto n = static_cast<Eigen::Index>(last - first) - 1;            // degree after deflation
  std::vector<Complex> r;
  if (n > 0) {
    // Companion matrix of the monic polynomial: first row -c_k/c_0, ones below the diagonal.
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index j = 0; j < n; ++j) M(0, j) = -first[j + 1] / first[0];
    M.diagonal(-1).setOnes();
    r = Eigenvalues(M);
  }
  r.insert(r.end(), at_zero, Complex(0.0));
  std::sort(r.begin(), r.end(), [](const Complex& a, const Complex& b) {
    return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag());
  });
  return r;
}

Polynomial CharacteristicPolynomial(const StateSpace& sys, double zero_tol) {
  if (!(zero_tol >= 0) || !std::isfinite(zero_tol)) Fail("zero_tol must be finite and >= 0");
  return Denominator(Poles(sys), 0.0, zero_tol);
}

TransferFunction ToTransferFunction(const StateSpace& sys, int input, int output, double zero_tol) {
  const ChannelZeros z = AnalyzeChannel(sys, input, output, zero_tol);  // validates everything
  const std::vector<Complex> poles = Poles(sys);
  TransferFunction tf;
  tf.den = Denominator(poles, 0.0, zero_tol);  // = CharacteristicPolynomial, for every channel
  const double R = std::max(MaxModulus(poles), MaxModulus(z.zeros));
  // det(sI-A) G(s) = h_r s^(n-r) + ...: the first nonzero Markov parameter is the leading
  // coefficient of the numerator, whose roots are the transmission zeros.
  if (z.relative_degree < 0) {
    tf.num = Polynomial{{0.0}};
  } else {
    tf.num = PolyFromRoots(z.zeros, z.leading_coefficient);
    Clean(tf.num, z.zeros, z.leading_coefficient, R, zero_tol);
  }
  return tf;
}

std::string FormatPolynomial(const Polynomial& p, int digits, std::string_view var) {
  if (digits < 1 || digits > 17) Fail("FormatPolynomial: digits must be 1..17");
  std::string out;
  const std::size_t size = p.coeffs.size();
  for (std::size_t k = 0; k < size; ++k) {
    const double c = p.coeffs[k];
    if (c == 0) continue;
    const std::size_t power = size - 1 - k;
    const std::string magnitude = common::FormatSignificant(std::abs(c), digits);
    std::string term;
    if (power == 0) {
      term = magnitude;
    } else {
      if (magnitude != "1") term = magnitude + " ";
      term += var;
      if (power > 1) term += "^" + std::to_string(power);
    }
    if (out.empty()) {
      out = (c < 0 ? "-" : "") + term;
    } else {
      out += (c < 0 ? " - " : " + ") + term;
    }
  }
  return out.empty() ? "0" : out;
}

std::string FormatTransferFunction(const TransferFunction& tf, int digits) {
  auto part = [&](const Polynomial& p) {
    const std::string s = FormatPolynomial(p, digits);
    return NonzeroTerms(p) > 1 ? "(" + s + ")" : s;
  };
  const std::string num = part(tf.num);
  if (tf.den.degree() == 0 && NonzeroTerms(tf.den) == 1 &&
      *std::find_if(tf.den.coeffs.begin(), tf.den.coeffs.end(), [](double c) { return c != 0; }) ==
          1.0) {
    return num;
  }
  return num + " / " + part(tf.den);
}

}  // namespace twip::linear
