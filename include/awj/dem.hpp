// awj/dem.hpp: the DEM module (garnet grains): contact laws, rolling resistance, walls, injector,
// solver. See docs/dem.md.
#pragma once
#include "dem/contact/concepts.hpp"
#include "dem/contact/hertz_mindlin.hpp"
#include "dem/contact/linear_spring_dashpot.hpp"
#include "dem/contact/thornton.hpp"
#include "dem/contact/rolling.hpp"
#include "dem/breakage.hpp"
#include "dem/grid.hpp"
#include "dem/injector.hpp"
#include "dem/recorded_source.hpp"
#include "dem/solver.hpp"
#include "dem/wall_impact.hpp"
#include "dem/walls.hpp"

// The configurations a build compiles once (awj/instances/mode.hpp; nothing without the macro).
#ifdef AWJ_EXTERN_INSTANCES
#include "instances/dem.hpp"
#endif
