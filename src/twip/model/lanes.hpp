// Lanes<W>: W doubles that behave as one scalar, so that the one templated implementation of the
// equations of motion (dynamics.hpp) evaluates W robots at once with SIMD instructions.
//
// A thin wrapper of a GCC/Clang vector (vector_size(8 W)): +, -, *, / lane by lane, mixed with
// double (broadcast), and SinCos by the same branch-free kernel as SinCos(double), so every lane
// is bit for bit what the scalar code gives for that lane's numbers, provided the compiler does
// not contract a*b + c into a fused multiply-add (the batch code is built with
// -ffp-contract=off; the x86-64 baseline has no FMA anyway). How wide the machine instructions
// are is the compiler's choice for the function being compiled: a W = 8 vector is one AVX-512
// register in a function built for AVX-512 and four SSE2 registers in a baseline one
// (sim/batch.cpp compiles its kernels for each and picks one at run time).
//
// Eigen accepts Lanes as a scalar (NumTraits below), so StateT<Lanes<W>> is a state of W robots.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "twip/model/trig.hpp"

namespace twip {

namespace detail {
// The vector types of each width (GCC takes no template-dependent vector_size).
template <int W>
struct LaneTypes;
template <>
struct LaneTypes<2> {
  typedef double V __attribute__((vector_size(16)));
  typedef std::uint64_t U __attribute__((vector_size(16)));
};
template <>
struct LaneTypes<4> {
  typedef double V __attribute__((vector_size(32)));
  typedef std::uint64_t U __attribute__((vector_size(32)));
};
template <>
struct LaneTypes<8> {
  typedef double V __attribute__((vector_size(64)));
  typedef std::uint64_t U __attribute__((vector_size(64)));
};
}  // namespace detail

template <int W>
struct Lanes {
  using V = typename detail::LaneTypes<W>::V;  ///< W doubles
  using U = typename detail::LaneTypes<W>::U;  ///< W 64-bit integers (for the sincos kernel)
  static constexpr int kWidth = W;

  V v;

  Lanes() = default;  // uninitialised, as a double is (arrays of lanes are not zeroed for nothing)
  Lanes(double d) : v(V{} + d) {}  // NOLINT: implicit broadcast, as a scalar literal
  explicit Lanes(V x) : v(x) {}

  double operator[](int i) const { return v[i]; }
  void set(int i, double d) { v[i] = d; }

  friend Lanes operator+(Lanes a, Lanes b) { return Lanes(a.v + b.v); }
  friend Lanes operator-(Lanes a, Lanes b) { return Lanes(a.v - b.v); }
  friend Lanes operator*(Lanes a, Lanes b) { return Lanes(a.v * b.v); }
  friend Lanes operator/(Lanes a, Lanes b) { return Lanes(a.v / b.v); }
  friend Lanes operator-(Lanes a) { return Lanes(-a.v); }
  Lanes& operator+=(Lanes b) { v += b.v; return *this; }
  Lanes& operator-=(Lanes b) { v -= b.v; return *this; }
  Lanes& operator*=(Lanes b) { v *= b.v; return *this; }
  Lanes& operator/=(Lanes b) { v /= b.v; return *this; }
};

/// Whether every lane is zero (the scalar test `x == 0` of code that skips a term).
template <int W>
inline bool AllZero(const Lanes<W>& x) {
  for (int i = 0; i < W; ++i)
    if (x.v[i] != 0) return false;
  return true;
}

/// Whether every lane is finite.
template <int W>
inline bool AllFinite(const Lanes<W>& x) {
  // x - x is 0 for finite x and NaN for inf/NaN: one vector operation, then a lane test.
  const typename Lanes<W>::V d = x.v - x.v;
  for (int i = 0; i < W; ++i)
    if (d[i] != 0) return false;
  return true;
}

/// sin and cos of every lane: exactly SinCos(double) lane by lane (trig.hpp).
template <int W>
inline SinCosT<Lanes<W>> SinCos(const Lanes<W>& x) {
  bool fast = true;
  for (int i = 0; i < W; ++i) fast = fast && std::abs(x.v[i]) <= kSinCosFastLimit;
  SinCosT<Lanes<W>> r;
  if (fast) {
    detail::SinCosKernel<typename Lanes<W>::V, typename Lanes<W>::U>(x.v, r.s.v, r.c.v);
  } else {
    for (int i = 0; i < W; ++i) {
      const SinCosT<double> sc = SinCos(x.v[i]);
      r.s.v[i] = sc.s;
      r.c.v[i] = sc.c;
    }
  }
  return r;
}

}  // namespace twip

namespace Eigen {

template <int W>
struct NumTraits<twip::Lanes<W>> : NumTraits<double> {
  typedef twip::Lanes<W> Real;
  typedef twip::Lanes<W> NonInteger;
  typedef twip::Lanes<W> Nested;
  typedef twip::Lanes<W> Literal;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};

// double * state-of-lanes and the like (the integrators' h * k).
template <int W, typename Op>
struct ScalarBinaryOpTraits<twip::Lanes<W>, double, Op> {
  typedef twip::Lanes<W> ReturnType;
};
template <int W, typename Op>
struct ScalarBinaryOpTraits<double, twip::Lanes<W>, Op> {
  typedef twip::Lanes<W> ReturnType;
};

}  // namespace Eigen
