// awj/models.hpp: umbrella of the reduced models (jet speed, grain acceleration in the focusing
// tube, jet structure, kerf height field on a wear::WearLaw, the kerf's water sheet) and the
// classical kerf-depth models (Hashish 1989, Zeng-Kim 1993). The reference study's kerf case
// that chains them is awj/cases/kerf_case.hpp, outside this umbrella. See docs/models.md.
#pragma once

#include "models/classical_kerf.hpp"
#include "models/grain_acceleration.hpp"
#include "models/jet_speed.hpp"
#include "models/jet_structure.hpp"
#include "models/kerf.hpp"
#include "models/divergent_jet.hpp"
#include "models/kerf_water.hpp"
#include "models/nozzle_jet.hpp"
