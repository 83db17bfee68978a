#include "engine/solve/blas_threads.h"

#include <dlfcn.h>

#include <mutex>

namespace mpstopo {

void limit_blas_to_one_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Looked up rather than linked: the BLAS is whichever the system's alternatives point at.
    using SetThreads = void (*)(int);
    if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<SetThreads>(f)(1);
    // CHOLMOD's own OpenMP regions (libgomp, linked by SuiteSparse) start a team sized to the
    // machine that spins and yields between calls as OpenBLAS's did; the calling thread's team
    // is made one thread too.
    if (void* f = dlsym(RTLD_DEFAULT, "omp_set_num_threads")) reinterpret_cast<SetThreads>(f)(1);
  });
}

}  // namespace mpstopo
