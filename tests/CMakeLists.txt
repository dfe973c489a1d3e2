find_path(DOCTEST_INCLUDE_DIR doctest/doctest.h REQUIRED)
find_path(VALIJSON_INCLUDE_DIR valijson/validator.hpp REQUIRED)

# One test binary; suites mirror the source tree (tests/sim/... tests sim/...).
file(GLOB_RECURSE CROWD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(crowd_tests ${CROWD_TEST_SOURCES})
target_include_directories(crowd_tests SYSTEM PRIVATE ${DOCTEST_INCLUDE_DIR} ${VALIJSON_INCLUDE_DIR})
target_include_directories(crowd_tests SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_compile_definitions(crowd_tests PRIVATE CROWD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CROWDSIM_EXE="$<TARGET_FILE:crowdsim>"
  # The install suite runs cmake --install on this build tree.
  CROWD_BINARY_DIR="${CMAKE_BINARY_DIR}" CROWD_CMAKE_COMMAND="${CMAKE_COMMAND}")
target_link_libraries(crowd_tests PRIVATE crowd_run_files crowd_sim crowd_render nlohmann_json::nlohmann_json)
target_link_libraries(crowd_tests PRIVATE crowd_assetgen)
# ui/ suites: the panels' logic that needs no window (followEdits).
target_link_libraries(crowd_tests PRIVATE crowd_ui)
# The LLM suites: crowd_llm against a real local server (tests/llm/fake_server.*).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(crowd_tests PRIVATE crowd_llm PkgConfig::HTTPLIB)
target_include_directories(crowd_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(crowd_tests crowdsim crowdsim-fake-llm)
crowd_warnings(crowd_tests)
# GCC 12 at -O3 reports a false -Wrestrict inside std::string code that valijson
# instantiates (GCC bug 105329); it is not in our code.
target_compile_options(crowd_tests PRIVATE -Wno-restrict)

# Each doctest test suite is its own ctest entry, so ctest's summary names what failed.
set(CROWD_SUITES scenario scenarios edit navmesh steering world world_threads determinism validation app export perception grouping mind minds_system rule_brain paper_scenes runner render render_threads gltf assets gui llm_protocol llm_untrusted llm_transport llm_replay llm_threads llm_engine install report ui_fuzz camera layout)
foreach(suite ${CROWD_SUITES})
  add_test(NAME ${suite} COMMAND crowd_tests --test-suite=${suite} --no-intro=true)
  set_tests_properties(${suite} PROPERTIES WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
add_test(NAME suites_complete COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:crowd_tests> "-DSUITES=${CROWD_SUITES}"
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_suites.cmake)

# The threaded suites again, in their own small binary, for the ThreadSanitizer build (the
# tsan preset): the sim thread, command posters and snapshot readers at once.
if(CROWD_TSAN)
  set(CROWD_TSAN_SUITES runner edit llm_threads app world_threads render_threads)
  add_executable(crowd_tsan_tests main.cpp sim/world/runner_test.cpp sim/world/worker_pool_test.cpp sim/world/rerun_test.cpp sim/edit/edit_test.cpp llm/threads_test.cpp
                 llm/fake_server.cpp app/run_files_writer_test.cpp render/view_worker_test.cpp)
  target_include_directories(crowd_tsan_tests SYSTEM PRIVATE ${DOCTEST_INCLUDE_DIR})
  target_include_directories(crowd_tsan_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(crowd_tsan_tests PRIVATE CROWD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(crowd_tsan_tests PRIVATE crowd_run_files crowd_sim crowd_render crowd_llm PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
  crowd_warnings(crowd_tsan_tests)
  foreach(suite ${CROWD_TSAN_SUITES})
    add_test(NAME tsan_${suite} COMMAND crowd_tsan_tests --test-suite=${suite} --no-intro=true)
  endforeach()
  # llvmpipe's rasterizer threads synchronise through futexes that ThreadSanitizer cannot
  # see (Debian's Mesa is not instrumented), so it reports races inside libOSMesa between
  # them. With LP_NUM_THREADS=0 llvmpipe draws on the calling thread, and what is tested
  # is our threads: the view worker, the UI thread and the PNG encoder.
  set_tests_properties(tsan_render_threads PROPERTIES ENVIRONMENT LP_NUM_THREADS=0)
endif()
