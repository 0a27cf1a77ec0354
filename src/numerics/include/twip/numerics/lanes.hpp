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
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "twip/numerics/trig.hpp"

namespace twip::numerics {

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

// The OR of all lanes: the halves ORed down to one lane. The lane tests below are integer
// operations on the bits ORed this way, not comparisons: turning a vector comparison back into a
// vector needs AVX-512DQ, and without it GCC makes one scalar comparison per lane.
inline std::uint64_t OrLanes(LaneTypes<2>::U m) { return m[0] | m[1]; }
inline std::uint64_t OrLanes(LaneTypes<4>::U m) {
  return OrLanes(
      LaneTypes<2>::U(__builtin_shufflevector(m, m, 0, 1) | __builtin_shufflevector(m, m, 2, 3)));
}
inline std::uint64_t OrLanes(LaneTypes<8>::U m) {
  return OrLanes(LaneTypes<4>::U(__builtin_shufflevector(m, m, 0, 1, 2, 3) |
                                 __builtin_shufflevector(m, m, 4, 5, 6, 7)));
}
inline constexpr std::uint64_t kAbsMask = 0x7fffffffffffffffULL;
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
  Lanes& operator+=(Lanes b) {
    v += b.v;
    return *this;
  }
  Lanes& operator-=(Lanes b) {
    v -= b.v;
    return *this;
  }
  Lanes& operator*=(Lanes b) {
    v *= b.v;
    return *this;
  }
  Lanes& operator/=(Lanes b) {
    v /= b.v;
    return *this;
  }
};

/// Whether every lane is zero (the scalar test `x == 0` of code that skips a term).
template <int W>
inline bool AllZero(const Lanes<W>& x) {
  using U = typename Lanes<W>::U;
  return detail::OrLanes(std::bit_cast<U>(x.v) & detail::kAbsMask) == 0;  // +0 and -0
}

/// Whether every lane is finite.
template <int W>
inline bool AllFinite(const Lanes<W>& x) {
  // x - x is +0 for finite x and NaN for inf/NaN.
  using U = typename Lanes<W>::U;
  return detail::OrLanes(std::bit_cast<U>(x.v - x.v)) == 0;
}

/// sin and cos of every lane: exactly SinCos(double) lane by lane (trig.hpp).
template <int W>
inline SinCosT<Lanes<W>> SinCos(const Lanes<W>& x) {
  using U = typename Lanes<W>::U;
  // |x| <= limit as unsigned integers (non-negative doubles order as their bits; NaN is above
  // every finite number, so it takes the lane-by-lane path as SinCos(double) does): the
  // difference limit - |x| wraps around to a set top bit where |x| is larger.
  constexpr std::uint64_t kSmallBits = std::bit_cast<std::uint64_t>(kSinCosQuarterLimit);
  constexpr std::uint64_t kLimitBits = std::bit_cast<std::uint64_t>(kSinCosFastLimit);
  const U abs_bits = std::bit_cast<U>(x.v) & detail::kAbsMask;
  SinCosT<Lanes<W>> r;
  if ((detail::OrLanes(kSmallBits - abs_bits) >> 63) == 0) {  // all lanes need no reduction
    detail::SinCosSmall(x.v, r.s.v, r.c.v);
  } else if ((detail::OrLanes(kLimitBits - abs_bits) >> 63) == 0) {
    detail::SinCosKernel<typename Lanes<W>::V, typename Lanes<W>::U>(x.v, r.s.v, r.c.v);
  } else {
    // Through arrays: element stores into r itself would keep r in memory on every path.
    alignas(64) double s[W], c[W];
    for (int i = 0; i < W; ++i) {
      const SinCosT<double> sc = SinCos(x.v[i]);
      s[i] = sc.s;
      c[i] = sc.c;
    }
    std::memcpy(&r.s.v, s, sizeof s);
    std::memcpy(&r.c.v, c, sizeof c);
  }
  return r;
}

}  // namespace twip::numerics

namespace Eigen {

template <int W>
struct NumTraits<twip::numerics::Lanes<W>> : NumTraits<double> {
  typedef twip::numerics::Lanes<W> Real;
  typedef twip::numerics::Lanes<W> NonInteger;
  typedef twip::numerics::Lanes<W> Nested;
  typedef twip::numerics::Lanes<W> Literal;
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
struct ScalarBinaryOpTraits<twip::numerics::Lanes<W>, double, Op> {
  typedef twip::numerics::Lanes<W> ReturnType;
};
template <int W, typename Op>
struct ScalarBinaryOpTraits<double, twip::numerics::Lanes<W>, Op> {
  typedef twip::numerics::Lanes<W> ReturnType;
};

}  // namespace Eigen
