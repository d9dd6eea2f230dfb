// awj/instances/fem.hpp: the FEM solver configurations compiled once by a build that asks for it
// (awj/instances/mode.hpp): Johnson-Cook steel with Mie-Gruneisen and damage, Johnson-Cook with a
// linear bulk response, and linear elasticity, under Flanagan-Belytschko hourglass control.
#pragma once
#include "../fem.hpp"
#include "mode.hpp"

#ifdef AWJ_INSTANCE
AWJ_INSTANCE class awj::fem::Solver<awj::fem::JohnsonCook1983, awj::eos::MieGruneisen, awj::fem::FlanaganBelytschkoStiffness1981, awj::fem::JohnsonCookDamage1985>;
AWJ_INSTANCE class awj::fem::Solver<awj::fem::JohnsonCook1983, awj::eos::MieGruneisen, awj::fem::FlanaganBelytschkoViscous1981, awj::fem::JohnsonCookDamage1985>;
AWJ_INSTANCE class awj::fem::Solver<awj::fem::JohnsonCook1983, awj::eos::LinearBulk, awj::fem::FlanaganBelytschkoViscous1981, awj::fem::NoDamage>;
AWJ_INSTANCE class awj::fem::Solver<awj::fem::LinearElastic, awj::eos::LinearBulk, awj::fem::FlanaganBelytschkoStiffness1981, awj::fem::NoDamage>;
AWJ_INSTANCE class awj::fem::Solver<awj::fem::LinearElastic, awj::eos::LinearBulk, awj::fem::FlanaganBelytschkoViscous1981, awj::fem::NoDamage>;
#endif
