cmake_minimum_required(VERSION 3.25)
project(awj VERSION 0.1.0 DESCRIPTION "Header-only coupled SPH-DEM-FEM library for abrasive waterjet machining" LANGUAGES CXX)

# Tests, examples and benchmarks are built only when awj is the top-level project, so that
# add_subdirectory / FetchContent consumers get just the library target.
if(PROJECT_IS_TOP_LEVEL)
  set(_awj_top ON)
else()
  set(_awj_top OFF)
endif()
option(AWJ_BUILD_TESTS "Build the awj tests" ${_awj_top})
option(AWJ_BUILD_EXAMPLES "Build the awj examples" ${_awj_top})
option(AWJ_BUILD_BENCH "Build the awj benchmarks (needs Google Benchmark)" ${_awj_top})
option(AWJ_OPENMP "Use OpenMP in the project's own targets (awj::openmp is always offered when found)" ON)
option(AWJ_MPI "Offer awj::mpi (and build the MPI parts of the examples and tests) when MPI is found" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS headers)
find_package(OpenMP COMPONENTS CXX)
# Optional MPI (Open MPI from libopenmpi-dev, scripts/install-deps): awj::mpi for <awj/mpi/*.hpp>.
# The library, its tests and examples build and pass without it.
if(AWJ_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
# The examples' command lines (io/cli.hpp: CLI11) and summaries (io/json.hpp: nlohmann/json), both
# header-only, from their Debian packages' CMake configs (scripts/install-deps); never downloaded.
# The library itself needs neither: awj::awj and <awj/awj.hpp> do not include these two headers.
find_package(CLI11 2.1 CONFIG)
find_package(nlohmann_json 3.11 CONFIG)
if((AWJ_BUILD_TESTS OR AWJ_BUILD_EXAMPLES OR AWJ_BUILD_BENCH) AND NOT (CLI11_FOUND AND nlohmann_json_FOUND))
  message(FATAL_ERROR "awj's examples, tests and benchmarks need CLI11 >= 2.1 (libcli11-dev) and nlohmann/json >= 3.11 "
                      "(nlohmann-json3-dev): run scripts/install-deps, or configure with AWJ_BUILD_TESTS, "
                      "AWJ_BUILD_EXAMPLES and AWJ_BUILD_BENCH OFF for the library alone")
endif()

add_library(awj INTERFACE)
add_library(awj::awj ALIAS awj)
target_compile_features(awj INTERFACE cxx_std_20)
target_include_directories(awj INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(awj INTERFACE Eigen3::Eigen Boost::headers)

# Opt-in OpenMP: link awj::openmp instead of awj::awj to get parallel hot loops.
# The library is correct without it (the pragmas are ignored).
if(OpenMP_CXX_FOUND)
  add_library(awj_openmp INTERFACE)
  add_library(awj::openmp ALIAS awj_openmp)
  set_target_properties(awj_openmp PROPERTIES EXPORT_NAME openmp)
  target_link_libraries(awj_openmp INTERFACE awj OpenMP::OpenMP_CXX)
endif()

# awj::io: awj plus CLI11 and nlohmann/json, for <awj/io/cli.hpp> and <awj/io/json.hpp>.
if(CLI11_FOUND AND nlohmann_json_FOUND)
  add_library(awj_io INTERFACE)
  add_library(awj::io ALIAS awj_io)
  set_target_properties(awj_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(awj_io INTERFACE awj CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

# awj::mpi: awj plus MPI, for <awj/mpi/*.hpp> (parameter sweeps spread over ranks); defines
# AWJ_HAVE_MPI for code that has an MPI path.
if(MPI_CXX_FOUND)
  add_library(awj_mpi INTERFACE)
  add_library(awj::mpi ALIAS awj_mpi)
  set_target_properties(awj_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(awj_mpi INTERFACE awj MPI::MPI_CXX)
  target_compile_definitions(awj_mpi INTERFACE AWJ_HAVE_MPI=1)
endif()

# awj_zoltan (in-tree, not installed yet): awj::mpi plus Zoltan (Debian's libtrilinos-zoltan-dev),
# for <awj/mpi/partition.hpp>. Found by its header and library: the package's CMake config lists
# PT-Scotch development files that the package does not pull in, which the library does not need
# to link.
if(TARGET awj_mpi)
  find_path(AWJ_ZOLTAN_INCLUDE_DIR zoltan.h PATH_SUFFIXES trilinos)
  find_library(AWJ_ZOLTAN_LIBRARY trilinos_zoltan)
  if(AWJ_ZOLTAN_INCLUDE_DIR AND AWJ_ZOLTAN_LIBRARY)
    add_library(awj_zoltan INTERFACE)
    target_include_directories(awj_zoltan SYSTEM INTERFACE ${AWJ_ZOLTAN_INCLUDE_DIR})
    target_link_libraries(awj_zoltan INTERFACE awj_mpi ${AWJ_ZOLTAN_LIBRARY})
  endif()
endif()

# What the project's own programs link: awj, plus OpenMP when asked for and found.
add_library(awj_project_options INTERFACE)
target_compile_options(awj_project_options INTERFACE -Wall -Wextra -Wpedantic -Werror)
# sqrt without errno: the SPH pair loops vectorise only then (include/awj/sph/solver.hpp, top;
# docs/performance.md, "Compiler flags for downstream builds"). errno is read only after
# strtod/strtol (CLI11's number conversion in io/cli.hpp), which the flag does not touch.
target_compile_options(awj_project_options INTERFACE -fno-math-errno)
if(AWJ_OPENMP AND OpenMP_CXX_FOUND)
  target_link_libraries(awj_project_options INTERFACE awj_openmp)
else()
  target_link_libraries(awj_project_options INTERFACE awj)
endif()
if(TARGET awj_io)
  target_link_libraries(awj_project_options INTERFACE awj_io)
endif()
# The project's programs (the examples, bench/speed_accuracy) compile the command-line parser once
# (AWJ_CLI_COMPILED, awj/io/cli.hpp): CLI11's code is about 6.5 s of CPU per program at -O3, most of
# a small example's compile. The tests compile it inline (header-only), as a user's program does.
if(TARGET awj_io)
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/awj_cli_compiled.cpp
       CONTENT "// Generated by CMakeLists.txt: awj::io::cli compiled once (AWJ_CLI_COMPILED).\n#include <awj/io/cli_impl.hpp>\n")
  add_library(awj_cli_compiled OBJECT EXCLUDE_FROM_ALL ${PROJECT_BINARY_DIR}/awj_cli_compiled.cpp)
  target_link_libraries(awj_cli_compiled PUBLIC awj_project_options)
  target_compile_definitions(awj_cli_compiled PUBLIC AWJ_CLI_COMPILED)
endif()

# The solver configurations the tests and examples share, compiled once (awj/instances/: explicit
# instantiation definitions in awj_instances, declarations in every unit that links it). A
# configuration is otherwise generated again in every test area and example that uses it; the
# docs (docs/README.md, "Tests") give what that saves. Off: every program compiles its own, as a
# user's header-only program does.
option(AWJ_EXPLICIT_INSTANCES "Compile the solver configurations the tests and examples share once (awj/instances/)" ON)
if(AWJ_EXPLICIT_INSTANCES AND (AWJ_BUILD_TESTS OR AWJ_BUILD_EXAMPLES))
  set(_awj_instance_srcs "")
  foreach(_m dem sph fem)
    file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/awj_instances_${_m}.cpp
         CONTENT "// Generated by CMakeLists.txt: the ${_m} configurations of awj/instances/${_m}.hpp compiled once.\n#define AWJ_DEFINE_INSTANCES\n#include <awj/instances/${_m}.hpp>\n")
    list(APPEND _awj_instance_srcs ${PROJECT_BINARY_DIR}/awj_instances_${_m}.cpp)
  endforeach()
  add_library(awj_instances STATIC EXCLUDE_FROM_ALL ${_awj_instance_srcs})
  target_link_libraries(awj_instances PUBLIC awj_project_options)
  target_compile_definitions(awj_instances INTERFACE AWJ_EXTERN_INSTANCES)
endif()

# The project's own programs that include the umbrella header <awj/awj.hpp> anyway (the examples,
# bench/speed_accuracy) share one precompiled copy of it: the umbrella costs about 23 s of CPU to
# parse per translation unit (`-fsyntax-only`), its precompiled form a fraction of that (docs/README.md, "Tests"). Only
# these targets get it, so every other translation unit still has to include what it uses.
option(AWJ_PCH "Precompile <awj/awj.hpp> for the examples and benchmarks that include it" ON)
function(awj_umbrella_pch target)
  if(NOT AWJ_PCH)
    return()
  endif()
  # every user of the one precompiled copy compiles with the same definitions: with the shared
  # configurations compiled once (awj_instances), all of them declare them
  if(TARGET awj_instances)
    target_link_libraries(${target} PRIVATE awj_instances)
  endif()
  get_property(_owner GLOBAL PROPERTY AWJ_PCH_OWNER)
  if(_owner)
    target_precompile_headers(${target} REUSE_FROM ${_owner})
  else()
    target_precompile_headers(${target} PRIVATE <awj/awj.hpp>)
    set_property(GLOBAL PROPERTY AWJ_PCH_OWNER ${target})
  endif()
endfunction()

# The precompiled umbrella's owner: a target of its own, first in the build and with the fewest
# definitions (GCC refuses a precompiled header made with a macro its user lacks; the examples add
# AWJ_CLI_COMPILED), so that the examples, the link test and bench/speed_accuracy all reuse it.
if(AWJ_PCH AND (AWJ_BUILD_TESTS OR AWJ_BUILD_EXAMPLES OR AWJ_BUILD_BENCH))
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/awj_pch_owner.cpp
       CONTENT "// Generated by CMakeLists.txt: the owner of the precompiled <awj/awj.hpp> (AWJ_PCH).\nint awj_pch_owner() { return 0; }\n")
  add_library(awj_pch_owner OBJECT EXCLUDE_FROM_ALL ${PROJECT_BINARY_DIR}/awj_pch_owner.cpp)
  target_link_libraries(awj_pch_owner PRIVATE awj_project_options)
  awj_umbrella_pch(awj_pch_owner)
endif()

# ---- install + package config ----
install(DIRECTORY include/awj DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The examples' plotting scripts: in <build>/share/awj/scripts and <prefix>/share/awj/scripts, where
# io::find_plot_script looks beside the program's folder (include/awj/io/plot.hpp).
file(GLOB _awj_plot_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/plot_*.py)
foreach(_s ${_awj_plot_scripts})
  get_filename_component(_n ${_s} NAME)
  configure_file(${_s} ${PROJECT_BINARY_DIR}/share/awj/scripts/${_n} COPYONLY)
endforeach()
install(FILES ${_awj_plot_scripts} DESTINATION ${CMAKE_INSTALL_DATADIR}/awj/scripts)
set(_awj_targets awj)
set(AWJ_HAS_OPENMP OFF)
if(TARGET awj_openmp)
  list(APPEND _awj_targets awj_openmp)
  set(AWJ_HAS_OPENMP ON)
endif()
set(AWJ_HAS_IO OFF)
if(TARGET awj_io)
  list(APPEND _awj_targets awj_io)
  set(AWJ_HAS_IO ON)
endif()
set(AWJ_HAS_MPI OFF)
if(TARGET awj_mpi)
  list(APPEND _awj_targets awj_mpi)
  set(AWJ_HAS_MPI ON)
endif()
install(TARGETS ${_awj_targets} EXPORT awjTargets)
set(AWJ_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/awj)
install(EXPORT awjTargets NAMESPACE awj:: DESTINATION ${AWJ_CMAKE_DIR})
configure_package_config_file(cmake/awjConfig.cmake.in ${PROJECT_BINARY_DIR}/awjConfig.cmake
  INSTALL_DESTINATION ${AWJ_CMAKE_DIR})
# Header-only and architecture independent: the version file does not check pointer size.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/awjConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/awjConfig.cmake ${PROJECT_BINARY_DIR}/awjConfigVersion.cmake
  DESTINATION ${AWJ_CMAKE_DIR})

if(AWJ_BUILD_TESTS)
  enable_testing()
endif()
# The examples before the tests: Ninja starts the ready jobs in the order of build.ninja, and the
# examples hold the build's longest units (nozzle_mixing, whole_stage) and the precompiled umbrella
# they wait for; started first, they no longer end the build on one core.
if(AWJ_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(AWJ_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(AWJ_BUILD_BENCH)
  add_subdirectory(bench)
endif()
