add_executable(crowdsim
  main.cpp
  run.cpp
  bench.cpp
  gui.cpp
  view_worker.cpp
  run_render.cpp
  bench_vision.cpp
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
target_include_directories(crowdsim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowdsim PRIVATE crowd_sim crowd_render crowd_ui PkgConfig::GLFW3 ${CMAKE_DL_LIBS} nlohmann_json::nlohmann_json ${DETOUR_CROWD_LIB} ${DETOUR_LIB})
crowd_warnings(crowdsim)
target_compile_definitions(crowdsim PRIVATE CROWD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
