// OpenMP in the engine. The loops it splits write only to the particle (or pair) of their own
// iteration, and every sum runs over a fixed order that does not depend on the split, so a run
// gives the same bits with any thread count. The macro keeps headers that hold parallel loops
// free of unknown-pragma warnings in translation units built without OpenMP (tests that build an
// engine themselves); there the loops run on one thread.
#pragma once

#ifdef _OPENMP
#define SHEARBAND_PARALLEL_FOR _Pragma("omp parallel for schedule(static)")
#define SHEARBAND_PARALLEL_FOR_BLOCKS _Pragma("omp parallel for schedule(dynamic, 1)")
#else
#define SHEARBAND_PARALLEL_FOR
#define SHEARBAND_PARALLEL_FOR_BLOCKS
#endif

namespace shearband::sph {

// The thread count of the engine's loops: `count` > 0 sets it, 0 keeps OMP_NUM_THREADS (or the
// OpenMP default). Returns the count in effect; 1 in a build without OpenMP.
int use_threads(int count);

}  // namespace shearband::sph
