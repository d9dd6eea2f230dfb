// awj/instances/sph.hpp: the SPH solver configurations compiled once by a build that asks for it
// (awj/instances/mode.hpp): Wendland C2 and Tait water in 3D with Molteni-Colagrossi diffusion,
// in 2D with Fourtakas' diffusion, and their cell lists.
#pragma once
#include "../sph.hpp"
#include "mode.hpp"

#ifdef AWJ_INSTANCE
AWJ_INSTANCE class awj::neighbour::CellList<2>;
AWJ_INSTANCE class awj::neighbour::CellList<3>;
AWJ_INSTANCE class awj::sph::Solver<3, awj::sph::WendlandC2<3>, awj::eos::Tait, awj::sph::MolteniColagrossi2009>;
AWJ_INSTANCE class awj::sph::Solver<2, awj::sph::WendlandC2<2>, awj::eos::Tait, awj::sph::Fourtakas2019<2>>;
#endif
