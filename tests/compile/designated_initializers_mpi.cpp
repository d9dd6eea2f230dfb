// The MPI decompositions' option structs are aggregates written with designated initializers in
// declaration order, as compile/designated_initializers.cpp does for the others (needs <mpi.h>
// and Zoltan's zoltan.h: tests/CMakeLists.txt runs it when both are there).
#include <awj/mpi/dem.hpp>
#include <awj/mpi/fem.hpp>
#include <awj/mpi/sph.hpp>
#include <type_traits>

using namespace awj;

static_assert(std::is_aggregate_v<mpi::dem_options> && std::is_aggregate_v<mpi::sph_options> && std::is_aggregate_v<mpi::fem_options>);

[[maybe_unused]] void write_them() {
  const mpi::dem_options d{.rebalance_threshold = 1.2, .imbalance_tolerance = 1.1};
  const mpi::sph_options s{.ghost_skin = 0.3, .rebalance_threshold = 1.2};
  const mpi::fem_options f{.element_weights = {}, .imbalance_tolerance = 1.1};
  (void)d, (void)s, (void)f;
}

int main() { return 0; }
