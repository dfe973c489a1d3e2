# crowd_sim: the simulation, in folders after the data model and the frame pipeline
# (DESIGN §3): scenario/ (the compiled model), nav/ (tactical), steering/ (operational),
# perception/, minds/ (dialog grouping, the mind interface and the rule brain),
# edit/ (live edits), world/ (state, the frame loop, snapshots, the runner thread).
add_library(crowd_sim STATIC
  scenario/scenario.cpp scenario/scenario_reader.cpp scenario/scenario_read.cpp
  scenario/scenario_spawn.cpp scenario/scenario_write.cpp scenario/scenario_geometry.cpp
  nav/navmesh.cpp
  steering/params.cpp steering/steering.cpp
  perception/perception.cpp
  minds/grouping.cpp minds/memory.cpp minds/minds_system.cpp
  minds/rule_brain.cpp minds/rule_text.cpp minds/rule_events.cpp minds/rule_plan.cpp minds/rule_dialog.cpp
  edit/edit.cpp edit/world_edit.cpp
  world/world.cpp world/events.cpp world/snapshot.cpp world/runner.cpp
)
target_include_directories(crowd_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_sim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowd_sim PRIVATE nlohmann_json::nlohmann_json ${DETOUR_LIB} ${RECAST_LIB} PUBLIC Threads::Threads)
crowd_warnings(crowd_sim)
# glTF environments come from crowd_gltf (gltf/), outside sim/: tinygltf stays out of here.
target_link_libraries(crowd_sim PRIVATE crowd_gltf)
