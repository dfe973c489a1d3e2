# The run folder's files (app/run_files.h): scenario.json, trajectories.csv, metrics.csv,
# events.jsonl, summary.json (run_summary.h), and what reads them back (CSV, the walkable
# area of `crowdsim export`). A library of its own with nothing but crowd_sim beneath it,
# so that the desktop app, `crowdsim run` and the tests write the same files, and no GL or
# UI creeps in.
add_library(crowd_run_files STATIC run_files.cpp run_summary.cpp scenario_set.cpp csv.cpp walkable_area.cpp playback.cpp)
target_link_libraries(crowd_run_files PUBLIC crowd_sim nlohmann_json::nlohmann_json)
crowd_warnings(crowd_run_files)

add_executable(crowdsim
  main.cpp
  cli_help.cpp
  run.cpp
  replay.cpp
  sweep.cpp
  bench_record.cpp
  export.cpp
  bench.cpp
  report.cpp
  gui.cpp ui_script.cpp
  gui/options.cpp
  gui/app.cpp
  gui/run_folder.cpp
  gui/automation.cpp
  gui/autosave.cpp
  gui/camera_control.cpp
  gui/input.cpp
  gui/inspector_images.cpp
  gui/timing.cpp
  gui/llm_form.cpp
  gui/minds.cpp
  gui/panels_host.cpp
  gui/viewport.cpp
  gui/viewport_scene.cpp
  vision_worker.cpp
  run_render.cpp
  bench_vision.cpp
  llm_cli.cpp
  bench_llm.cpp
  # bench llm runs the project's test LLM server in-process.
  ${PROJECT_SOURCE_DIR}/tests/llm/fake_server.cpp
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
target_include_directories(crowdsim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowdsim PRIVATE crowd_run_files crowd_sim crowd_render crowd_ui crowd_llm PkgConfig::GLFW3 ${CMAKE_DL_LIBS} nlohmann_json::nlohmann_json ${DETOUR_CROWD_LIB} ${DETOUR_LIB})
crowd_warnings(crowdsim)
target_compile_definitions(crowdsim PRIVATE CROWD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CROWD_VERSION="${PROJECT_VERSION}")
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(crowdsim PRIVATE PkgConfig::HTTPLIB)

add_executable(crowdsim-fake-llm fake_llm_main.cpp ${PROJECT_SOURCE_DIR}/tests/llm/fake_server.cpp)
target_include_directories(crowdsim-fake-llm PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crowdsim-fake-llm PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
crowd_warnings(crowdsim-fake-llm)
