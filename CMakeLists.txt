cmake_minimum_required(VERSION 3.25)
project(crowdsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(CROWD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CROWD_TSAN "Build with ThreadSanitizer (the threaded suites only)" OFF)

# Determinism (DESIGN §12): no fused multiply-add contraction, no fast-math, anywhere.
# -fno-math-errno and -fno-trapping-math change no result (they drop errno writes and the
# promise to preserve floating-point exception flags); they let GCC if-convert and
# vectorise the neighbour loops.
add_compile_options(-ffp-contract=off -fno-fast-math -fno-math-errno -fno-trapping-math)
if(CROWD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CROWD_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Warnings as errors for our own targets only.
function(crowd_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()

find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Recast/Detour from Debian ship no CMake config.
find_path(RECAST_INCLUDE_DIR Recast.h PATH_SUFFIXES recastnavigation REQUIRED)
find_library(RECAST_LIB Recast REQUIRED)
find_library(DETOUR_LIB Detour REQUIRED)
find_library(DETOUR_CROWD_LIB DetourCrowd REQUIRED)

add_subdirectory(gltf)
add_subdirectory(sim)
add_subdirectory(llm)
add_subdirectory(render)
add_subdirectory(ui)
add_subdirectory(app)
add_subdirectory(tools/assetgen)

# cmake --install: the programs in <prefix>/bin, what they read at run time in
# <prefix>/share/crowdsim, where app/data_dir.h looks first. Scenarios and assets keep
# their sibling folders, so a scenario's "../assets/..." glTF path still holds.
install(TARGETS crowdsim crowdsim-fake-llm RUNTIME DESTINATION bin)
install(DIRECTORY prompts assets scenarios DESTINATION share/crowdsim)
# crowdsim report runs this script; under share/crowdsim at the path it has in the source
# tree, so one dataPath("tools/report/crowd_report.py") finds it in both.
install(PROGRAMS tools/report/crowd_report.py DESTINATION share/crowdsim/tools/report)
# The sweep page's half, which crowd_report.py imports from its own folder.
install(FILES tools/report/sweep_report.py DESTINATION share/crowdsim/tools/report)

enable_testing()
add_subdirectory(tests)
