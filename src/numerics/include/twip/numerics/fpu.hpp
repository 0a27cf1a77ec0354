// Control of the floating-point unit: flushing subnormal numbers to zero for a scope.
#pragma once

#ifdef __SSE__
#include <xmmintrin.h>
#endif

namespace twip::numerics {

/// Flushes subnormal numbers to zero while it lives: sets FTZ (results) and DAZ (inputs) in the
/// x86 SSE control register MXCSR, and restores the caller's MXCSR on destruction. A decaying
/// state (a stabilised robot, a damped oscillation) otherwise passes through subnormals
/// (|x| < 2.2e-308), where x86 takes a slow microcode path for each floating-point operation.
/// Values that small are far below any tolerance, so flushing them changes no result that
/// matters; normal numbers are unaffected. SolveOde holds one for the whole solve; callers that
/// drive Rk4Step or DormandPrince54 themselves in a long loop should hold one too. On targets
/// without SSE it does nothing (there the equivalent would be the FZ bit of AArch64's FPCR, not
/// set).
class ScopedFlushDenormals {
 public:
  ScopedFlushDenormals() {
#ifdef __SSE__
    saved_ = _mm_getcsr();
    _mm_setcsr(saved_ | kFtzDaz);
#endif
  }
  ~ScopedFlushDenormals() {
#ifdef __SSE__
    _mm_setcsr(saved_);
#endif
  }
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

  /// Whether FTZ and DAZ are both set now (false without SSE).
  static bool Active() {
#ifdef __SSE__
    return (_mm_getcsr() & kFtzDaz) == kFtzDaz;
#else
    return false;
#endif
  }

 private:
  static constexpr unsigned kFtzDaz = 0x8040;  // FTZ (bit 15) | DAZ (bit 6)
  unsigned saved_ = 0;
};

}  // namespace twip::numerics
