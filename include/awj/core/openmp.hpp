// awj/core/openmp.hpp: the OpenMP queries the solvers use, with their serial values when the
// project is built without OpenMP.
#pragma once
#ifdef _OPENMP
#include <omp.h>
#endif

namespace awj::detail {

/// Threads a parallel region would get (omp_get_max_threads).
inline int thread_count() noexcept {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}
/// This thread's number in its team.
inline int thread_id() noexcept {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
/// Threads of the current team (1 outside a parallel region).
inline int team_size() noexcept {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

}  // namespace awj::detail
