# CTest of the examples' headline numbers: runs one example with cheap settings and checks what it
# writes against an independent reference (a formula written out here, a measurement, a
# conservation law), each band argued where it is set.
#   cmake -DEXE=<example> -DOUT=<folder> -DARGS=<arguments> -DCASE=<case> -P check_headlines.cmake
# CASE: nozzle_mixing, kerf_sweep, jet_speed, taylor_bar, dam_break, grain_impact, plate_stream_grains,
# plate_stream_water. The references' values are written out as decimals (CMake's math() has
# integers only); each comment gives the formula and its inputs.
include(${CMAKE_CURRENT_LIST_DIR}/summary_number.cmake)
run_example("${CASE}: the example")

set(_failures "")
# records a failure unless lo <= value <= hi (if() compares as double)
function(within what value lo hi)
  if(value LESS lo OR value GREATER hi)
    message(STATUS "FAIL ${what} = ${value} outside [${lo}, ${hi}]")
    set(_failures "${_failures}${what} = ${value} outside [${lo}, ${hi}]\n" PARENT_SCOPE)
  else()
    message(STATUS "ok   ${what} = ${value} in [${lo}, ${hi}]")
  endif()
endfunction()
# integer round-toward-zero of value x 10^exp10 (for sums of decimals with math(EXPR))
function(fixed out value exp10)
  if(NOT value MATCHES "^([-+]?)([0-9]*)\\.?([0-9]*)([eE]([-+]?[0-9]+))?$")
    message(FATAL_ERROR "not a number: ${value}")
  endif()
  set(_sign "${CMAKE_MATCH_1}")
  set(_digits "${CMAKE_MATCH_2}${CMAKE_MATCH_3}")
  string(LENGTH "${CMAKE_MATCH_3}" _nf)
  set(_e "${CMAKE_MATCH_5}")
  if(_e STREQUAL "")
    set(_e 0)
  endif()
  math(EXPR _shift "${_e} - ${_nf} + ${exp10}")
  if(_shift GREATER_EQUAL 0)
    foreach(_i RANGE 1 ${_shift})
      string(APPEND _digits "0")
    endforeach()
  else()
    string(LENGTH "${_digits}" _n)
    math(EXPR _keep "${_n} + ${_shift}")
    if(_keep LESS_EQUAL 0)
      set(_digits "0")
    else()
      string(SUBSTRING "${_digits}" 0 ${_keep} _digits)
    endif()
  endif()
  # leading zeros off (one at a time: REGEX REPLACE re-anchors ^ after each match)
  string(LENGTH "${_digits}" _n)
  while(_n GREATER 1 AND _digits MATCHES "^0")
    string(SUBSTRING "${_digits}" 1 -1 _digits)
    string(LENGTH "${_digits}" _n)
  endwhile()
  string(LENGTH "${_digits}" _n)
  if(_n GREATER 18)
    message(FATAL_ERROR "fixed(${value}, ${exp10}): too many digits for 64-bit integers")
  endif()
  if(_sign STREQUAL "-")
    set(_digits "-${_digits}")
  endif()
  set(${out} ${_digits} PARENT_SCOPE)
endfunction()

if(CASE STREQUAL "nozzle_mixing")
  # --quick, one-way: jet 600 m/s (prescribed, --jet-speed-m-s), 0.18 kg/min garnet injected at the
  # junction at 30 m/s, 400 us, exits counted from 200 us (docs/validation/nozzle-mixing.md).
  file(READ ${OUT}/summary.json _s)
  number(_u0 water_inlet_speed_m_s)
  number(_mw water_mass_flow_kg_min)
  number(_uw water_exit_speed_m_s)
  number(_va abrasive_exit_speed_m_s mean)
  number(_se abrasive_exit_speed_m_s standard_error)
  number(_n abrasive_exit_speed_m_s count)
  number(_ratio abrasive_to_water_exit_speed_ratio)
  # Water mass flow: the orifice's Cd rho A u = 0.7 x 998.2 kg/m3 x (pi/4 0.33^2 mm^2 =
  # 8.552986e-8 m^2) x 600 m/s = 0.03585788 kg/s = 2.151473 kg/min. The example evaluates the same
  # formula in double precision and writes it exactly: 1e-6 relative is the rounding of the
  # constants written here.
  within("water mass flow (kg/min) against Cd rho A u = 2.151473" ${_mw} 2.151471 2.151475)
  within("water inlet speed (m/s), the prescribed 600" ${_u0} 600 600)
  # Water exit speed (the tube water of the reduced model, which the grains' drag field follows).
  # Momentum: the tube's water and grains exchange momentum only with each other
  # (docs/validation/tube-grain-ode.md: m_w u + m_a v conserved), so with the loading ratio
  # r = 0.18 / 2.151473 = 0.083664 the water leaves at u0 - r (v_out - v_in). The grains enter
  # moving down the tube (v_in >= 0) and never pass the water (v_out <= u_out), so
  # u0 / (1 + r) = 553.68 m/s <= u_out < u0 = 600 m/s. The study's water: about 580 m/s; the docs'
  # tolerance 5 % (551-609 m/s) lies wider than the momentum bound at its low end.
  within("water exit speed (m/s) against momentum: [u0 / (1 + r), u0)" ${_uw} 553.68 599.999)
  # Grain/water exit speed ratio against the study's 542/580 = 0.934 to 561/580 = 0.967 (parts a
  # and b). The quick run has few exits (7 in 200 us), but the ratio is a mean over them: its
  # standard error is s.e. / u_out (0.92 / 558.6 = 0.0016 with the default Thornton contacts), so
  # the band is the study's range widened by two of those, computed here (in millionths). The
  # band does not depend on the contact law: the study's range and the run's own standard error.
  # At least 5 exits for the standard error to mean anything. What the quick run cannot support:
  # the two classes (class b needs the 2500 us fill of the default run), steadiness and where the
  # wall wears most.
  within("grain exits counted" ${_n} 5 100000)
  fixed(_se_u ${_se} 6)
  fixed(_uw_u ${_uw} 6)
  fixed(_ratio_ppm ${_ratio} 6)
  math(EXPR _widen "2 * ${_se_u} * 1000000 / ${_uw_u}")
  math(EXPR _lo "934000 - ${_widen}")
  math(EXPR _hi "967000 + ${_widen}")
  within("grain / water exit speed ratio (millionths) against the study's 934000-967000 +- 2 s.e." ${_ratio_ppm} ${_lo} ${_hi})
  # the grains are driven by the water's drag, so they leave slower than it (the study: "the
  # water is slightly faster than the grains")
  within("grain exit speed (m/s) below the water's" ${_va} 0 ${_uw})
  # Grain mass balance: injected = present + exited + lost + fines, with sums of at most a few hundred
  # masses of ~1.3e-8 kg (1.2e-6 kg in all): round-off n eps M = 300 x 1.1e-16 x 1.2e-6 kg =
  # 4e-20 kg at worst for each sum, so 1e-19 kg; a grain counted twice or not at all is 1e-8 kg.
  number(_err grain_mass_balance balance_error_kg)
  within("grain mass balance error (kg)" ${_err} -1e-19 1e-19)
  number(_ni grain_mass_balance injected_count)
  number(_np grain_mass_balance present_count)
  number(_ne grain_mass_balance exited_count)
  number(_nfr grain_mass_balance fragments_count)
  number(_nbr grain_mass_balance broken_count)
  math(EXPR _gap "${_ni} + ${_nfr} - ${_nbr} - ${_np} - ${_ne}")
  number(_lost grain_mass_balance lost_kg)
  if(_lost EQUAL 0)
    within("grains injected + fragments - broken - present - exited (none lost)" ${_gap} 0 0)
  endif()
elseif(CASE STREQUAL "kerf_sweep")
  # The Table 2 sweeps on the default 10 um grid (docs/validation/kerf.md). The one fitted
  # constant (the erosion flow stress, cases/kerf_calibration.hpp) makes the base point (360 MPa,
  # 3 mm, 80 mm/min, 0.18 kg/min) cut the study's 19.198 mm; that depth is the calibration and is
  # not scored as a prediction here (the unit test "the stored kerf calibration reproduces the
  # base-point depth" checks it). Every other number below is a prediction.
  file(STRINGS ${OUT}/kerf_sweep.csv _lines)
  list(GET _lines 0 _header)
  if(NOT _header STREQUAL "sweep,pressure_MPa,abrasive_kg_min,traverse_mm_min,standoff_mm,depth_mm,top_width_mm,jet_lag_deg")
    set(_failures "${_failures}kerf_sweep.csv header: ${_header}\n")
  endif()
  list(REMOVE_AT _lines 0)
  foreach(_line ${_lines})
    string(REPLACE "," ";" _row "${_line}")
    list(GET _row 0 _sweep)
    list(GET _row 1 _p)
    list(GET _row 2 _m)
    list(GET _row 3 _u)
    list(GET _row 4 _h)
    list(GET _row 5 _d)
    list(GET _row 6 _w)
    list(GET _row 7 _lag)
    if(_sweep STREQUAL "pressure")
      set(_key "${_p}")
    elseif(_sweep STREQUAL "standoff")
      set(_key "${_h}")
    elseif(_sweep STREQUAL "traverse")
      set(_key "${_u}")
    else()
      set(_key "${_m}")
    endif()
    set(depth_${_sweep}_${_key} ${_d})
    set(width_${_sweep}_${_key} ${_w})
    set(lag_${_sweep}_${_key} ${_lag})
  endforeach()
  # The study's end points (reference-study.md), 20 % on depth and 30 % on top width: the study's
  # own error against its experiments (the model is then as close to the cuts as the study is).
  # 360 MPa / 0.12 kg/min (pressure series): depth 19.198 (15.358-23.038), width 1.652 (1.156-2.148);
  # 200 MPa / 0.12 kg/min: 15.198 (12.158-18.238), 1.410 (0.987-1.833);
  # 360 MPa / 0.045 kg/min: width 1.462 mm (1.023-1.901); its depth (17.896 mm) is the known
  # disagreement the unit tests assert (about 40 % shallow);
  # the calibration point's width (its depth is fitted): 1.563 (1.094-2.032).
  within("depth at 360 MPa 0.12 kg/min (mm) against 19.198" ${depth_pressure_360} 15.358 23.038)
  within("depth at 200 MPa 0.12 kg/min (mm) against 15.198" ${depth_pressure_200} 12.158 18.238)
  within("width at 360 MPa 0.045 kg/min (mm) against 1.462" ${width_abrasive_0.045} 1.023 1.901)
  within("width at 360 MPa 0.12 kg/min (mm) against 1.652" ${width_pressure_360} 1.156 2.148)
  within("width at 200 MPa 0.12 kg/min (mm) against 1.410" ${width_pressure_200} 0.987 1.833)
  within("width at the calibration point (mm) against 1.563" ${width_abrasive_0.18} 1.094 2.032)
  # The study's trends (depth grows with jet energy: pressure, abrasive flow, slower traverse),
  # over the predicted points only: the pressure series (at 0.12 kg/min, all five predicted),
  # the abrasive series without its 0.18 kg/min end and the traverse series without its
  # 80 mm/min start (both the calibration point). Each step must go the study's way.
  foreach(_pair "200;240" "240;280" "280;320" "320;360")
    list(GET _pair 0 _a)
    list(GET _pair 1 _b)
    within("depth at ${_b} MPa above ${_a} MPa (mm)" ${depth_pressure_${_b}} ${depth_pressure_${_a}} 1e9)
  endforeach()
  foreach(_pair "0.045;0.09" "0.09;0.135")
    list(GET _pair 0 _a)
    list(GET _pair 1 _b)
    within("depth at ${_b} kg/min above ${_a} kg/min (mm)" ${depth_abrasive_${_b}} ${depth_abrasive_${_a}} 1e9)
  endforeach()
  # Faster traverse: shallower, but never faster than the energy per unit length falls (1/u:
  # the cross-section is the energy delivered per metre times an efficiency that only improves
  # as the cut gets shallower), and a drag-back angle that grows (the front leans back more).
  foreach(_pair "120;160" "160;200" "200;240")
    list(GET _pair 0 _a)
    list(GET _pair 1 _b)
    within("depth at ${_b} mm/min below ${_a} mm/min (mm)" ${depth_traverse_${_b}} 0 ${depth_traverse_${_a}})
    within("jet lag at ${_b} mm/min above ${_a} mm/min (deg)" ${lag_traverse_${_b}} ${lag_traverse_${_a}} 90)
  endforeach()
  # depth(240) / depth(120) >= 120 / 240 = 0.5 (the 1/u bound), in micrometres: 2 d(240) >= d(120)
  scaled_integer(_d240_um ${depth_traverse_240} 3)
  scaled_integer(_d120_um ${depth_traverse_120} 3)
  math(EXPR _two_d240 "2 * ${_d240_um}")
  within("2 x depth at 240 mm/min against depth at 120 mm/min (um): the 1/u bound" ${_two_d240} ${_d120_um} 1000000000)
  # Width: the top edge is where the grains of the jet's Gaussian fringe (the bore carried over
  # the standoff with a spread s = h tan(2 deg) / 2, models/divergent_jet.hpp) have removed the
  # 10 um edge depth. It grows with standoff at every step (s grows with h), with pressure and
  # abrasive flow (more energy per unit length reaches the fringe) and falls with traverse speed,
  # each between the series' ends: the directions of the study (pressure, abrasive flow) and of
  # experiments (standoff, traverse). The sizes of the pressure and abrasive trends are the known
  # disagreement of the unit tests (+1 % and +3 % against the study's +17 % and +7 %).
  foreach(_pair "2;3" "3;4" "4;5" "5;6")
    list(GET _pair 0 _a)
    list(GET _pair 1 _b)
    within("width at ${_b} mm standoff above ${_a} mm (mm)" ${width_standoff_${_b}} ${width_standoff_${_a}} 1e9)
  endforeach()
  within("width at 360 MPa above 200 MPa (mm)" ${width_pressure_360} ${width_pressure_200} 1e9)
  within("width at 0.18 kg/min above 0.045 kg/min (mm)" ${width_abrasive_0.18} ${width_abrasive_0.045} 1e9)
  within("width at 240 mm/min below 80 mm/min (mm)" ${width_traverse_240} 0 ${width_traverse_80})
  # Depth with standoff: little change (the study's word), the bore's core keeping the grains.
  # Bound: within 10 % from 2 to 6 mm, 0.9 d(2) <= d(6) <= 1.1 d(2), in micrometres (the cone
  # that spreads every grain loses 16 %).
  scaled_integer(_d2_um ${depth_standoff_2} 3)
  scaled_integer(_d6_um ${depth_standoff_6} 3)
  math(EXPR _d6_lo "${_d2_um} * 9 / 10")
  math(EXPR _d6_hi "${_d2_um} * 11 / 10")
  within("depth at 6 mm standoff against 2 mm (um): within 10 %" ${_d6_um} ${_d6_lo} ${_d6_hi})
elseif(CASE STREQUAL "jet_speed")
  # Ideal orifice (--Cv 1), rho0 = 998.2 kg/m3, Tait water B = rho0 c0^2 / 7 (c0 = 1480 m/s), n = 7.
  file(READ ${OUT}/summary.json _s)
  number(_p pressure_MPa)
  number(_vb bernoulli_speed_m_s)
  number(_vc compressible_speed_m_s)
  number(_mw water_mass_flow_kg_min)
  # Bernoulli sqrt(2 p / rho0) evaluated here to 7 digits (a band of 1e-6 relative: the rounding
  # of the value written out); the published table (docs/reference-data.md, rounded to 1 m/s:
  # a band of +-0.5 m/s) for both laws; the mass flow Cd rho0 (pi d^2 / 4) v with Cd = 0.7,
  # d = 0.33 mm and v the compressible speed (models/jet_speed.hpp's definition), written out.
  if(_p EQUAL 200)
    within("Bernoulli speed (m/s) against sqrt(2 p / rho0) = 633.0255" ${_vb} 633.0249 633.0261)
    within("Bernoulli speed (m/s) against the table's 633" ${_vb} 632.5 633.5)
    within("compressible speed (m/s) against the table's 621" ${_vc} 620.5 621.5)
    within("water mass flow (kg/min) against Cd rho0 A v = 2.227123" ${_mw} 2.227121 2.227125)
  elseif(_p EQUAL 360)
    within("Bernoulli speed (m/s) against sqrt(2 p / rho0) = 849.2928" ${_vb} 849.2920 849.2936)
    within("Bernoulli speed (m/s) against the table's 849" ${_vb} 848.5 849.5)
    within("compressible speed (m/s) against the table's 824" ${_vc} 823.5 824.5)
    within("water mass flow (kg/min) against Cd rho0 A v = 2.953601" ${_mw} 2.953598 2.953604)
  else()
    message(FATAL_ERROR "jet_speed: references written out for 200 and 360 MPa only")
  endif()
elseif(CASE STREQUAL "taylor_bar")
  # 4340 steel, 25.4 x 7.62 mm at 208 m/s on a rigid wall: measured L/L0 = 0.885 and foot
  # 11.1 mm (Johnson & Cook 1983; docs/reference-data.md). Bands: 2 % on the length and 5 % on
  # the foot, the scatter of Taylor-test measurements (a few %), as in the unit test on the
  # default mesh. The coarse mesh of this run (420 hexahedra per quarter) is 0.12 % longer and
  # 0.2 % narrower than the default 5760 (0.8843, 10.74 mm), far inside them. The bands are wider
  # than ten times the model's length error (0.08 %) because they are the measurement's scatter.
  file(READ ${OUT}/summary.json _s)
  number(_l final_length_ratio)
  number(_f foot_diameter_mm)
  within("final length / L0 against 0.885 +- 2 %" ${_l} 0.8673 0.9027)
  within("foot diameter (mm) against 11.1 +- 5 %" ${_f} 10.545 11.655)
elseif(CASE STREQUAL "dam_break")
  # 2D, a/dx = 15: the surge front Z = front / a against Martin & Moyce (1952) at T = 1.997
  # (Z = 2.292) and T = 3.345 (Z = 4.134). Band (docs/validation/dam-break.md): the front may lag
  # the measurement by no more than the resolution dx/a = 1/15 and lead it by no more than 15 %
  # (an inviscid SPH front runs ahead of the experiment's gate release and floor friction; SPH
  # studies match from T of about 1.5 on, ahead by 5-15 %). front.csv is written every few
  # steps; the front moves forward, so Z(T) lies between the last row before T and the first
  # after it, and both must lie in the band.
  file(STRINGS ${OUT}/front.csv _lines)
  list(REMOVE_AT _lines 0)
  foreach(_ref "1.997;2.225;2.636" "3.345;4.067;4.754")
    list(GET _ref 0 _T)
    list(GET _ref 1 _lo)
    list(GET _ref 2 _hi)
    set(_before "")
    set(_after "")
    foreach(_line ${_lines})
      string(REPLACE "," ";" _row "${_line}")
      list(GET _row 2 _t)
      list(GET _row 3 _z)
      if(_t LESS_EQUAL _T)
        set(_before ${_z})
      elseif(_after STREQUAL "")
        set(_after ${_z})
      endif()
    endforeach()
    if(_before STREQUAL "" OR _after STREQUAL "")
      message(FATAL_ERROR "front.csv does not bracket T = ${_T}")
    endif()
    within("front Z just before T = ${_T}" ${_before} ${_lo} ${_hi})
    within("front Z just after T = ${_T}" ${_after} ${_lo} ${_hi})
  endforeach()
elseif(CASE STREQUAL "grain_impact")
  # The crater's reference, m v^2 / (2 H), is an order-of-magnitude estimate
  # (docs/validation/grain-impact.md) and no band is asserted on it. What each case can be held
  # to: no detector fired, the grain came back slower than it came (an elastic-plastic impact),
  # and energy is conserved: what the grain lost (from its speeds before and after) is what the
  # block holds (internal + kinetic + hourglass), what the absorbing faces took and what left
  # with eroded elements. The contact work is booked step by step with first-order accuracy in
  # the step (about 100-200 steps per contact here), an error of the order of 1/N = 0.5-1 % of
  # the work; bound 1 %.
  file(STRINGS ${OUT}/impacts.csv _lines)
  list(GET _lines 0 _head)
  string(REPLACE "," ";" _head "${_head}")
  list(REMOVE_AT _lines 0)
  list(LENGTH _lines _cases)
  if(_cases EQUAL 0)
    message(FATAL_ERROR "impacts.csv has no case")
  endif()
  foreach(_line ${_lines})
    string(REPLACE "," ";" _row "${_line}")
    foreach(_col speed_m_s angle_deg rebound_speed_m_s grain_energy_lost_J internal_energy_J block_kinetic_J boundary_absorbed_J
                 hourglass_J eroded_kinetic_J status)
      list(FIND _head ${_col} _i)
      if(_i LESS 0)
        message(FATAL_ERROR "impacts.csv has no column ${_col}")
      endif()
      list(GET _row ${_i} ${_col})
    endforeach()
    set(_case "${speed_m_s} m/s at ${angle_deg} deg")
    if(NOT status STREQUAL "ok")
      string(APPEND _failures "${_case}: status ${status}\n")
    endif()
    within("${_case}: rebound speed (m/s) below the impact speed" ${rebound_speed_m_s} 0 ${speed_m_s})
    # sums in nanojoules (the energies are 1e-5-1e-3 J)
    set(_sum 0)
    foreach(_e internal_energy_J block_kinetic_J boundary_absorbed_J hourglass_J eroded_kinetic_J)
      fixed(_x ${${_e}} 9)
      math(EXPR _sum "${_sum} + ${_x}")
    endforeach()
    fixed(_lost ${grain_energy_lost_J} 9)
    math(EXPR _lo "${_lost} - ${_lost} / 100")
    math(EXPR _hi "${_lost} + ${_lost} / 100")
    within("${_case}: block + boundary + eroded energy (nJ) against the grain's loss ${_lost} nJ +- 1 %" ${_sum} ${_lo} ${_hi})
  endforeach()
elseif(CASE STREQUAL "plate_stream_grains")
  # A small plate under three grains at 4x the study's flow over just under three release
  # intervals (3 x 1.043323 us = 3.12997 us; --end-us 3.1299) (the unit test's plate, docs/validation/plate-stream.md). Momentum: the grains'
  # impulse on the plate over whole intervals is sum m v (1 + e_i), so the mean force is
  # mdot (1 + e_eff) v; bound 1 %, as argued in the unit test (force x step booking against the
  # spheres' two-step average, < 1e-3; one grain more or less is 33 %). e_eff between 0 and 0.5:
  # a plastic impact of a grain on steel keeps well under half its speed.
  file(READ ${OUT}/summary.json _s)
  string(JSON _status GET "${_s}" status)
  if(NOT _status STREQUAL "ok")
    string(APPEND _failures "status ${_status}\n")
  endif()
  number(_nr grains_released)
  number(_nc grains_completed)
  within("grains released" ${_nr} 3 3)
  within("grains that hit and left" ${_nc} 3 3)
  number(_f mean_grain_force_N)
  number(_fp predicted_mdot_1_plus_e_v_N)
  number(_e e_eff)
  fixed(_fpi ${_fp} 9)
  math(EXPR _lo "${_fpi} - ${_fpi} / 100")
  math(EXPR _hi "${_fpi} + ${_fpi} / 100")
  fixed(_fi ${_f} 9)
  within("mean grain force (nN) against mdot (1 + e_eff) v = ${_fpi} nN +- 1 %" ${_fi} ${_lo} ${_hi})
  within("effective restitution e_eff" ${_e} 0.0 0.5)
elseif(CASE STREQUAL "plate_stream_water")
  # The water's pressure load, p0 exp(-2 r^2 / d^2) with p0 = rho v^2 / 2, integrates over the
  # plane to rho (pi d^2 / 4) v^2 = 998.2 x 8.552986e-8 m^2 x (600 m/s)^2 = 30.73533 N, the jet's
  # momentum flux turned through 90 degrees; over the 1.2 mm plate the tails beyond its edges
  # take 1 - erf(sqrt(2) 0.6 / 0.33)^2 = 5.5e-4 of it: 30.71833 N. The nodal loads are exact
  # integrals over tiles that cover the plate, so the sum is that to round-off; the band is the
  # 7 digits written here.
  file(READ ${OUT}/summary.json _s)
  number(_w water_force_N)
  within("water load (N) against rho A v^2 over the plate = 30.71833" ${_w} 30.71830 30.71836)
else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()

if(_failures)
  message(FATAL_ERROR "${CASE}:\n${_failures}")
endif()
message(STATUS "${CASE}: every headline within its band")
