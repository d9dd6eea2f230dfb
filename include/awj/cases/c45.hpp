// awj/cases/c45.hpp: the reference study's workpiece material, C45 steel, as the FEM solver the
// study's scenes run it with (the plate under a stream of grains, the whole stage, one grain's
// impact).
//
// Johnson-Cook plasticity of C45 (Jaspers & Dautzenberg 2002, J. Mater. Process. Technol. 122;
// docs/reference-data.md): A 553.1 MPa, B 600.8 MPa, n 0.234, C 0.0134, m 1.0, melting
// 1733 K; E 210 GPa, Poisson 0.30, c_p 486 J/(kg K). A Mie-Gruneisen steel EOS (density 7850,
// c0 4569 m/s, s 1.49, gamma0 2.17; docs/reference-data.md), Flanagan-Belytschko stiffness
// hourglass control (kappa 0.05) and Johnson-Cook damage with the 1045 steel constants (element
// erosion).
//
//   cases::c45_solver s = cases::c45_workpiece(fem::box_mesh(...), options);
#pragma once
#include <utility>

#include "../eos/mie_gruneisen.hpp"
#include "../fem/material.hpp"
#include "../fem/mesh.hpp"
#include "../fem/solver.hpp"

namespace awj::cases {

/// The Johnson-Cook parameters of C45 (header comment).
inline fem::JohnsonCook1983::parameters c45_johnson_cook() {
  fem::JohnsonCook1983::parameters p;
  p.E_Pa = 210e9;
  p.poisson = 0.30;
  p.A_Pa = 553.1e6;
  p.B_Pa = 600.8e6;
  p.n = 0.234;
  p.C = 0.0134;
  p.m = 1.0;
  p.melt_K = 1733;
  p.specific_heat_J_kgK = 486;
  return p;
}

/// The FEM solver of a C45 workpiece.
using c45_solver = fem::Solver<fem::JohnsonCook1983, eos::MieGruneisen, fem::FlanaganBelytschkoStiffness1981, fem::JohnsonCookDamage1985>;

/// A C45 workpiece on `mesh` (header comment), with Johnson-Cook parameters `jc` (C45's by default).
inline c45_solver c45_workpiece(fem::hex_mesh mesh, const fem::solver_options& opt,
                                const fem::JohnsonCook1983::parameters& jc = c45_johnson_cook()) {
  return c45_solver(std::move(mesh), fem::JohnsonCook1983(jc), eos::MieGruneisen(7850, 4569, 1.49, 2.17), fem::FlanaganBelytschkoStiffness1981(0.05),
                    fem::JohnsonCookDamage1985(fem::JohnsonCookDamage1985::steel_1045()), opt);
}

}  // namespace awj::cases
