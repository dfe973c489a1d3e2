add_executable(crowdsim
  main.cpp
  run.cpp
  bench.cpp
  llm_cli.cpp
)
target_include_directories(crowdsim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowdsim PRIVATE crowd_sim crowd_llm nlohmann_json::nlohmann_json ${DETOUR_CROWD_LIB} ${DETOUR_LIB})
crowd_warnings(crowdsim)
