# crowd_gltf: glTF 2.0 environments into sim::EnvMesh (tinygltf, header only, with Debian's
# stb_image from libstb). Kept out of sim/, which includes no tinygltf (DESIGN §1); it needs
# only the plain-data header sim/scenario/env_mesh.h.
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIB NAMES libstb.a stb REQUIRED)
add_library(crowd_gltf STATIC gltf_env.cpp)
target_include_directories(crowd_gltf PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_gltf SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(crowd_gltf PRIVATE nlohmann_json::nlohmann_json ${STB_LIB})
crowd_warnings(crowd_gltf)
