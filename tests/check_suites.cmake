# A ctest entry (suites_complete): every test case of crowd_tests is in a test suite, and
# every suite is one of CROWD_SUITES, so ctest runs them all. A test case outside any
# suite, or in a suite missing from the list, would pass silently by never running.
# Called with -DEXE=<crowd_tests> -DSUITES=<the list, ';'-separated>.
cmake_minimum_required(VERSION 3.16) # IN_LIST
execute_process(COMMAND ${EXE} -tse=?* -ltc OUTPUT_VARIABLE unsuited RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} -ltc failed (${rc})")
endif()
string(REGEX REPLACE "\\[doctest\\][^\n]*\n|=+\n" "" unsuited "${unsuited}")
string(STRIP "${unsuited}" unsuited)
if(NOT unsuited STREQUAL "")
  message(FATAL_ERROR "test cases outside any TEST_SUITE (ctest never runs them):\n${unsuited}")
endif()
execute_process(COMMAND ${EXE} -lts OUTPUT_VARIABLE listed RESULT_VARIABLE rc)
string(REGEX REPLACE "\\[doctest\\][^\n]*\n|=+\n" "" listed "${listed}")
string(REPLACE "\n" ";" listed "${listed}")
set(missing "")
foreach(suite ${listed})
  string(STRIP "${suite}" suite)
  if(NOT suite STREQUAL "" AND NOT suite IN_LIST SUITES)
    list(APPEND missing ${suite})
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "test suites not in CROWD_SUITES (tests/CMakeLists.txt), so ctest never runs them: ${missing}")
endif()
list(LENGTH SUITES n)
message(STATUS "every test case is in one of the ${n} listed suites")
