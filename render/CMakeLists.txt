# boomsim_render: trajectories into pictures: figures (MathGL), the 3D scene (OSMesa, assimp) and
# the video (OpenCV VideoWriter, libavformat). No job files.
add_library(boomsim_render
  plot.cc
  png.cc
  figures.cc
  offscreen_gl.cc
  meshes.cc
  scene.cc
  overlay.cc
  mp4.cc
  video.cc
)
target_include_directories(boomsim_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(boomsim_render SYSTEM PUBLIC ${OPENCV_INCLUDE_DIR})
target_compile_definitions(boomsim_render PRIVATE
  BOOMSIM_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(boomsim_render
  PUBLIC boomsim_sim tl::expected ${OPENCV_LIBRARIES}
  PRIVATE ${MATHGL_LIBRARY} PkgConfig::OSMESA PkgConfig::LIBAV assimp::assimp Threads::Threads)
