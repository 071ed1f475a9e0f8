# Run after each build by shapesac_discover_doctest_cases (doctest_discovery.cmake):
# lists the cases of EXECUTABLE and writes OUTPUT, one add_test() and one
# set_tests_properties() per case. Inputs (-D): EXECUTABLE, PREFIX,
# WORKING_DIRECTORY, PROPERTIES (bracket-quoted CMake arguments), OUTPUT,
# EMULATOR (a cross build's CMAKE_CROSSCOMPILING_EMULATOR, a CMake list; may be empty).
#
# The listing is walked line by line as a string, never as a CMake list, so a
# case name may hold ';', '[' or ']'; each name is written as a bracket
# argument. In the --test-case filter a ',' separates filters, so it is
# escaped (doctest reads "\," as a comma).
execute_process(
  COMMAND ${EMULATOR} "${EXECUTABLE}" --list-test-cases
  OUTPUT_VARIABLE listing
  ERROR_VARIABLE errors
  RESULT_VARIABLE status
  WORKING_DIRECTORY "${WORKING_DIRECTORY}")
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${EXECUTABLE} --list-test-cases failed (${status}):\n${listing}\n${errors}")
endif()

set(script "")
set(count 0)
set(emulator "")
foreach(arg IN LISTS EMULATOR)
  string(APPEND emulator "[==[${arg}]==] ")
endforeach()
string(REPLACE "\r" "" listing "${listing}")
while(NOT listing STREQUAL "")
  string(FIND "${listing}" "\n" newline)
  if(newline EQUAL -1)
    set(line "${listing}")
    set(listing "")
  else()
    string(SUBSTRING "${listing}" 0 ${newline} line)
    math(EXPR next "${newline} + 1")
    string(SUBSTRING "${listing}" ${next} -1 listing)
  endif()
  if(line STREQUAL "" OR line MATCHES "^===+$" OR line MATCHES "^\\[doctest\\] ")
    continue()
  endif()
  if(line MATCHES "]==]")
    message(FATAL_ERROR "doctest case name holds ']==]', which the CTest script cannot quote: ${line}")
  endif()
  # doctest matches --test-case without regard to case: two names equal but for case would run together.
  string(TOLOWER "${line}" key)
  if(DEFINED "seen_${key}")
    message(FATAL_ERROR "two doctest cases of ${EXECUTABLE} are named \"${line}\" (ignoring case); CTest needs them unique")
  endif()
  set("seen_${key}" 1)
  string(REPLACE "\\" "\\\\" filter "${line}")
  string(REPLACE "," "\\," filter "${filter}")
  string(APPEND script
    "add_test([==[${PREFIX}/${line}]==] ${emulator}[==[${EXECUTABLE}]==] [==[--test-case=${filter}]==])\n"
    "set_tests_properties([==[${PREFIX}/${line}]==] PROPERTIES WORKING_DIRECTORY [==[${WORKING_DIRECTORY}]==] ${PROPERTIES})\n")
  math(EXPR count "${count} + 1")
endwhile()
if(count EQUAL 0)
  message(FATAL_ERROR "${EXECUTABLE} --list-test-cases listed no case:\n${listing}")
endif()
file(WRITE "${OUTPUT}" "${script}")
