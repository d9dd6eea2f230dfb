// awj/coupling/nozzle_tracking.hpp: the bookkeeping of a nozzle run, as Simulation couplings, in
// one include:
// - grain_source.hpp: GrainSource, DEM grains from a dem::Injector before each step;
// - exit_statistics.hpp: the exits and their statistics (steadiness, classes at equal size);
// - nozzle_tracker.hpp: NozzleTracker, wear map, grain classes, exits and lost grains by opening;
// - first_water.hpp: FirstWaterMarker, the first water each grain met.
#pragma once
#include "exit_statistics.hpp"
#include "first_water.hpp"
#include "grain_source.hpp"
#include "nozzle_tracker.hpp"
