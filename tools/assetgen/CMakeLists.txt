# Our own asset generator (DESIGN §1: assets are made by it and committed).
add_library(crowd_assetgen STATIC paint.cpp paintings.cpp gltf_writer.cpp scenes.cpp)
target_include_directories(crowd_assetgen PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_assetgen SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(crowd_assetgen PUBLIC crowd_sim PRIVATE nlohmann_json::nlohmann_json ${STB_LIB})
crowd_warnings(crowd_assetgen)
# GCC 12 at -O3 reports a false -Wrestrict inside std::string concatenation (GCC bug 105329).
target_compile_options(crowd_assetgen PRIVATE -Wno-restrict)

add_executable(assetgen main.cpp)
target_link_libraries(assetgen PRIVATE crowd_assetgen)
crowd_warnings(assetgen)
