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
  });
}

}  // namespace mpstopo
