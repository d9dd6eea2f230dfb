// awj/coupling.hpp: the couplings between solvers (umbrella header).
#pragma once
#include "coupling/dem_fem_contact.hpp"
#include "coupling/fem_surface.hpp"
#include "coupling/grain_sizes.hpp"
#include "coupling/drag.hpp"
#include "coupling/nozzle_tracking.hpp"
#include "coupling/prescribed_flow.hpp"
#include "coupling/sph_dem_drag.hpp"
#include "coupling/sph_dem_penalty.hpp"
#include "coupling/sph_fem_penalty.hpp"
#include "coupling/spray_edge.hpp"
