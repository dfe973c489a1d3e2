# Dear ImGui panels of the desktop app (DESIGN §10). Debian's libimgui-dev ships imgui and
# its GLFW and OpenGL 3 backends compiled into one static library.
find_path(IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui REQUIRED)
find_library(IMGUI_LIB imgui REQUIRED)
add_library(crowd_ui STATIC panels.cpp)
target_include_directories(crowd_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_ui SYSTEM PUBLIC ${IMGUI_INCLUDE_DIR})
target_link_libraries(crowd_ui PUBLIC crowd_sim ${IMGUI_LIB} PRIVATE nlohmann_json::nlohmann_json)
crowd_warnings(crowd_ui)
