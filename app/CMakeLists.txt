add_executable(crowdsim
  main.cpp
  run.cpp
  bench.cpp
  llm_cli.cpp
  bench_llm.cpp
  # bench llm runs the project's test LLM server in-process.
  ${PROJECT_SOURCE_DIR}/tests/llm/fake_server.cpp
)
target_include_directories(crowdsim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowdsim PRIVATE crowd_sim crowd_llm nlohmann_json::nlohmann_json ${DETOUR_CROWD_LIB} ${DETOUR_LIB})
crowd_warnings(crowdsim)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(crowdsim PRIVATE PkgConfig::HTTPLIB)

add_executable(crowdsim-fake-llm fake_llm_main.cpp ${PROJECT_SOURCE_DIR}/tests/llm/fake_server.cpp)
target_include_directories(crowdsim-fake-llm PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crowdsim-fake-llm PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
crowd_warnings(crowdsim-fake-llm)
