# crowd_render: the OpenGL 3.3 core renderer, first-person views and GL contexts (DESIGN §9).
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)
find_library(OSMESA_LIB OSMesa REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_package(ZLIB REQUIRED)

add_library(crowd_render STATIC
  camera.cpp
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
  video.cpp
  snapshot_scene.cpp
)
target_include_directories(crowd_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(crowd_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIR} ${STB_INCLUDE_DIR})
target_link_libraries(crowd_render PUBLIC crowd_sim glad PRIVATE ${OSMESA_LIB} ZLIB::ZLIB Threads::Threads)
crowd_warnings(crowd_render)
