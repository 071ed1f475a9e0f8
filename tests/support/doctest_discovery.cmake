# shapesac_discover_doctest_cases(<target> PREFIX <p> [WORKING_DIRECTORY <dir>] [PROPERTIES <name> <value> ...])
#
# One CTest test per doctest case of <target>, named "<p>/<case name>" and run
# as `<target> --test-case=<case name>`. After each build of <target> the
# executable lists its cases (--list-test-cases) and doctest_add_cases.cmake
# writes the add_test() lines, so a new TEST_CASE needs no re-configure. Every
# discovered test gets LABELS <p>, SKIP_REGULAR_EXPRESSION "SHAPESAC-SKIP:"
# (a case that called SHAPESAC_SKIP, support/skip.hpp, reports Skipped) and
# the PROPERTIES given here. In a cross build each case runs under
# CMAKE_CROSSCOMPILING_EMULATOR (qemu-user: cmake/toolchains/).
#
# The same idea as doctest_discover_tests of doctest's own doctest.cmake, which
# splits the listing into a CMake list: our case names hold ';' and '[', which
# that splits or merges. This one quotes each name as a bracket argument.

# Set in the scope of every directory that includes this file (the function runs there).
set(SHAPESAC_DOCTEST_ADD_CASES_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/doctest_add_cases.cmake")
include_guard(GLOBAL)

function(shapesac_discover_doctest_cases target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "PREFIX;WORKING_DIRECTORY" "PROPERTIES")
  if(NOT arg_PREFIX)
    message(FATAL_ERROR "shapesac_discover_doctest_cases(${target}): PREFIX is required")
  endif()
  if(NOT EXISTS "${SHAPESAC_DOCTEST_ADD_CASES_SCRIPT}")
    message(FATAL_ERROR "shapesac_discover_doctest_cases: include tests/support/doctest_discovery.cmake in this directory first")
  endif()
  if(NOT arg_WORKING_DIRECTORY)
    set(arg_WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  set(cases_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_cases.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_include.cmake")
  # The properties travel to the script as one string, each element bracket-quoted
  # (on the command line, so that a change re-runs the discovery).
  set(props "LABELS [==[${arg_PREFIX}]==] SKIP_REGULAR_EXPRESSION [==[SHAPESAC-SKIP:]==]")
  foreach(p IN LISTS arg_PROPERTIES)
    string(APPEND props " [==[${p}]==]")
  endforeach()
  add_custom_command(TARGET ${target} POST_BUILD
    BYPRODUCTS "${cases_file}"
    COMMAND "${CMAKE_COMMAND}"
            -D "EXECUTABLE=$<TARGET_FILE:${target}>"
            -D "EMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
            -D "PREFIX=${arg_PREFIX}"
            -D "WORKING_DIRECTORY=${arg_WORKING_DIRECTORY}"
            -D "PROPERTIES=${props}"
            -D "OUTPUT=${cases_file}"
            -P "${SHAPESAC_DOCTEST_ADD_CASES_SCRIPT}"
    VERBATIM)
  file(WRITE "${include_file}"
    "if(EXISTS [==[${cases_file}]==])\n"
    "  include([==[${cases_file}]==])\n"
    "else()\n"
    "  add_test([==[${arg_PREFIX}/NOT_BUILT]==] [==[${target}_NOT_BUILT]==])\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
endfunction()
