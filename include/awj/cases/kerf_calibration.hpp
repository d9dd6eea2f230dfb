// awj/cases/kerf_calibration.hpp: the kerf case's one calibrated constant, with its provenance.
//
// What:   the erosion flow stress of C45, Finnie's p in wear::FinnieBitter with Bitter's
//         deformation factor eps = p (Hashish's choice), Pa. Finnie's p is the flow pressure at
//         the grain's contact, not the static flow stress; the static Johnson-Cook value
//         A + B = 1.154 GPa is its lower bound, and values near the hardness are usual.
// Where:  the base point of the reference study, 360 MPa, 0.18 kg/min, 80 mm/min, 3 mm standoff,
//         whose whole-stage depth of cut is 19.198 mm (docs/reference-study.md, "Results to
//         reproduce", end point of the abrasive-flow series). Nothing else is fitted: every other
//         depth, every width and every drag-back angle is predicted.
// Model:  run_kerf_case defaults: spray closure in the tube, the kerf water sheet with Ra = 5 um,
//         wear::FinnieBitter with repeated impacts on the inclined front, the divergent bore jet
//         (divergent_jet.hpp: the bore with the grains' spread, sigma_theta = tan(2 deg) / 2), the
//         sheet's grains intercepting a fraction of those arriving (grain-grain interference),
//         10 um grid.
// How:    `kerf_sweep --calibrate` bisects the flow stress until cases::run_kerf_case(kerf_process{})
//         cuts 19.198 mm (1e-5 relative) and prints the value; the test "models: the stored kerf
//         calibration reproduces the base-point depth" re-checks it.
// Change this value only by rerunning that command after a change of the model or its defaults.
#pragma once
#include "../core/types.hpp"

namespace awj::cases {

inline constexpr real kerf_calibration_depth_mm = 19.198;  ///< study, base point
inline constexpr real kerf_calibrated_flow_stress_Pa = 2.66955e9;  ///< Pa, kerf_sweep --calibrate (10 um grid)

}  // namespace awj::cases
