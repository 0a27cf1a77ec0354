// sin and cos of one angle together, for the equations of motion.
//
// The right-hand side of the robot needs sin/cos of the pitch and of the heading; with glibc
// that is two sincos calls, whose latency is most of an evaluation. SinCos(double) is an inline
// sincos without branches on the fast path: Cody-Waite reduction by pi/2 with a three-part
// constant into a head r and a tail y, then the fdlibm/FreeBSD minimax kernels k_sin.c, k_cos.c
// on [-pi/4, pi/4] (error below 1 ulp). Below kSinCosQuarterLimit the reduction is the identity
// and is skipped (same bits). The reduction is exact enough for |x| <= kSinCosFastLimit
// (n = round(2x/pi) < 2^20: every n*P_i below is exact, without FMA); beyond that, and for
// inf/NaN, it calls std::sin/std::cos. It stays within 1 ulp of glibc (tests/perf_test.cpp checks
// that on random arguments).
//
// SinCos(S) for any other scalar (Eigen AutoDiff) is plain sin(x), cos(x) found by ADL.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace twip::numerics {

template <class S>
struct SinCosT {
  S s;  ///< sin
  S c;  ///< cos
};

/// sin and cos of x for non-double scalars (autodiff): the scalar type's own functions.
template <class S>
inline SinCosT<S> SinCos(const S& x) {
  using std::cos;
  using std::sin;
  return {sin(x), cos(x)};
}

/// Largest |x| for the inline reduction; beyond it SinCos(double) calls std::sin / std::cos.
inline constexpr double kSinCosFastLimit = 1e5;
/// Largest |x| [rad] that needs no reduction: below pi/4 with a margin, so that round(2x/pi) = 0
/// whatever the rounding of 2x/pi (0.785 * 2/pi = 0.49975).
inline constexpr double kSinCosQuarterLimit = 0.785;

namespace detail {

/// sin and cos of r + y for |r| <= pi/4, y the tail of a reduced argument (FreeBSD msun k_sin.c,
/// k_cos.c). D = double or a GCC/Clang vector of doubles.
template <class D>
inline void SinCosQuarter(D r, D y, D& sin_r, D& cos_r) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const D z = r * r;
  const D w = z * z;
  const D v = z * r;
  const D rs = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  sin_r = r - ((z * (0.5 * y - v * rs) - y) - v * S1);
  const D rc = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const D hz = 0.5 * z;
  const D one_minus_hz = 1.0 - hz;
  cos_r = one_minus_hz + (((1.0 - one_minus_hz) - hz) + (z * rc - r * y));
}

/// The kernel of SinCos for |x| <= kSinCosFastLimit, on one double (D = double, U = uint64_t) or
/// on several at once (D, U = GCC/Clang vectors: one pass of SSE2 for two). No branches.
template <class D, class U>
inline void SinCosKernel(D x, D& sin_x, D& cos_x) {
  // n = round(x * 2/pi) by the 1.5*2^52 trick (round to nearest, no SSE4.1 needed); its low bits
  // are the quadrant.
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52
  const D shifted = x * kTwoOverPi + kRound;
  const D fn = shifted - kRound;
  const U q = std::bit_cast<U>(shifted);
  // pi/2 = P1 + P2 + P3: P1, P2 have 33 significant bits (fdlibm's pio2_1, pio2_2), so fn * P1 and
  // fn * P2 are exact for |fn| < 2^20, and t = x - fn*P1 is exact (Sterbenz). The reduced
  // argument is kept as r + y (y its rounding error, as fdlibm's __ieee754_rem_pio2).
  constexpr double kP1 = 1.57079632673412561417e+00;
  constexpr double kP2 = 6.07710050630396597660e-11;
  constexpr double kP3 = 2.02226624879595063154e-21;
  // r comes by the shortest chain (t, hi, r: it is on the critical path of every evaluation);
  // the tail y, needed only at the end of the kernels, is computed beside it.
  const D t = x - fn * kP1;
  const D p2 = fn * kP2;
  const D p3 = fn * kP3;
  const D hi = t - p2;  // TwoSum: t - p2 = hi + e exactly
  const D r = hi - p3;
  const D bb = hi - t;
  const D e = (t - (hi - bb)) - (p2 + bb);
  const D y = ((hi - r) - p3) + e;
  D sin_r, cos_r;
  SinCosQuarter(r, y, sin_r, cos_r);
  // Quadrant q: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s); selected and negated bitwise.
  const U odd = U{} - (q & 1);  // all ones in odd quadrants
  const U us = std::bit_cast<U>(sin_r);
  const U uc = std::bit_cast<U>(cos_r);
  const U sign_s = (q & 2) << 62;        // negate sin in quadrants 2, 3
  const U sign_c = ((q + 1) & 2) << 62;  // negate cos in quadrants 1, 2
  sin_x = std::bit_cast<D>(((uc & odd) | (us & ~odd)) ^ sign_s);
  cos_x = std::bit_cast<D>(((us & odd) | (uc & ~odd)) ^ sign_c);
}

/// SinCosKernel for |x| <= kSinCosQuarterLimit, without the reduction: there n = 0, so the
/// reduction gives r = x and y = +0 exactly (x - 0*P1 - 0*P2 - 0*P3, and a zero tail), and the
/// quadrant is the first. The same bits as SinCosKernel without the reduction's instructions,
/// whose seven dependent operations are then off the critical path of a balancing robot's
/// evaluation (its pitch and heading are small). tests/perf_test.cpp checks the equality bit for
/// bit.
template <class D>
inline void SinCosSmall(D x, D& sin_x, D& cos_x) {
  SinCosQuarter(x, D{}, sin_x, cos_x);
}

}  // namespace detail

/// sin and cos of x [rad], within 1 ulp of the correctly rounded values (see the file comment).
inline SinCosT<double> SinCos(double x) {
  SinCosT<double> r;
  if (std::abs(x) <= kSinCosQuarterLimit) {
    detail::SinCosSmall(x, r.s, r.c);
  } else if (std::abs(x) <= kSinCosFastLimit) {
    detail::SinCosKernel<double, std::uint64_t>(x, r.s, r.c);
  } else {  // also inf/NaN
    r = {std::sin(x), std::cos(x)};
  }
  return r;
}

/// sin and cos of two angles (SinCos2). An aggregate, not a std::pair: its members are built
/// in place from SinCos's results (pair's constructor copied them, through the stack for the
/// 64-byte lanes).
template <class S>
struct SinCosPairT {
  SinCosT<S> first;   ///< of the first angle
  SinCosT<S> second;  ///< of the second angle
};

/// sin and cos of two angles: {SinCos(a), SinCos(b)}, for any scalar.
template <class S>
inline SinCosPairT<S> SinCos2(const S& a, const S& b) {
  return {SinCos(a), SinCos(b)};
}

/// The same for doubles, in one 2-wide pass where the compiler has vector extensions (GCC,
/// Clang): bit for bit the values of SinCos(a), SinCos(b), both angles in the same instructions.
inline SinCosPairT<double> SinCos2(double a, double b) {
#if defined(__GNUC__)
  typedef double D2 __attribute__((vector_size(16)));
  typedef std::uint64_t U2 __attribute__((vector_size(16)));
  D2 s, c;
  // The larger |angle| as bits (non-negative doubles order as their bits; NaN above all).
  constexpr std::uint64_t kAbs = 0x7fffffffffffffffULL;
  const std::uint64_t m =
      std::max(std::bit_cast<std::uint64_t>(a) & kAbs, std::bit_cast<std::uint64_t>(b) & kAbs);
  if (m <= std::bit_cast<std::uint64_t>(kSinCosQuarterLimit)) {
    detail::SinCosSmall(D2{a, b}, s, c);
    return {{s[0], c[0]}, {s[1], c[1]}};
  }
  if (m <= std::bit_cast<std::uint64_t>(kSinCosFastLimit)) {
    detail::SinCosKernel<D2, U2>(D2{a, b}, s, c);
    return {{s[0], c[0]}, {s[1], c[1]}};
  }
#endif
  return {SinCos(a), SinCos(b)};
}

}  // namespace twip::numerics
