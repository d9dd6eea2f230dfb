// awj/mpi/checks.hpp: the bad-input checks the couplings across ranks (mpi/sph_dem_penalty.hpp,
// mpi/sph_fem_penalty.hpp) share, each collective so that every rank refuses alike (a rank
// refusing alone would leave the others waiting in the next exchange). Needs MPI; not part of
// <awj/awj.hpp>.
#pragma once
#include <mpi.h>

#include <cmath>
#include <string>

#include "../core/errors.hpp"
#include "../core/types.hpp"
#include "runs.hpp"

namespace awj::mpi::detail {

/// Refuses on every rank a coupling given a decomposition not yet distributed (layer_builds == 0
/// on some rank): awj::invalid_argument naming it (`what`: "the water decomposition"). Collective.
inline void require_distributed(MPI_Comm comm, long long layer_builds, const char* what) {
  int bad = layer_builds > 0 ? 0 : 1, any = 0;
  check(MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, comm), "MPI_Allreduce");
  if (any) throw invalid_argument("layer_builds() of " + std::string(what), layer_builds, ">= 1 (distribute() before the coupling is made)");
}

/// Refuses on every rank a step that is not finite and > 0 on some rank, or not the same on
/// every rank: awj::invalid_argument naming dt_s, this rank's value and the range. Collective.
inline void require_common_step(MPI_Comm comm, real dt_s) {
  const bool ok = std::isfinite(dt_s) && dt_s > 0;
  double v[3] = {ok ? 0.0 : 1.0, ok ? -dt_s : 0.0, ok ? dt_s : 0.0}, g[3];
  check(MPI_Allreduce(v, g, 3, MPI_DOUBLE, MPI_MAX, comm), "MPI_Allreduce");
  if (g[0] > 0) throw invalid_argument("dt_s", dt_s, "finite and > 0 on every rank");
  if (-g[1] != g[2])
    throw invalid_argument("dt_s", dt_s, "the same on every rank (given from " + awj::detail::to_text(-g[1]) + " to " + awj::detail::to_text(g[2]) + " s)");
}

}  // namespace awj::mpi::detail
