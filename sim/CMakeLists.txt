add_library(crowd_sim STATIC
  scenario.cpp
  navmesh.cpp
  steering.cpp
  world.cpp
  perception.cpp grouping.cpp
  mind.cpp minds_system.cpp
  rule_brain.cpp
  snapshot.cpp runner.cpp
  gltf_env.cpp
)
target_include_directories(crowd_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_sim SYSTEM PRIVATE ${RECAST_INCLUDE_DIR})
target_link_libraries(crowd_sim PRIVATE nlohmann_json::nlohmann_json ${DETOUR_LIB} ${RECAST_LIB} PUBLIC Threads::Threads)
crowd_warnings(crowd_sim)
# glTF environments: tinygltf (header only) with Debian's stb_image from libstb.
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIB NAMES libstb.a stb REQUIRED)
target_include_directories(crowd_sim SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(crowd_sim PRIVATE ${STB_LIB})
add_subdirectory(llm)
