#pragma once
// Floating point for the control loops: flush subnormal results to zero and read subnormal
// inputs as zero. A GPC output that decays towards 0 while a finger holds reaches the
// subnormal range (seen: a duty of 4.9e-324 after 60 s of hold), where x86 arithmetic takes
// microcode assists tens of times slower than normal numbers, which is a needless risk in
// a loop with a deadline. What is lost is below 2.2e-308, nothing in a duty in %. The setting
// is per thread (threads created later inherit it); the nodes (NodeCli) and digitus-sim
// set it at start, so offline and distributed runs compute alike.
#include <cstdint>
#if defined(__x86_64__) || defined(__SSE2__)
#include <xmmintrin.h>
#endif

namespace digitus {

inline void flush_subnormals_to_zero() noexcept {
#if defined(__x86_64__) || defined(__SSE2__)
  // MXCSR bit 15 FTZ, bit 6 DAZ (Intel SDM vol. 1, 10.2.3 "MXCSR Control and Status Register").
  _mm_setcsr(_mm_getcsr() | 0x8040U);
#elif defined(__aarch64__)
  // FPCR bit 24 FZ (Arm ARM, "FPCR, Floating-point Control Register").
  std::uint64_t fpcr = 0;
  __asm__ __volatile__("mrs %0, fpcr" : "=r"(fpcr));
  fpcr |= (std::uint64_t{1} << 24);
  __asm__ __volatile__("msr fpcr, %0" : : "r"(fpcr));
#endif
}

}  // namespace digitus
