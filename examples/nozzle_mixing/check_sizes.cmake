# CTest of examples/nozzle_mixing: the grain sizes of a --quick one-way run, with breakage on
# (MODE=on) or off (MODE=off). -DEXE=<nozzle_mixing> -DOUT=<folder> -DARGS=<arguments> -DMODE=on|off
#
# Both modes:
# - Mass: injected = present + exited + lost + fines (summary.json's grain_mass_balance). Sums of a
#   few hundred grain and fragment masses of at most 2.1e-8 kg (1.2e-6 kg in all): round-off
#   n eps M = 300 x 1.1e-16 x 1.2e-6 kg = 4e-20 kg for each sum, so 1e-19 kg; one grain or
#   fragment lost from the books is 1e-11 kg or more (a 20 um fragment, the default floor: 1.7e-11 kg;
#   --quick simulates none below 100 um).
# - Count: injected + fragments - broken = present + exited + lost (each breakage removes its
#   parent and adds its fragments), exact.
# - exits.csv (what the kerf and whole-stage cases replay) has one row per exit, and the masses of
#   its diameters (garnet, 4100 kg/m3) sum to exited_kg: the diameters are written with 10
#   significant digits (5e-10 relative) and read here to 1e-5 um (truncated: each cube low by at
#   most 3 x 1e-5 um / d, 1.5e-6 for a 20 um fragment, the default floor; --quick's is 100 um), so the sum is
#   checked to 2e-6 relative; a missing or doubled exit is 1e-3 of the sum or more.
# - The feed against its law: the truncated normal by number (mean 180 um, sd 20 um, 150-212 um)
#   has the mass median 184.854 um and the mass-weighted mean diameter D[4,3] 184.206 um
#   (integrals of d^3 phi and d^4 phi over the range, by quadrature). The estimators over n
#   grains scatter by 22.1 / sqrt(n) um and 15.5 / sqrt(n) um (5000 draws of n = 91 grains: sd
#   2.32 and 1.62 um); the band is 4 sd at the run's n >= 85 (2.40 and 1.68 um): 184.854 +- 9.6
#   and 184.206 +- 6.7 um.
# MODE=on:
# - some grain broke, and an exit is smaller than the feed's smallest grain (150 um): fragments
#   reach the exit file with their own diameters;
# - the exits' mass median is at most the feed's. (In the quick run this holds without breakage
#   as well: the small grains are the fast ones and leave first, 168.5 um against the feed's
#   183.6 um with --breakage off; it is the check the run's summary states, not evidence of
#   breakage by itself: the exits below 150 um are.)
# - with --quick's floor (summary.json's breakage.min_diameter_um >= 100) and at least 5
#   breakages, some mass went to the fines, so that the balance's fines term is not zero: a
#   feed grain of d <= 212 um split into 4 Hill & Ng fragments with q = 1 (uniform volume
#   fractions, whose smallest exceeds a with probability (1 - 4a)^3) keeps every fragment above
#   100 um, a > (100 / d)^3 >= 0.105, with probability at most (1 - 0.42)^3 = 0.195, so n
#   breakages send nothing to the fines with probability at most 0.195^n (3e-4 at n = 5; the quick
#   run has 9).
# MODE=off: nothing broke and nothing went to the fines (exact), and every exit's diameter lies in
#   the feed's 150-212 um (to the 10 digits written): the exits are feed grains.
include(${CMAKE_CURRENT_LIST_DIR}/../summary_number.cmake)
run_example(nozzle_mixing)
file(READ ${OUT}/summary.json _s)
set(_failures "")
macro(fail what)
  message(STATUS "FAIL ${what}")
  string(APPEND _failures "${what}\n")
endmacro()
macro(pass what)
  message(STATUS "ok   ${what}")
endmacro()

# ---- mass and count
number(_err grain_mass_balance balance_error_kg)
if(_err LESS -1e-19 OR _err GREATER 1e-19)
  fail("mass balance injected - present - exited - lost - fines = ${_err} kg outside +-1e-19")
else()
  pass("mass balance injected - present - exited - lost - fines = ${_err} kg")
endif()
foreach(_k injected_count fragments_count broken_count present_count exited_count lost_count)
  number(_${_k} grain_mass_balance ${_k})
endforeach()
math(EXPR _gap "${_injected_count} + ${_fragments_count} - ${_broken_count} - ${_present_count} - ${_exited_count} - ${_lost_count}")
if(NOT _gap EQUAL 0)
  fail("grains injected + fragments - broken - present - exited - lost = ${_gap}, not 0")
else()
  pass("grains: ${_injected_count} injected + ${_fragments_count} fragments - ${_broken_count} broken = ${_present_count} present + ${_exited_count} exited + ${_lost_count} lost")
endif()

# ---- exits.csv against the summary
file(STRINGS ${OUT}/exits.csv _lines)
list(GET _lines 0 _header)
string(REPLACE "," ";" _cols "${_header}")
list(FIND _cols diameter_um _dc)
if(_dc EQUAL -1)
  message(FATAL_ERROR "exits.csv has no diameter_um column: ${_header}")
endif()
list(REMOVE_AT _lines 0)
list(LENGTH _lines _rows)
if(NOT _rows EQUAL _exited_count)
  fail("exits.csv has ${_rows} rows, summary.json ${_exited_count} exits")
endif()
# sum of d^3 in (1e-3 um)^3 = 1e-27 m^3 (d < 212000 of those units: d^3 < 1e16, the sum of a few
# hundred stays below 2^63)
set(_sum3 0)
set(_below 0)
set(_outside 0)
foreach(_line ${_lines})
  string(REPLACE "," ";" _row "${_line}")
  list(GET _row ${_dc} _d)
  scaled_integer(_dn "${_d}" 5)  # 1e-5 um; d^3 / 1e6 in steps that stay below 2^63
  math(EXPR _sum3 "${_sum3} + ${_dn} * ${_dn} / 10000 * ${_dn} / 100")
  if(_d LESS 150)
    math(EXPR _below "${_below} + 1")
  endif()
  if(_d LESS 149.999999 OR _d GREATER 212.000001)
    math(EXPR _outside "${_outside} + 1")
  endif()
endforeach()
# exited_kg / (4100 pi / 6 kg/m3 = 2146.7549 kg/m3) in 1e-27 m^3: exited_kg x 1e24 / 2146755 x 1e6
number(_ekg grain_mass_balance exited_kg)
scaled_integer(_e24 "${_ekg}" 24)
math(EXPR _vol "${_e24} / 2146755 * 1000000")
math(EXPR _dv "${_sum3} - ${_vol}")
if(_dv LESS 0)
  math(EXPR _dv "0 - ${_dv}")
endif()
math(EXPR _tol "${_vol} / 500000 + 1")
if(_dv GREATER _tol)
  fail("exits.csv diameters give ${_sum3} e-27 m^3 of garnet, exited_kg ${_vol} e-27 m^3 (difference ${_dv}, bound ${_tol})")
else()
  pass("exits.csv: ${_rows} exits whose diameters carry exited_kg (${_sum3} against ${_vol} e-27 m^3)")
endif()

# ---- the feed against its law
number(_nf feed_size_um count)
number(_fp50 feed_size_um p50)
number(_fmean feed_size_um mean)
if(_nf LESS 85)
  fail("feed: ${_nf} grains, fewer than the 85 the bands are argued for")
endif()
if(_fp50 LESS 175.254 OR _fp50 GREATER 194.454)
  fail("feed mass median ${_fp50} um outside 184.854 +- 9.6")
else()
  pass("feed mass median ${_fp50} um in 184.854 +- 9.6")
endif()
if(_fmean LESS 177.506 OR _fmean GREATER 190.906)
  fail("feed D[4,3] ${_fmean} um outside 184.206 +- 6.7")
else()
  pass("feed D[4,3] ${_fmean} um in 184.206 +- 6.7")
endif()

# ---- breakage on or off
number(_broken broken_share broken_grains)
number(_fines grain_mass_balance fines_kg)
number(_ep50 exit_size_um p50)
if(MODE STREQUAL "on")
  if(_broken LESS 1 OR _below LESS 1)
    fail("breakage on: ${_broken} grains broke, ${_below} exits below 150 um: no fragment reached the exit file")
  else()
    pass("breakage on: ${_broken} grains broke, ${_below} of ${_rows} exits below the feed's 150 um")
  endif()
  if(_ep50 GREATER _fp50)
    fail("exit mass median ${_ep50} um above the feed's ${_fp50} um")
  else()
    pass("exit mass median ${_ep50} um <= the feed's ${_fp50} um")
  endif()
  number(_floor breakage min_diameter_um)
  number(_breakages broken_share breakages)
  if(_floor GREATER_EQUAL 100 AND _breakages GREATER_EQUAL 5)
    if(NOT _fines GREATER 0)
      fail("${_breakages} breakages with the ${_floor} um floor sent nothing to the fines")
    else()
      pass("${_breakages} breakages with the ${_floor} um floor: ${_fines} kg to the fines")
    endif()
  endif()
elseif(MODE STREQUAL "off")
  if(NOT _broken EQUAL 0 OR NOT _fragments_count EQUAL 0 OR NOT _fines EQUAL 0)
    fail("breakage off: ${_broken} broken grains, ${_fragments_count} fragments, ${_fines} kg of fines")
  elseif(NOT _outside EQUAL 0)
    fail("breakage off: ${_outside} exits outside the feed's 150-212 um")
  else()
    pass("breakage off: nothing broke, every exit (${_rows}) a feed grain of 150-212 um; exit mass median ${_ep50} um, feed ${_fp50} um")
  endif()
else()
  message(FATAL_ERROR "MODE must be on or off, not '${MODE}'")
endif()
if(_failures)
  message(FATAL_ERROR "${_failures}")
endif()
