# awj tests.
#  unit/<area>/*.cpp        -> one doctest executable test_<area>; each TEST_CASE is one CTest test
#                              (doctest_discover_tests), named "<area>: ..." so `ctest -R <area>`
#                              selects an area. A case's test suite (TEST_SUITE block or a
#                              `* doctest::test_suite(...)` decorator; one per case, the decorator
#                              wins) becomes its CTest label; `ctest -L` matches labels as
#                              regular expressions, so a case in suite "validation slow" is
#                              selected by `-L validation` and by `-L slow` (excluded from the
#                              sanitizer run). Every test that docs/validation.md and the pages
#                              of docs/validation/ name must carry `validation` (checked below). A file whose
#                              tests are all slow says so on a line "// awj-test: slow-only";
#                              with AWJ_BUILD_SLOW_ONLY_TESTS=OFF (the sanitizer preset) it is not
#                              even compiled (its tests would be skipped there anyway).
#                              The label `sanitizer_long` marks a test that is quick in Release
#                              but long under ASan while other tests run its code paths there;
#                              the sanitizer preset skips it.
#  compile_fail/*.cpp       -> must NOT compile; the test passes when the build fails with the
#                              message given on the file's "// expect:" line.
#  link/                    -> every public header included from two translation units, linked;
#                              umbrella_deps.cmake: <awj/awj.hpp> includes neither CLI11 nor nlohmann/json.
#  package/                 -> a consumer project against the installed tree and via add_subdirectory.
#  vtk/                     -> VTK frames written by awj::io and read back with VTK's own readers
#                              (python3 with VTK: Debian python3-vtk9; registered only when found).
find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_library(awj_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(awj_doctest_main PUBLIC awj_project_options doctest::doctest)

option(AWJ_BUILD_SLOW_ONLY_TESTS "Compile the test files marked '// awj-test: slow-only'" ON)
# A file marked "// awj-test: sanitizer-only" runs library code that the Release suite runs through
# the examples' CTest tests (the reference study's scenes, awj/cases/); the sanitizer builds
# compile no examples, so the sanitizer preset turns this on and runs those scenes directly.
option(AWJ_BUILD_SANITIZER_SCENES "Compile the test files marked '// awj-test: sanitizer-only'" OFF)
# The docs area (tests/unit/docs: every code block of docs/ compiled and run) checks that the docs
# are true, which the Release suite shows; its code paths are the public API that the other areas
# run under the sanitizers anyway. Off in the sanitizer preset: it is the second most costly file
# to compile there (177 s of the 607 s ASan build) for tests that run in under 1 s.
option(AWJ_BUILD_DOCS_TEST "Build the docs area (tests/unit/docs)" ON)
# One translation unit per area (AWJ_UNITY_TESTS): the files of an area instantiate the same
# solvers, and compiled together they do it once (the DEM area under ASan: 141 s of CPU as one
# unit against 208 s as two). The generated unit first repeats each file's opening block of
# includes (its preprocessor lines before the first declaration; quoted includes made absolute),
# then includes each file inside a namespace of its own, so that their file-local helpers of the
# same name do not collide (a file that specialises doctest's templates is compiled apart). Test names, labels and executables are the same either way; a test
# file's own includes still have to be complete when it is compiled alone (AWJ_UNITY_TESTS=OFF).
option(AWJ_UNITY_TESTS "Compile each test area as one translation unit" ON)
# The test programs' own code at -O1 in a Release build (AWJ_TEST_OPTIMIZATION): a test area's
# cost is its compile, not its run. The solver configurations the areas share come compiled at
# the build's -O3 from awj_instances, and the examples (whose CTest runs check the headline
# results) stay at -O3 as a user builds them. Measured on the coupling area (user CPU, one job):
# compile 29.4 s at -O1 against 55.5 s at -O3, its 43 tests 21 s against 12.7 s on one thread.
# Empty: the build type's own flags.
set(AWJ_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimisation flag of the test programs in a Release build (empty: the build type's)")
set(_awj_test_opt "")
if(AWJ_TEST_OPTIMIZATION)
  set(_awj_test_opt $<$<CONFIG:Release>:${AWJ_TEST_OPTIMIZATION}>)
endif()
function(awj_unity_source name srcs out)
  set(_pre "")
  set(_body "")
  foreach(_src ${srcs})
    get_filename_component(_dir ${_src} DIRECTORY)
    get_filename_component(_stem ${_src} NAME_WE)
    file(READ ${_src} _text)
    # the leading lines that are blank, comments or preprocessor lines
    string(REGEX MATCH "^([ \t]*(#[^\n]*|//[^\n]*)?\n)*" _head "${_text}")
    string(REGEX REPLACE "#include \"([^\"]+)\"" "#include \"${_dir}/\\1\"" _head "${_head}")
    string(APPEND _pre "${_head}")
    string(APPEND _body "namespace awj_unity_${_stem} {\n#include \"${_src}\"\n}  // namespace awj_unity_${_stem}\n")
  endforeach()
  set(_file ${CMAKE_CURRENT_BINARY_DIR}/unity/${name}.cpp)
  file(CONFIGURE OUTPUT ${_file} CONTENT "// Generated by tests/CMakeLists.txt (AWJ_UNITY_TESTS): the files of ${name} as one unit.\n${_pre}${_body}" @ONLY)
  # the opening blocks are read at configure time: a changed file reconfigures
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${srcs})
  set(${out} ${_file} PARENT_SCOPE)
endfunction()
file(GLOB _awj_areas LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
# Compile order. Ninja 1.11 (Debian 12) starts the ready jobs in the order of build.ninja, which
# follows the order of the targets and of their sources here, so a long file that comes last keeps
# one of CI's two cores idle at the end of the build (test_threads.cpp did, in the ASan build).
# The files below, the longest to compile (ASan build, ninja's .ninja_log: the cases area with the
# sanitizer scenes 170 s, coupling 126 s, DEM 97 s, with four jobs on two cores), go first, longest first:
# their areas come first in this order, and within an area these files come before the others.
# Every other area and file keeps the alphabetical order. The order changes nothing but the build
# schedule (each area is still one executable, its tests and their CTest names are the same).
set(_awj_compile_first
  cases/test_scenes_sanitized.cpp coupling/test_sph_fem.cpp dem/test_solver.cpp
  reliability/test_restart.cpp threads/test_threads.cpp sph/test_solver.cpp
  fem/test_fem_scenes.cpp stability/test_stability_map.cpp)
set(_awj_first_areas "")
foreach(_f ${_awj_compile_first})
  get_filename_component(_a ${_f} DIRECTORY)
  list(APPEND _awj_first_areas ${CMAKE_CURRENT_SOURCE_DIR}/unit/${_a})
endforeach()
list(REMOVE_DUPLICATES _awj_first_areas)
list(REMOVE_ITEM _awj_areas ${_awj_first_areas})
list(PREPEND _awj_areas ${_awj_first_areas})
set(_awj_first_reversed ${_awj_compile_first})
list(REVERSE _awj_first_reversed)
foreach(_dir ${_awj_areas})
  if(NOT IS_DIRECTORY ${_dir})
    continue()
  endif()
  get_filename_component(_area ${_dir} NAME)
  if(_area STREQUAL "docs" AND NOT AWJ_BUILD_DOCS_TEST)
    continue()
  endif()
  file(GLOB _srcs CONFIGURE_DEPENDS ${_dir}/*.cpp)
  # the files a marker line leaves out of this build ("// awj-test: <marker>", options above)
  foreach(_marker_option "sanitizer-only;AWJ_BUILD_SANITIZER_SCENES" "slow-only;AWJ_BUILD_SLOW_ONLY_TESTS")
    list(GET _marker_option 0 _marker)
    list(GET _marker_option 1 _option)
    if(NOT ${_option})
      foreach(_src ${_srcs})
        file(STRINGS ${_src} _marked REGEX "^// awj-test: ${_marker}" LIMIT_COUNT 1)
        if(_marked)
          list(REMOVE_ITEM _srcs ${_src})
        endif()
      endforeach()
    endif()
  endforeach()
  if(NOT _srcs)
    continue()
  endif()
  foreach(_f ${_awj_first_reversed})
    list(FIND _srcs ${CMAKE_CURRENT_SOURCE_DIR}/unit/${_f} _i)
    if(_i GREATER 0)
      list(REMOVE_AT _srcs ${_i})
      list(PREPEND _srcs ${CMAKE_CURRENT_SOURCE_DIR}/unit/${_f})
    endif()
  endforeach()
  # a file that specialises doctest's templates (TYPE_TO_STRING) must stay at global scope: it
  # is compiled on its own beside the area's unit
  set(_alone "")
  set(_joined "")
  foreach(_src ${_srcs})
    file(STRINGS ${_src} _spec REGEX "^TYPE_TO_STRING" LIMIT_COUNT 1)
    if(_spec)
      list(APPEND _alone ${_src})
    else()
      list(APPEND _joined ${_src})
    endif()
  endforeach()
  list(LENGTH _joined _nsrcs)
  if(AWJ_UNITY_TESTS AND _nsrcs GREATER 1)
    awj_unity_source(test_${_area} "${_joined}" _unity)
    add_executable(test_${_area} ${_unity} ${_alone})
  else()
    add_executable(test_${_area} ${_srcs})
  endif()
  target_link_libraries(test_${_area} PRIVATE awj_doctest_main awj_project_options doctest::doctest $<TARGET_NAME_IF_EXISTS:awj_instances>)
  target_compile_options(test_${_area} PRIVATE ${_awj_test_opt})
  # Optional extra dependencies of an area (e.g. nanoflann for the neighbour tests).
  if(EXISTS ${_dir}/deps.cmake)
    include(${_dir}/deps.cmake)
  endif()
  doctest_discover_tests(test_${_area} ADD_LABELS 1 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                         DISCOVERY_TIMEOUT 60)
endforeach()

# ---- compile-fail tests ----
file(GLOB _awj_cf CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/*.cpp)
# awj's include directories and those of its dependencies, less the compiler's own (an explicit
# -isystem /usr/include breaks libstdc++'s #include_next)
set(_awj_cf_includes -I${PROJECT_SOURCE_DIR}/include)
foreach(_t Eigen3::Eigen Boost::headers)
  get_target_property(_dirs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
  foreach(_d ${_dirs})
    if(NOT _d IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
      list(APPEND _awj_cf_includes -isystem ${_d})
    endif()
  endforeach()
endforeach()
foreach(_src ${_awj_cf})
  get_filename_component(_name ${_src} NAME_WE)
  file(STRINGS ${_src} _expect REGEX "^// expect: ")
  string(REPLACE "// expect: " "" _expect "${_expect}")
  if(NOT _expect)
    message(FATAL_ERROR "${_src} has no '// expect: <regex>' line")
  endif()
  # The compiler itself, on the source alone, with awj's include directories and no code
  # generation (-fsyntax-only: the static_assert fires during instantiation, which it performs):
  # no build-tree lock, so these tests run in parallel with each other and with the rest.
  add_test(NAME "compile_fail: ${_name}"
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only ${_awj_cf_includes} ${_src})
  # Passing needs the compile to fail *with our message*: a compile failing for another reason
  # fails the test (stronger than WILL_FAIL alone).
  set_tests_properties("compile_fail: ${_name}" PROPERTIES PASS_REGULAR_EXPRESSION "${_expect}"
                       LABELS compile_fail)
endforeach()

# ---- compile tests: the sources of compile/ must compile ----
# The public option structs written with C++20 designated initializers in declaration order
# (compile/designated_initializers.cpp), with the compiler's check of the members such an
# initializer leaves out as an error: GCC warns (-Wextra, as the project builds) for a member that
# has no default member initializer. Syntax only, as the compile-fail tests.
add_test(NAME "compile: the public option structs take designated initializers in declaration order"
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -Werror=missing-field-initializers ${_awj_cf_includes}
                 ${CMAKE_CURRENT_SOURCE_DIR}/compile/designated_initializers.cpp)
# COST (here and on the long example and package tests): CTest starts the costliest tests first
# when it runs two at a time, so that the longest (this one about 20 s) do not end the run alone
set_tests_properties("compile: the public option structs take designated initializers in declaration order" PROPERTIES LABELS compile COST 40)
if(TARGET awj_zoltan)
  set(_awj_cp_mpi "")
  foreach(_d ${MPI_CXX_INCLUDE_DIRS} ${AWJ_ZOLTAN_INCLUDE_DIR})
    if(NOT _d IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
      list(APPEND _awj_cp_mpi -isystem ${_d})
    endif()
  endforeach()
  add_test(NAME "compile: the MPI decompositions' option structs take designated initializers in declaration order"
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -Werror=missing-field-initializers ${_awj_cf_includes} ${_awj_cp_mpi}
                   ${CMAKE_CURRENT_SOURCE_DIR}/compile/designated_initializers_mpi.cpp)
  set_tests_properties("compile: the MPI decompositions' option structs take designated initializers in declaration order"
                       PROPERTIES LABELS "compile;mpi")
endif()

# ---- link test: every public header, from two translation units ----
# Off in the sanitizer build (AWJ_BUILD_LINK_TEST=OFF): it checks only that the headers link, which the
# Release suite already shows, and costs two all-header translation units.
option(AWJ_BUILD_LINK_TEST "Build the all-headers link test" ON)
if(AWJ_BUILD_LINK_TEST)
  file(GLOB_RECURSE _awj_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/awj/*.hpp)
  # the MPI headers need <mpi.h>: their own link test below, when MPI is there
  list(FILTER _awj_headers EXCLUDE REGEX "^awj/mpi/")
  # the reference-study cases (awj/cases/) instantiate whole solvers in inline functions, about a
  # minute of compile per unit; the examples that run them compile each of them. The kerf case
  # (reduced models only, no solver) stays in.
  list(FILTER _awj_headers EXCLUDE REGEX "^awj/cases/")
  list(APPEND _awj_headers awj/cases/kerf_calibration.hpp awj/cases/kerf_case.hpp)
  set(_inc "")
  foreach(_h ${_awj_headers})
    string(APPEND _inc "#include <${_h}>\n")
  endforeach()
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/link/tu_a.cpp CONTENT "${_inc}int awj_link_tu_a() { return 1; }\n")
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/link/tu_b.cpp CONTENT "${_inc}int awj_link_tu_b() { return 2; }\n")
  add_executable(test_link_all_headers link/main.cpp ${CMAKE_CURRENT_BINARY_DIR}/link/tu_a.cpp ${CMAKE_CURRENT_BINARY_DIR}/link/tu_b.cpp)
  target_link_libraries(test_link_all_headers PRIVATE awj_project_options)
  # The umbrella's precompiled copy (AWJ_PCH) saves each unit the parse; every header is still
  # compiled into both units, so a definition that is not inline still fails the link.
  awj_umbrella_pch(test_link_all_headers)
  # its main only declares the two units' functions: loading the precompiled umbrella would cost it 5 s
  set_source_files_properties(link/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  add_test(NAME "link: all public headers from two translation units" COMMAND test_link_all_headers)
  set_tests_properties("link: all public headers from two translation units" PROPERTIES LABELS package)
  if(TARGET awj_mpi)
    file(GLOB_RECURSE _awj_mpi_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/awj/mpi/*.hpp)
    if(NOT TARGET awj_zoltan)
      list(FILTER _awj_mpi_headers EXCLUDE REGEX "(partition|dem|fem|sph|wear|penalty)\\.hpp$")  # need Zoltan
    endif()
    set(_inc "")
    foreach(_h ${_awj_mpi_headers})
      string(APPEND _inc "#include <${_h}>\n")
    endforeach()
    file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/link/mpi_a.cpp CONTENT "${_inc}int awj_link_tu_a() { return 1; }\n")
    file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/link/mpi_b.cpp CONTENT "${_inc}int awj_link_tu_b() { return 2; }\n")
    add_executable(test_link_mpi_headers link/main.cpp ${CMAKE_CURRENT_BINARY_DIR}/link/mpi_a.cpp ${CMAKE_CURRENT_BINARY_DIR}/link/mpi_b.cpp)
    target_link_libraries(test_link_mpi_headers PRIVATE awj_project_options awj_mpi $<TARGET_NAME_IF_EXISTS:awj_zoltan>)
    add_test(NAME "link: the MPI headers from two translation units" COMMAND test_link_mpi_headers)
    set_tests_properties("link: the MPI headers from two translation units" PROPERTIES LABELS "package;mpi"
                         ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endif()
endif()

# ---- MPI: runs spread over ranks (awj/mpi/runs.hpp) and Zoltan's RCB, on 1, 2 and 3 ranks ----
# awj_mpi_test(<executable> <source> <what it checks> <libraries...>): one test per rank count,
# oversubscribed on a 2-core machine, one OpenMP thread per rank.
function(awj_mpi_test exe src what)
  add_executable(${exe} ${src})
  target_link_libraries(${exe} PRIVATE awj_project_options $<TARGET_NAME_IF_EXISTS:awj_instances> ${ARGN})
  target_compile_options(${exe} PRIVATE ${_awj_test_opt})
  foreach(_n 1 2 3)
    set(_t "mpi: ${what} - ranks ${_n}")
    add_test(NAME "${_t}" COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_n} --oversubscribe ${MPIEXEC_PREFLAGS}
                                  $<TARGET_FILE:${exe}> ${MPIEXEC_POSTFLAGS})
    set_tests_properties("${_t}" PROPERTIES LABELS mpi TIMEOUT 120
                         ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  endforeach()
endfunction()
if(TARGET awj_mpi AND MPIEXEC_EXECUTABLE)
  awj_mpi_test(test_mpi_run_spread mpi/run_spread.cpp
               "run_spread gives the serial loop's results in run order and reports a failing run on every rank" awj_mpi)
  if(TARGET awj_zoltan)
    awj_mpi_test(test_mpi_partition mpi/partition.cpp
                 "Zoltan RCB balances a costly corner and its kept cuts name every point's rank" awj_zoltan)
    awj_mpi_test(test_mpi_dem mpi/dem.cpp
                 "DEM across ranks gives the serial run bit for bit and restarts on another rank count" awj_zoltan)
    awj_mpi_test(test_mpi_fem mpi/fem.cpp
                 "FEM across ranks gives the serial run bit for bit with erosion across the cuts and restarts on another rank count" awj_zoltan)
    awj_mpi_test(test_mpi_dem_fem mpi/dem_fem.cpp
                 "DEM-FEM contact across ranks gives the serial run bit for bit and conserves momentum" awj_zoltan)
    awj_mpi_test(test_mpi_wear mpi/wear.cpp
                 "a wear map across ranks sums every impact once on its face's owner and gives the serial map bit for bit" awj_zoltan)
    awj_mpi_test(test_mpi_sph_dem mpi/sph_dem.cpp
                 "SPH-DEM drag across ranks gives the serial run to round-off and conserves momentum" awj_zoltan)
    awj_mpi_test(test_mpi_sph_dem_penalty mpi/sph_dem_penalty.cpp
                 "SPH-DEM penalty across ranks gives the serial run to round-off and returns every reaction and refuses bad input" awj_zoltan)
    awj_mpi_test(test_mpi_sph_fem_penalty mpi/sph_fem_penalty.cpp
                 "SPH-FEM penalty across ranks gives the serial run to round-off and returns every reaction and refuses bad input" awj_zoltan)
    awj_mpi_test(test_mpi_sph mpi/sph.cpp
                 "SPH across ranks gives the serial run to round-off with mass and momentum conserved and restarts on another rank count" awj_zoltan)
  endif()
endif()

# ---- the VTK frames open in VTK's own readers ----
# write_frames writes grain, water, hexahedron-mesh and surface frames; check_frames.py reads them
# with vtkXMLUnstructuredGridReader / vtkXMLPolyDataReader. The interpreter: the Python 3 CMake
# finds, or VTK's own vtkpython, whichever imports VTK's XML readers (scripts/install-deps
# installs python3-vtk9, so CI registers and runs the test).
add_executable(test_vtk_write_frames vtk/write_frames.cpp)
target_link_libraries(test_vtk_write_frames PRIVATE awj_project_options)
find_package(Python3 COMPONENTS Interpreter QUIET)
find_program(AWJ_VTKPYTHON NAMES vtkpython vtkpython-9.1 vtkpython-9.0)
set(_awj_vtk_python "")
foreach(_py ${Python3_EXECUTABLE} ${AWJ_VTKPYTHON})
  execute_process(COMMAND ${_py} -c "import vtkmodules.vtkIOXML" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(_awj_vtk_python ${_py})
    break()
  endif()
endforeach()
if(_awj_vtk_python)
  add_test(NAME "io: grain water and mesh VTK frames open in VTK's own readers with every value written"
           COMMAND ${CMAKE_COMMAND} -DWRITER=$<TARGET_FILE:test_vtk_write_frames> -DPYTHON=${_awj_vtk_python}
                   -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/vtk/check_frames.py -DOUT=${CMAKE_CURRENT_BINARY_DIR}/vtk_frames
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/vtk/run.cmake)
  set_tests_properties("io: grain water and mesh VTK frames open in VTK's own readers with every value written"
                       PROPERTIES LABELS io TIMEOUT 120)
else()
  message(STATUS "no Python with VTK (python3-vtk9): the test that VTK reads the frames is not registered")
endif()

# ---- MPI: a decomposition's frames as .pvtu pieces in one .pvd series, read back by VTK ----
if(TARGET awj_zoltan AND MPIEXEC_EXECUTABLE)
  add_executable(test_mpi_vtk mpi/vtk.cpp)
  target_link_libraries(test_mpi_vtk PRIVATE awj_project_options awj_zoltan)
  if(_awj_vtk_python)
    foreach(_n 1 2 3)
      set(_t "mpi: a decomposition's frames as .pvtu pieces in one .pvd series read back by VTK with every grain once - ranks ${_n}")
      add_test(NAME "${_t}"
               COMMAND ${CMAKE_COMMAND} -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DRANKS=${_n} -DWRITER=$<TARGET_FILE:test_mpi_vtk>
                       -DPYTHON=${_awj_vtk_python} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/mpi/check_pvtu.py
                       -DOUT=${CMAKE_CURRENT_BINARY_DIR}/mpi_pvtu_${_n} -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/pvtu_run.cmake)
      set_tests_properties("${_t}" PROPERTIES LABELS mpi TIMEOUT 120
                           ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
    endforeach()
  endif()
endif()

# ---- the library core includes neither CLI11 nor nlohmann/json ----
# The umbrella header, preprocessed: every header it pulls in is listed (-M) and none may come
# from CLI11 or nlohmann/json (only io/cli.hpp and io/json.hpp use them, outside the umbrella).
add_test(NAME "io: the umbrella header includes neither CLI11 nor nlohmann json"
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} "-DINCLUDES=${_awj_cf_includes}"
                 -DHEADER=${PROJECT_SOURCE_DIR}/include/awj/awj.hpp -P ${CMAKE_CURRENT_SOURCE_DIR}/link/umbrella_deps.cmake)
set_tests_properties("io: the umbrella header includes neither CLI11 nor nlohmann json" PROPERTIES LABELS io)

# ---- package tests ----
add_test(NAME "package: find_package against the installed tree"
         COMMAND ${CMAKE_COMMAND} -DAWJ_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DAWJ_BINARY_DIR=${PROJECT_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_installed -DMODE=installed
                 -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
add_test(NAME "package: add_subdirectory consumer"
         COMMAND ${CMAKE_COMMAND} -DAWJ_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DAWJ_BINARY_DIR=${PROJECT_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_subdir -DMODE=subdir
                 -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
set_tests_properties("package: find_package against the installed tree" "package: add_subdirectory consumer"
                     PROPERTIES LABELS package TIMEOUT 600 COST 35)

# ---- the validation page's tests carry the label `validation` ----
add_test(NAME "docs: every test the validation pages name carries the label validation"
         COMMAND ${CMAKE_COMMAND} -DDOC=${PROJECT_SOURCE_DIR}/docs/validation.md
                 -DPAGES=${PROJECT_SOURCE_DIR}/docs/validation -DBUILD=${PROJECT_BINARY_DIR}
                 -DCTEST=${CMAKE_CTEST_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs_labels/check.cmake)
set_tests_properties("docs: every test the validation pages name carries the label validation" PROPERTIES LABELS package)
