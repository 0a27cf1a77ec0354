// The allocator policy of the twip programs for the commands that run many simulations.
#pragma once

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace twip::cli {

/// Asks glibc's malloc to keep freed memory instead of returning it to the system. The recorded
/// samples of a batch of runs are blocks above malloc's default mmap threshold, so without this
/// they are mapped and unmapped for every batch and each of their pages faults in anew. It is a
/// setting for the whole process, so the program makes it (twip sweep, twip roa,
/// twip_mpi_sweep, once at start), not the library. No effect without glibc.
inline void KeepFreedMemory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // blocks up to 256 MB from the heap, not mmap
  mallopt(M_TRIM_THRESHOLD, 1 << 30);    // and the heap's free top kept up to 1 GB
#endif
}

}  // namespace twip::cli
