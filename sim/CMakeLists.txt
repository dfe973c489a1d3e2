add_library(crowd_sim STATIC
  scenario.cpp scenario_reader.cpp scenario_read.cpp scenario_spawn.cpp scenario_write.cpp
  scenario_geometry.cpp
  navmesh.cpp
  steering.cpp
  world.cpp world_edit.cpp edit.cpp
  perception.cpp grouping.cpp
  mind.cpp minds_system.cpp
  rule_brain.cpp rule_text.cpp rule_events.cpp rule_plan.cpp rule_dialog.cpp
  snapshot.cpp runner.cpp
)
target_include_directories(crowd_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_sim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowd_sim PRIVATE nlohmann_json::nlohmann_json ${DETOUR_LIB} ${RECAST_LIB} PUBLIC Threads::Threads)
crowd_warnings(crowd_sim)
# glTF environments come from crowd_gltf (gltf/), outside sim/: tinygltf stays out of here.
target_link_libraries(crowd_sim PRIVATE crowd_gltf)
add_subdirectory(llm)
