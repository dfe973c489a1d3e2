# crowd_render: the OpenGL 3.3 core renderer, first-person views and GL contexts (DESIGN §9).
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_library(OSMESA_LIB OSMesa REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_package(ZLIB REQUIRED)

# The GL loader (target glad): OpenGL 3.3 core, no extensions, generated into the build
# tree by Debian's glad 2 (package python3-glad) from the Khronos registry it ships.
# --reproducible makes glad read its packaged gl.xml and khrplatform.h instead of fetching
# the latest ones from Khronos, and leaves the date out, so the output depends only on the
# package. It runs in an empty directory because glad prefers a gl.xml in its working
# directory over its own; the old output goes first because glad never rewrites an
# existing khrplatform.h.
find_program(GLAD_EXECUTABLE glad REQUIRED DOC "glad 2's generator (Debian package python3-glad)")
set(GLAD_OUT ${CMAKE_CURRENT_BINARY_DIR}/glad)
set(GLAD_WORK ${CMAKE_CURRENT_BINARY_DIR}/glad-work)
file(MAKE_DIRECTORY ${GLAD_WORK})
add_custom_command(
  OUTPUT ${GLAD_OUT}/src/gl.c ${GLAD_OUT}/include/glad/gl.h ${GLAD_OUT}/include/KHR/khrplatform.h
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${GLAD_OUT}
  COMMAND ${GLAD_EXECUTABLE} --api gl:core=3.3 --extensions= --reproducible --quiet --out-path ${GLAD_OUT} c
  WORKING_DIRECTORY ${GLAD_WORK}
  DEPENDS ${GLAD_EXECUTABLE}
  COMMENT "Generating the OpenGL 3.3 core loader with glad"
  VERBATIM)
add_library(glad STATIC ${GLAD_OUT}/src/gl.c)
target_include_directories(glad SYSTEM PUBLIC ${GLAD_OUT}/include)
set_target_properties(glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(crowd_render STATIC
  camera.cpp
  orbit.cpp
  composite.cpp
  framebuffer.cpp
  gl_program.cpp
  meshes.cpp
  osmesa_context.cpp
  image.cpp
  overlay_lines.cpp
  render_scene.cpp
  renderer.cpp
  shaders.cpp
  text.cpp
  vision.cpp
  view_worker.cpp
  video.cpp
  snapshot_scene.cpp
  hud.cpp
)
target_include_directories(crowd_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIR} ${STB_INCLUDE_DIR})
target_link_libraries(crowd_render PUBLIC crowd_sim glad PRIVATE ${OSMESA_LIB} ZLIB::ZLIB Threads::Threads)
crowd_warnings(crowd_render)
