// awj/sph.hpp: the SPH water module (kernels, equations of state, density diffusion, boundaries,
// the weakly-compressible solver). See docs/sph.md.
#pragma once
#include "eos.hpp"
#include "sph/boundary.hpp"
#include "sph/diffusion.hpp"
#include "sph/kernels.hpp"
#include "sph/solver.hpp"

// The configurations a build compiles once (awj/instances/mode.hpp; nothing without the macro).
#ifdef AWJ_EXTERN_INSTANCES
#include "instances/sph.hpp"
#endif
