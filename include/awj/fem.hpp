// awj/fem.hpp: the explicit FEM solid module: hexahedral meshes, constitutive models,
// equations of state, damage, hourglass control and the solver. See docs/fem.md.
#pragma once
#include "eos.hpp"
#include "fem/element.hpp"
#include "fem/hourglass.hpp"
#include "fem/material.hpp"
#include "fem/mesh.hpp"
#include "fem/solver.hpp"

// The configurations a build compiles once (awj/instances/mode.hpp; nothing without the macro).
#ifdef AWJ_EXTERN_INSTANCES
#include "instances/fem.hpp"
#endif
