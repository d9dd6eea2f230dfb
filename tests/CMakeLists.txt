# awj tests.
#  unit/<area>/*.cpp        -> one doctest executable test_<area>; each TEST_CASE is one CTest test
#                              (doctest_discover_tests), named "<area>: ..." so `ctest -R <area>`
#                              selects an area. A TEST_SUITE name becomes a CTest label: cases in
#                              TEST_SUITE("validation") carry the label `validation`, long ones
#                              also "slow" (excluded from the sanitizer run). A file whose
#                              tests are all slow says so on a line "// awj-test: slow-only";
#                              with AWJ_BUILD_SLOW_ONLY_TESTS=OFF (the sanitizer preset) it is not
#                              even compiled (its tests would be skipped there anyway).
#                              The label `sanitizer_long` marks a test that is quick in Release
#                              but long under ASan while other tests run its code paths there;
#                              the sanitizer preset skips it.
#  compile_fail/*.cpp       -> must NOT compile; the test passes when the build fails with the
#                              message given on the file's "// expect:" line.
#  link/                    -> every public header included from two translation units, linked.
#  package/                 -> a consumer project against the installed tree and via add_subdirectory.
find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)

add_library(awj_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(awj_doctest_main PUBLIC awj_project_options doctest::doctest)

option(AWJ_BUILD_SLOW_ONLY_TESTS "Compile the test files marked '// awj-test: slow-only'" ON)
# The docs area (tests/unit/docs: every code block of docs/ compiled and run) checks that the docs
# are true, which the Release suite shows; its code paths are the public API that the other areas
# run under the sanitizers anyway. Off in the sanitizer preset: it is the second most costly file
# to compile there (177 s of the 607 s ASan build, session 7) for tests that run in under 1 s.
option(AWJ_BUILD_DOCS_TEST "Build the docs area (tests/unit/docs)" ON)
file(GLOB _awj_areas LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
# Compile order. Ninja 1.11 (Debian 12) starts the ready jobs in the order of build.ninja, which
# follows the order of the targets and of their sources here, so a long file that comes last keeps
# one of CI's two cores idle at the end of the build (test_threads.cpp did, in the ASan build).
# The files below, the longest to compile (ASan build, ninja's .ninja_log), go first, longest first:
# their areas come first in this order, and within an area these files come before the others.
# Every other area and file keeps the alphabetical order. The order changes nothing but the build
# schedule (each area is still one executable, its tests and their CTest names are the same).
set(_awj_compile_first
  reliability/test_restart.cpp fem/test_fem_scenes.cpp threads/test_threads.cpp
  stability/test_stability_map.cpp sph/test_solver.cpp dem/test_solver.cpp)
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
  if(NOT AWJ_BUILD_SLOW_ONLY_TESTS)
    foreach(_src ${_srcs})
      file(STRINGS ${_src} _slow_only REGEX "^// awj-test: slow-only" LIMIT_COUNT 1)
      if(_slow_only)
        list(REMOVE_ITEM _srcs ${_src})
      endif()
    endforeach()
  endif()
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
  add_executable(test_${_area} ${_srcs})
  target_link_libraries(test_${_area} PRIVATE awj_doctest_main awj_project_options doctest::doctest)
  # Optional extra dependencies of an area (e.g. nanoflann for the neighbour tests).
  if(EXISTS ${_dir}/deps.cmake)
    include(${_dir}/deps.cmake)
  endif()
  doctest_discover_tests(test_${_area} ADD_LABELS 1 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                         DISCOVERY_TIMEOUT 60)
endforeach()

# ---- compile-fail tests ----
file(GLOB _awj_cf CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/*.cpp)
foreach(_src ${_awj_cf})
  get_filename_component(_name ${_src} NAME_WE)
  file(STRINGS ${_src} _expect REGEX "^// expect: ")
  string(REPLACE "// expect: " "" _expect "${_expect}")
  if(NOT _expect)
    message(FATAL_ERROR "${_src} has no '// expect: <regex>' line")
  endif()
  add_executable(cf_${_name} EXCLUDE_FROM_ALL ${_src})
  target_link_libraries(cf_${_name} PRIVATE awj)
  add_test(NAME "compile_fail: ${_name}"
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target cf_${_name})
  # Passing needs the build to fail *with our message*: a build failing for another reason fails
  # the test (stronger than WILL_FAIL alone). RUN_SERIAL: it drives the build tree's generator.
  set_tests_properties("compile_fail: ${_name}" PROPERTIES PASS_REGULAR_EXPRESSION "${_expect}"
                       LABELS compile_fail RUN_SERIAL TRUE)
endforeach()

# ---- link test: every public header, from two translation units ----
# Off in the sanitizer build (AWJ_BUILD_LINK_TEST=OFF): it checks only that the headers link, which the
# Release suite already shows, and costs two all-header translation units.
option(AWJ_BUILD_LINK_TEST "Build the all-headers link test" ON)
if(AWJ_BUILD_LINK_TEST)
  file(GLOB_RECURSE _awj_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/awj/*.hpp)
  set(_inc "")
  foreach(_h ${_awj_headers})
    string(APPEND _inc "#include <${_h}>\n")
  endforeach()
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/link/tu_a.cpp CONTENT "${_inc}int awj_link_tu_a() { return 1; }\n")
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/link/tu_b.cpp CONTENT "${_inc}int awj_link_tu_b() { return 2; }\n")
  add_executable(test_link_all_headers link/main.cpp ${CMAKE_CURRENT_BINARY_DIR}/link/tu_a.cpp ${CMAKE_CURRENT_BINARY_DIR}/link/tu_b.cpp)
  target_link_libraries(test_link_all_headers PRIVATE awj_project_options)
  add_test(NAME "link: all public headers from two translation units" COMMAND test_link_all_headers)
  set_tests_properties("link: all public headers from two translation units" PROPERTIES LABELS package)
endif()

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
                     PROPERTIES LABELS package TIMEOUT 600)
