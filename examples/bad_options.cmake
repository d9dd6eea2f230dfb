# CTest: every example refuses every bad option value on its command line before it simulates or
# writes anything. -DEXAMPLES=<name,name,...> -DEXE_<name>=<executable> -DSRC=<examples source
# folder> -DWORK=<scratch folder>
#
# The options come from each example's --help (io::cli prints every option with its range or
# choices), and their count is checked against the args.number/integer/text/flag calls in the
# example's source, so an option cannot be left out unseen. Each is then given bad
# values: a number or integer below and above its range ("-1" is below every range here, all of
# which start at 0 or more; "1e+30" and "9000000000000000000" are above every range), a choice
# outside its list, a value for a flag; and a few rows by hand (an unparsable number, a missing
# value, an unknown option, a stray argument, the comma-separated lists of grain_impact, the bore
# limit of nozzle_mixing). Each run must exit non-zero, print "invalid <option> = <value>; valid range: <range>" on stderr, and leave
# its working folder (which holds its --out folder) empty.
string(REPLACE "," ";" EXAMPLES "${EXAMPLES}")
file(REMOVE_RECURSE "${WORK}")
set(_checked 0)
set(_failures "")

# one run: `exe` with the arguments `args` (a list) must be refused with `expected` on stderr
function(expect_refusal exe name args expected)
  set(_dir "${WORK}/run")
  file(REMOVE_RECURSE "${_dir}")
  file(MAKE_DIRECTORY "${_dir}")
  execute_process(COMMAND "${exe}" --out "${_dir}/out" ${args} WORKING_DIRECTORY "${_dir}" RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 30)
  file(GLOB _left RELATIVE "${_dir}" "${_dir}/*")
  string(FIND "${err}" "${expected}" _at)
  string(REPLACE ";" " " _shown "${args}")
  if(rc EQUAL 0 OR NOT rc MATCHES "^[0-9]+$")
    set(_why "exit status '${rc}'")
  elseif(_at EQUAL -1)
    set(_why "stderr lacks \"${expected}\": ${err}")
  elseif(_left)
    set(_why "it wrote ${_left}")
  else()
    set(_why "")
  endif()
  if(_why)
    set(_failures "${_failures}\n  ${name} ${_shown}: ${_why}" PARENT_SCOPE)
  endif()
  math(EXPR _n "${_checked} + 1")
  set(_checked ${_n} PARENT_SCOPE)
endfunction()

foreach(_ex ${EXAMPLES})
  set(_exe "${EXE_${_ex}}")
  execute_process(COMMAND "${_exe}" --help RESULT_VARIABLE rc OUTPUT_VARIABLE help ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${_ex} --help failed (${rc}): ${err}")
  endif()
  string(REPLACE ";" "," help "${help}")  # list separators: the help text has semicolons
  # the options the source declares
  if(EXISTS "${SRC}/${_ex}.cpp")
    file(READ "${SRC}/${_ex}.cpp" _src)
  else()
    file(READ "${SRC}/${_ex}/main.cpp" _src)
  endif()
  string(REGEX MATCHALL "args\\.(number|integer|text|flag)\\(" _declared "${_src}")
  list(LENGTH _declared _nd)
  # io::restart_cli(args...) declares three: --checkpoint-every, --restart, --stop-after-steps
  string(REGEX MATCHALL "io::restart_cli\\(args" _restart "${_src}")
  list(LENGTH _restart _nr)
  math(EXPR _nd "${_nd} + 3 * ${_nr}")
  string(REGEX MATCHALL "\n  --[A-Za-z0-9-]+ " _listed "${help}")
  list(LENGTH _listed _nl)
  math(EXPR _nl "${_nl} - 1")  # --help
  if(NOT _nl EQUAL _nd)
    set(_failures "${_failures}\n  ${_ex}: --help lists ${_nl} options, its source declares ${_nd}")
  endif()
  string(REGEX MATCHALL "\n  --[A-Za-z0-9-]+ <text>  " _free "${help}")
  list(LENGTH _free _found)  # free texts (paths, names): any non-empty value is valid
  # numbers and integers: "  --name <number>  help (default d, range [lo, hi])"
  string(REGEX MATCHALL "\n  --[A-Za-z0-9-]+ <(number|integer)>  [^\n]*" _ranged "${help}")
  foreach(_line ${_ranged})
    string(REGEX REPLACE "^\n  (--[A-Za-z0-9-]+) <(number|integer)>  .*, range (\\[[^]]*\\])\\)$" "\\1;\\2;\\3" _f "${_line}")
    list(GET _f 0 _opt)
    list(GET _f 1 _kind)
    list(GET _f 2 _range)
    math(EXPR _found "${_found} + 1")
    if(_kind STREQUAL "number")
      set(_high "1e+30")
      set(_text "${_range}")
    else()
      set(_high "9000000000000000000")
      set(_text "an integer in ${_range}")
    endif()
    foreach(_bad -1 ${_high})
      expect_refusal("${_exe}" ${_ex} "${_opt};${_bad}" "invalid ${_opt} = ${_bad}; valid range: ${_text}")
    endforeach()
  endforeach()
  # choices: "  --name <a|b|c>  help (default a)"
  string(REGEX MATCHALL "\n  --[A-Za-z0-9-]+ <[^>]*\\|[^>]*>  " _choices "${help}")
  foreach(_line ${_choices})
    string(REGEX REPLACE "^\n  (--[A-Za-z0-9-]+) <([^>]*)>  $" "\\1;\\2" _f "${_line}")
    list(GET _f 0 _opt)
    list(GET _f 1 _list)
    math(EXPR _found "${_found} + 1")
    expect_refusal("${_exe}" ${_ex} "${_opt};bogus" "invalid ${_opt} = bogus; valid range: ${_list}")
  endforeach()
  # flags: "  --name  help" (not --help)
  string(REGEX MATCHALL "\n  --[A-Za-z0-9-]+  " _flags "${help}")
  foreach(_line ${_flags})
    string(REGEX REPLACE "^\n  (--[A-Za-z0-9-]+)  $" "\\1" _opt "${_line}")
    if(NOT _opt STREQUAL "--help")
      math(EXPR _found "${_found} + 1")
      expect_refusal("${_exe}" ${_ex} "${_opt}=yes" "invalid ${_opt} = yes; valid range: no value (it is a flag)")
    endif()
  endforeach()
  if(NOT _found EQUAL _nl)
    set(_failures "${_failures}\n  ${_ex}: ${_found} of the ${_nl} options of --help were recognised here")
  endif()
  # the same refusals for any example: an unknown option and a stray argument
  expect_refusal("${_exe}" ${_ex} "--no-such-option;1" "invalid command-line option = --no-such-option; valid range: one of the options listed by --help")
  expect_refusal("${_exe}" ${_ex} "stray" "invalid command-line argument = stray; valid range: options of the form --name value (see --help)")
endforeach()

# by hand: a value that is not a number, a missing value, grain_impact's lists, nozzle_mixing's bore
# limit inside its range but not larger than the tube's bore, and nozzle_mixing's fragment pattern
# (a free text, parsed into volume fractions that must each lie in (0, 1] and sum to one)
if(EXE_jet_speed)
  expect_refusal("${EXE_jet_speed}" jet_speed "--pressure-MPa;abc" "invalid --pressure-MPa = abc; valid range: a number in [0, 1000]")
  expect_refusal("${EXE_jet_speed}" jet_speed "--Cv" "invalid --Cv = (missing); valid range: a number in [0, 1]")
endif()
if(EXE_grain_impact)
  expect_refusal("${EXE_grain_impact}" grain_impact "--speeds;100,fast" "invalid --speeds = 100,fast; valid range: comma-separated numbers")
  expect_refusal("${EXE_grain_impact}" grain_impact "--speeds;100,5000" "invalid --speeds value = 5000; valid range: [1, 2000]")
  expect_refusal("${EXE_grain_impact}" grain_impact "--angles-deg;0,85" "invalid --angles-deg value = 85; valid range: [0, 80]")
endif()
if(EXE_nozzle_mixing)
  expect_refusal("${EXE_nozzle_mixing}" nozzle_mixing "--bore-limit-mm;1"
                 "invalid --bore-limit-mm = 1; valid range: 0 (10 % over the bore) or (1.02, 100], larger than the tube's bore")
endif()

if(EXE_nozzle_mixing)
  expect_refusal("${EXE_nozzle_mixing}" nozzle_mixing "--breakage-fragment-pattern;0.5,0.4"
                 "invalid --breakage-fragment-pattern sum = 0.9; valid range: 1 (to 1e-12)")
  expect_refusal("${EXE_nozzle_mixing}" nozzle_mixing "--breakage-fragment-pattern;0.5,0,0.5"
                 "invalid --breakage-fragment-pattern fraction 1 = 0; valid range: (0, 1]")
  expect_refusal("${EXE_nozzle_mixing}" nozzle_mixing "--breakage-fragment-pattern;0.5,x"
                 "invalid --breakage-fragment-pattern = 0.5,x; valid range: comma-separated volume fractions in (0, 1] summing to 1")
endif()

file(REMOVE_RECURSE "${WORK}")
if(_failures)
  message(FATAL_ERROR "bad options not refused as they should be:${_failures}")
endif()
message(STATUS "${_checked} bad command lines refused")
