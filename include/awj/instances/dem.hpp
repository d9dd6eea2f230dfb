// awj/instances/dem.hpp: the DEM solver configurations compiled once by a build that asks for it
// (awj/instances/mode.hpp): Hertz-Mindlin without and with the elastic-plastic spring-dashpot
// rolling resistance, and Thornton's elastic-plastic contact.
#pragma once
#include "../dem.hpp"
#include "mode.hpp"

#ifdef AWJ_INSTANCE
AWJ_INSTANCE class awj::dem::Solver<awj::dem::HertzMindlin>;
AWJ_INSTANCE class awj::dem::Solver<awj::dem::HertzMindlin, awj::dem::ElasticPlasticSpringDashpot>;
AWJ_INSTANCE class awj::dem::Solver<awj::dem::ThorntonMindlin>;
#endif
