# Dear ImGui panels of the desktop app (DESIGN §10). Debian's libimgui-dev ships imgui and
# its GLFW and OpenGL 3 backends compiled into one static library; its pkg-config file
# lists what that library needs after it (stb's rect packer, GLFW).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_library(crowd_ui STATIC panels.cpp layout.cpp editor.cpp editor_files.cpp editor_relations.cpp editor_events.cpp)
target_include_directories(crowd_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crowd_ui PUBLIC crowd_sim PkgConfig::IMGUI PRIVATE nlohmann_json::nlohmann_json)
# The editor's friendship graph colours agents by role as the viewport does (render::roleColor).
target_link_libraries(crowd_ui PRIVATE crowd_render)
crowd_warnings(crowd_ui)
