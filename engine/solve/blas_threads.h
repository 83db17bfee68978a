// The BLAS behind SuiteSparse's dense kernels (OpenBLAS on Debian) runs a pool of threads of its
// own, sized to the machine whatever TBB is told, that spins between calls: measured on the
// 160 x 100 design with --threads 1, 8.4 s of CPU in 5.1 s of wall clock, 2.3 s of it system time.
// The factorisations it serves here are the coarse levels' (at most 20 000 dofs) and the direct
// solves of small bodies, whose BLAS calls are too small to share: it is given one thread, so that
// `--threads` (TBB's limit) bounds every pool the program runs, and a reduction inside the BLAS
// cannot depend on its thread count.
#pragma once

namespace mpstopo {

// Once per process; a BLAS without a thread setting (the reference BLAS) is left as it is.
void limit_blas_to_one_thread();

}  // namespace mpstopo
