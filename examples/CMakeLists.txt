# One executable per examples/<name>/main.cpp or examples/<name>.cpp; the folders' first: they
# are the longest to compile (the first target to ask owns the precompiled umbrella).
file(GLOB _awj_ex CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB _awj_exdirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_awj_exdirs})
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/main.cpp)
    get_filename_component(_name ${_dir} NAME)
    file(GLOB _srcs CONFIGURE_DEPENDS ${_dir}/*.cpp)
    add_executable(${_name} ${_srcs})
    target_link_libraries(${_name} PRIVATE awj_project_options awj_cli_compiled $<TARGET_NAME_IF_EXISTS:awj_instances>)
    awj_umbrella_pch(${_name})
  endif()
endforeach()
foreach(_src ${_awj_ex})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE awj_project_options awj_cli_compiled $<TARGET_NAME_IF_EXISTS:awj_instances>)
  file(STRINGS ${_src} _umbrella REGEX "^#include <awj/awj.hpp>" LIMIT_COUNT 1)
  if(_umbrella)
    awj_umbrella_pch(${_name})
  endif()
  # the sweep's MPI path (examples/kerf_sweep.cpp, AWJ_HAVE_MPI)
  if(_name STREQUAL "kerf_sweep" AND TARGET awj_mpi)
    target_link_libraries(${_name} PRIVATE awj_mpi)
  endif()
endforeach()

# A checkpoint/restart smoke test (restart_smoke.cmake): <target> run whole and stopped at step
# <stop> then restarted from its checkpoint write the same files (FILES, comma-separated; the
# script's default list without it) into smoke/<dir>; EVERY: steps between checkpoints.
function(awj_restart_smoke name target dir stop)
  cmake_parse_arguments(PARSE_ARGV 4 R "" "EVERY;FILES;ARGS" "")
  set(_extra "")
  if(R_EVERY)
    list(APPEND _extra -DEVERY=${R_EVERY})
  endif()
  if(R_FILES)
    list(APPEND _extra -DFILES=${R_FILES})
  endif()
  add_test(NAME "${name}"
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${target}> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/${dir} -DSTOP=${stop}
                   ${_extra} "-DARGS=${R_ARGS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/restart_smoke.cmake)
  set_tests_properties("${name}" PROPERTIES LABELS example TIMEOUT 300)
endfunction()

# Headline tests (check_headlines.cmake): <target> run with cheap settings (ARGS) and the numbers
# it writes checked against an independent reference with the band argued there (CASE).
function(awj_headlines name target case args)
  string(MAKE_C_IDENTIFIER "${name}" _dir)
  add_test(NAME "${name}"
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${target}> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/headlines/${_dir}
                   "-DARGS=${args}" -DCASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_headlines.cmake)
  set_tests_properties("${name}" PROPERTIES LABELS "example;validation" TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
endfunction()

# Smoke tests: the main examples run with their quick settings and write their summaries.
if(AWJ_BUILD_TESTS)
  if(TARGET nozzle_mixing)
    # --quick one-way (about 1.4 times the CPU of the run without breakage): check_headlines.cmake
    # argues each band
    awj_headlines("example: nozzle_mixing --quick one-way exit speeds against the study and momentum and its grain mass balance closes"
                  nozzle_mixing nozzle_mixing "--quick --quiet")
    add_test(NAME "example: nozzle_mixing --fidelity reduced writes its summary"
             COMMAND nozzle_mixing --fidelity reduced --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/smoke/nozzle_reduced)
    # fed at the side inlet's outer opening (the default run's feed), where a few per cent of the
    # grains are lost, so that the sums have terms (about 1.5 s of CPU)
    add_test(NAME "example: nozzle_mixing --quick --inject-at outer books its lost grains by opening - mass and count sum to the lost ones and none went through the wall"
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:nozzle_mixing> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/nozzle_lost
                     "-DARGS=--quick --quiet --frames 0 --inject-at outer" -P ${CMAKE_CURRENT_SOURCE_DIR}/nozzle_mixing/check_lost.cmake)
    set_tests_properties("example: nozzle_mixing --fidelity reduced writes its summary"
                         PROPERTIES LABELS example TIMEOUT 300)
    set_tests_properties("example: nozzle_mixing --quick --inject-at outer books its lost grains by opening - mass and count sum to the lost ones and none went through the wall"
                         PROPERTIES LABELS "example;validation" TIMEOUT 300)
    # The grain sizes with breakage on (the default) and off (check_sizes.cmake argues each
    # check; the run with breakage, its fragments below 100 um to the fines as --quick sets,
    # takes about 1.4 times the CPU of the one without)
    foreach(_mode on off)
      if(_mode STREQUAL "on")
        set(_what "example: nozzle_mixing --quick breakage: injected mass = exited + present + lost + fines and the fragments reach exits.csv")
      else()
        set(_what "example: nozzle_mixing --quick --breakage off: nothing breaks and every exit is a feed grain")
      endif()
      add_test(NAME "${_what}"
               COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:nozzle_mixing> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/nozzle_sizes_${_mode}
                       "-DARGS=--quick --quiet --frames 0 --breakage ${_mode}" -DMODE=${_mode} -P ${CMAKE_CURRENT_SOURCE_DIR}/nozzle_mixing/check_sizes.cmake)
      set_tests_properties("${_what}" PROPERTIES LABELS "example;validation" TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1)
    endforeach()
    # The two-way rung's smoke test (SPH window with cone and tube walls, penalty coupling; about
    # 5 s of CPU): it must finish and print no "nan" (no grain leaves in so short a run: "n/a").
    add_test(NAME "example: nozzle_mixing --quick --fidelity two-way writes its summary and prints no nan"
             COMMAND nozzle_mixing --quick --fidelity two-way --quiet --frames 0 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke/nozzle_two_way)
    set_tests_properties("example: nozzle_mixing --quick --fidelity two-way writes its summary and prints no nan"
                         PROPERTIES LABELS "example;slow" TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1 FAIL_REGULAR_EXPRESSION "[^a-z]nan[^a-z]")
    # The same with the entrained air's drag in the window (--two-way-air confined): it must run
    # through, say so on its line and print no "nan"
    add_test(NAME "example: nozzle_mixing --quick --fidelity two-way --two-way-air confined runs with the air and prints no nan"
             COMMAND nozzle_mixing --quick --fidelity two-way --two-way-air confined --quiet --frames 0 --out ${CMAKE_CURRENT_BINARY_DIR}/smoke/nozzle_two_way_air)
    set_tests_properties("example: nozzle_mixing --quick --fidelity two-way --two-way-air confined runs with the air and prints no nan"
                         PROPERTIES LABELS "example;slow" TIMEOUT 300 ENVIRONMENT OMP_NUM_THREADS=1 PASS_REGULAR_EXPRESSION "mist on, air confined\\)"
                                    FAIL_REGULAR_EXPRESSION "[^a-z]nan[^a-z]")
    # Checkpoint/restart: the quick case run whole and in two halves with a restart between
    # them writes the same outputs (docs/reliability.md). 120 us of the quick case with
    # grains fed at 100 m/s, 1 kg/min, so that wall impacts, wear and breakage happen in both
    # halves: stopped at step 24000 of 32 161, at about 95 us, after 16 of the run's 33
    # breakages (the first at 64 us).
    awj_restart_smoke("example: nozzle_mixing --quick stopped and restarted from its checkpoint writes the same outputs"
                      nozzle_mixing nozzle_restart 24000 ARGS "--quick --quiet --end-us 120 --feed-speed-m-s 100 --abrasive-kg-min 1")
  endif()
  # The same for the FEM examples, on coarse meshes (a fraction of a second each): taylor_bar
  # stopped at step 250 of 390 (summary.json); grain_impact at 600 m/s, normal and at 30 degrees,
  # stopped at step 900 of about 1270, inside the second case, after element erosion began in
  # the first (impacts.csv with the first case's row carried in the checkpoint, both craters).
  if(TARGET taylor_bar)
    awj_restart_smoke("example: taylor_bar stopped and restarted from its checkpoint writes the same summary"
                      taylor_bar taylor_restart 250 EVERY 100 FILES summary.json ARGS "--quiet --n-r 3 --n-o 2 --nz 20")
  endif()
  # dam_break in 2D at a/dx = 10 to T = 1 (681 steps), stopped at step 400, after the third frame
  if(TARGET dam_break)
    awj_restart_smoke("example: dam_break stopped and restarted from its checkpoint writes the same front and frames"
                      dam_break dam_break_restart 400 EVERY 150 FILES front.csv,frames.pvd,frames/frame_0003.vtu,frames/frame_0004.vtu
                      ARGS "--dim 2 --per-a 10 --T-end 1 --frame-dT 0.25")
  endif()
  if(TARGET grain_impact)
    awj_restart_smoke("example: grain_impact stopped and restarted from its checkpoint writes the same outputs"
                      grain_impact grain_impact_restart 900 EVERY 300 FILES impacts.csv,crater_600_0.vtp,crater_600_30.vtp
                      ARGS "--n 10 --nz 5 --hourglass-limit 1 --speeds 600 --angles-deg 0,30 --no-plots")
  endif()
  # The whole stage, replayed-grains rung (docs/validation/whole-stage.md), on the --quick block
  # (3 x 3 x 1 mm, 100 um elements) with the committed recording: --quick writes every summary
  # field (20 us, about 5300 steps, a few seconds); the mean force of the grains lies within the
  # band of their momentum flux (100 us at 0.18 kg/min: about 23 grains, 27 000 steps, half a
  # minute); a restart reproduces the uninterrupted outputs (stopped at step 3000 of about 5300,
  # after the first impact); the bad inputs are refused before anything is written.
  if(TARGET whole_stage)
    set(_ws_exits ${CMAKE_CURRENT_SOURCE_DIR}/whole_stage/exits.csv)
    set(_ws_quick "--quick --quiet --no-plots --exits ${_ws_exits}")
    set(_ws_check ${CMAKE_CURRENT_SOURCE_DIR}/whole_stage/check_summary.cmake)
    set(_ws_refuse ${CMAKE_CURRENT_SOURCE_DIR}/whole_stage/check_refusal.cmake)
    add_test(NAME "example: whole_stage --quick writes every summary field and closes its mass and momentum balances"
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:whole_stage> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/whole_stage_quick
                     "-DARGS=${_ws_quick}" -DCHECK=fields -P ${_ws_check})
    add_test(NAME "example: whole_stage: the replayed grains push the block with between 1 and 2 times their momentum flux"
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:whole_stage> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/whole_stage_force
                     "-DARGS=${_ws_quick} --end-us 100 --frames 0" -DCHECK=force -P ${_ws_check})
    # the grains-and-water rung's --quick run (20 us, the jet on the block from 5.4 us, steady
    # from 9.2 us; about 25 s)
    add_test(NAME "example: whole_stage --fidelity grains-and-water --quick: the water pushes the block as its momentum balance says and every field is written"
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:whole_stage> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/whole_stage_water
                     "-DARGS=${_ws_quick} --fidelity grains-and-water" -DCHECK=water -P ${_ws_check})
    set_tests_properties("example: whole_stage --fidelity grains-and-water --quick: the water pushes the block as its momentum balance says and every field is written"
                         PROPERTIES LABELS "example;validation" TIMEOUT 900 COST 60)
    set_tests_properties("example: whole_stage --quick writes every summary field and closes its mass and momentum balances"
                         "example: whole_stage: the replayed grains push the block with between 1 and 2 times their momentum flux"
                         PROPERTIES LABELS "example;validation" TIMEOUT 600 COST 40)
    awj_restart_smoke("example: whole_stage --quick stopped and restarted from its checkpoint writes the same outputs"
                      whole_stage whole_stage_restart 3000 EVERY 1000
                      FILES summary.json,force.csv,grains.pvd,block.pvd,grains_0002.vtu,block_0002.vtu ARGS "${_ws_quick}")
    # the grains-and-water restart ends at 14 us: the jet is on the block from 5.4 us, so both
    # halves (stopped at step 3000, about 11 us) run with water in contact with the block; the
    # 6 us more of the quick run's 20 us add nothing that a restart could lose
    awj_restart_smoke("example: whole_stage --fidelity grains-and-water --quick stopped and restarted from its checkpoint writes the same outputs"
                      whole_stage whole_stage_water_restart 3000 EVERY 1000
                      FILES summary.json,force.csv,water.pvd,block.pvd,water_0002.vtu,block_0002.vtu ARGS "${_ws_quick} --fidelity grains-and-water --end-us 14")
    set_tests_properties("example: whole_stage --fidelity grains-and-water --quick stopped and restarted from its checkpoint writes the same outputs"
                         PROPERTIES TIMEOUT 900 COST 100)
    foreach(_bad
        "standoff inside the nozzle|--standoff-mm -1|invalid --standoff-mm = -1; valid range: .0, 100.|"
        "standoff below one grain|--standoff-mm 0.1|invalid --standoff-mm = 0.1|"
        "block thinner than one element|--thickness-mm 0.05|invalid --thickness-mm = 0.05.*one element|"
        "truncated exits file||line 4: the file ends inside a line|truncated"
        "NaN in the exits file||line 2: column 'x_mm' = nan is not finite|nan"
        "water spacing too coarse for the jet|--fidelity grains-and-water --water-dx-um 100|invalid --water-dx-um = 100.*half the jet's radius|"
        "water outflow inside the jet|--fidelity grains-and-water --water-outflow-mm 0.1|invalid --water-outflow-mm = 0.1|")
      string(REPLACE "|" ";" _row "${_bad}")
      list(GET _row 0 _what)
      list(GET _row 1 _args)
      list(GET _row 2 _expect)
      list(GET _row 3 _make)
      string(REPLACE " " "_" _dir "${_what}")
      set(_extra "")
      if(_make)
        set(_extra -DMAKE=${_make} -DEXITS_FROM=${_ws_exits})
      endif()
      add_test(NAME "example: whole_stage refuses a ${_what} and writes nothing"
               COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:whole_stage> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/whole_stage_bad_${_dir}
                       "-DARGS=${_ws_quick} ${_args}" "-DEXPECT=${_expect}" ${_extra} -P ${_ws_refuse})
      set_tests_properties("example: whole_stage refuses a ${_what} and writes nothing" PROPERTIES LABELS example TIMEOUT 120)
    endforeach()
  endif()
  # The other examples' headline numbers, each run a second or less of CPU:
  # kerf_sweep on its default 10 um grid (19 cuts); jet_speed at the table's two pressures;
  # taylor_bar on the restart test's coarse mesh (420 hexahedra per quarter); dam_break in 2D at
  # a/dx = 15 to T = 3.5; grain_impact at 100 and 300 m/s, normal and at 30 degrees, on a
  # 16 x 16 x 8 block; plate_stream on the unit test's small plate (1.2 x 1.2 x 0.4 mm, 60 um
  # elements, 4x the study's flow) over three release intervals, and with the water's load.
  if(TARGET kerf_sweep)
    awj_headlines("example: kerf_sweep predicted depths and widths within the study's errors and its trends over the predicted points"
                  kerf_sweep kerf_sweep "--no-plot")
    # the suite's longest test (about 40 s): started first (COST, tests/CMakeLists.txt)
    set_tests_properties("example: kerf_sweep predicted depths and widths within the study's errors and its trends over the predicted points"
                         PROPERTIES COST 80)
    # the sweep spread over 2 and 3 ranks (oversubscribed on a 2-core machine: one OpenMP thread
    # per rank) writes the serial run's tables byte for byte; on the 40 um grid to keep it short
    if(TARGET awj_mpi AND MPIEXEC_EXECUTABLE)
      add_test(NAME "mpi: kerf_sweep on 2 and 3 ranks writes the serial run's tables byte for byte"
               COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:kerf_sweep> -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                       "-DPREFLAGS=--oversubscribe ${MPIEXEC_PREFLAGS}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/mpi/kerf_sweep
                       -DRANKS=2,3 "-DARGS=--cell-um 40" -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sweep.cmake)
      # Open MPI refuses to start as root unless told; CI machines often run as root
      set_tests_properties("mpi: kerf_sweep on 2 and 3 ranks writes the serial run's tables byte for byte" PROPERTIES
                           LABELS "mpi;example" TIMEOUT 300
                           ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
    endif()
  endif()
  if(TARGET jet_speed)
    awj_headlines("example: jet_speed at 200 MPa against Bernoulli and the published table" jet_speed jet_speed "--pressure-MPa 200 --Cv 1")
    awj_headlines("example: jet_speed at 360 MPa against Bernoulli and the published table" jet_speed jet_speed "--pressure-MPa 360 --Cv 1")
  endif()
  if(TARGET taylor_bar)
    awj_headlines("example: taylor_bar on a coarse mesh within the measured final length and foot of 4340 steel at 208 m/s"
                  taylor_bar taylor_bar "--quiet --n-r 3 --n-o 2 --nz 20")
  endif()
  if(TARGET dam_break)
    awj_headlines("example: dam_break in 2D follows the Martin & Moyce (1952) front" dam_break dam_break "--dim 2 --per-a 15 --frame-dT 5")
  endif()
  if(TARGET grain_impact)
    awj_headlines("example: grain_impact on a coarse block conserves energy in every case and the grain rebounds slower"
                  grain_impact grain_impact "--n 16 --nz 8 --hourglass-limit 0.3 --speeds 100,300 --angles-deg 0,30 --no-plots")
  endif()
  if(TARGET plate_stream)
    set(_ps_small "--width-mm 1.2 --thickness-mm 0.4 --footprint-mm 0.5 --core-mm 0.6 --core-element-um 60 --n-outer 2 --nz 4 --mass-flow-kg-min 0.72 --hourglass-limit 10")
    awj_headlines("example: plate_stream grains push a small plate with mdot (1 + e) v" plate_stream plate_stream_grains "${_ps_small} --end-us 3.1299")
    awj_headlines("example: plate_stream water load integrates to rho A v^2 over the plate" plate_stream plate_stream_water
                  "${_ps_small} --end-us 0.5 --water-speed-m-s 600")
  endif()
  add_test(NAME "example: jet_speed rejects a negative pressure by name" COMMAND jet_speed --pressure-MPa -5)
  set_tests_properties("example: jet_speed rejects a negative pressure by name"
                       PROPERTIES LABELS example PASS_REGULAR_EXPRESSION "invalid --pressure-MPa = -5")
  # Every example refuses every bad option value (below and above each range, outside each list
  # of choices, a value for a flag) with the option, the value and the range, before it writes
  # anything (bad_options.cmake: 315 runs, each stopped at the command line; 4-8 s).
  set(_awj_names "")
  set(_awj_exes "")
  foreach(_src ${_awj_ex})
    get_filename_component(_name ${_src} NAME_WE)
    list(APPEND _awj_names ${_name})
    list(APPEND _awj_exes -DEXE_${_name}=$<TARGET_FILE:${_name}>)
  endforeach()
  foreach(_dir ${_awj_exdirs})
    if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/main.cpp)
      get_filename_component(_name ${_dir} NAME)
      list(APPEND _awj_names ${_name})
      list(APPEND _awj_exes -DEXE_${_name}=$<TARGET_FILE:${_name}>)
    endif()
  endforeach()
  list(JOIN _awj_names "," _awj_names)
  add_test(NAME "example: every example refuses a bad option value by name with its value and range and writes nothing"
           COMMAND ${CMAKE_COMMAND} -DEXAMPLES=${_awj_names} ${_awj_exes} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bad_options -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_options.cmake)
  set_tests_properties("example: every example refuses a bad option value by name with its value and range and writes nothing"
                       PROPERTIES LABELS example TIMEOUT 300)
endif()
