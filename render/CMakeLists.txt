# boomsim_render_spec: what a job asks of its pictures, the figure catalogue's names, and the
# loader of the render module. Light: no drawing library, so every binary may link it.
add_library(boomsim_render_spec
  figure_spec.cc
  video_spec.cc
  module_loader.cc
)
target_include_directories(boomsim_render_spec PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_render_spec PUBLIC boomsim_sim tl::expected PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(boomsim_render_spec PRIVATE
  BOOMSIM_MODULE_RELATIVE="${BOOMSIM_MODULE_RELATIVE}")

# boomsim_render: trajectories into figures (MathGL; PNGs encoded by OpenCV's imgcodecs). No job
# files. Tests and benchmarks link it directly; boomsim reaches it only through the module below.
add_library(boomsim_render
  plot.cc
  png.cc
  figures.cc
  hydraulic_figures.cc
  study_figures.cc
  bode_figures.cc
  stability_figures.cc
)
target_include_directories(boomsim_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(boomsim_render SYSTEM PUBLIC ${OPENCV_INCLUDE_DIR})
target_link_libraries(boomsim_render
  PUBLIC boomsim_render_spec tl::expected ${OPENCV_FIGURE_LIBRARIES}
  PRIVATE ${MATHGL_LIBRARY} Threads::Threads gomp)  # gomp: MathGL's OpenMP, held to one thread

# boomsim_video: the 3D scene (OSMesa, assimp) and the video (OpenCV VideoWriter, libavformat).
add_library(boomsim_video
  offscreen_gl.cc
  meshes.cc
  scene.cc
  scene_frame.cc
  scene_geometry.cc
  scene_cylinders.cc
  scene_gl.cc
  scene_shaders.cc
  overlay.cc
  mp4.cc
  video.cc
)
target_compile_definitions(boomsim_video PRIVATE
  BOOMSIM_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets"
  BOOMSIM_ASSETS_RELATIVE="${BOOMSIM_ASSETS_RELATIVE}")
target_link_libraries(boomsim_video
  PUBLIC boomsim_render ${OPENCV_videoio_LIBRARY}
  PRIVATE PkgConfig::OSMESA PkgConfig::LIBAV assimp::assimp Threads::Threads ${CMAKE_DL_LIBS})

# The render modules, loaded by boomsim only when a run draws (render/module.h): boomsim-render.so
# the figures, boomsim-video.so the video, which boomsim-render.so loads only when a video is
# asked for, so that figures never load the video's libraries (OSMesa and LLVM, assimp,
# libavformat, OpenCV's videoio: half of the closure). Both sit beside the binaries in the build
# tree and in lib/boomsim/ when installed; each exports one symbol.
add_library(boomsim_render_module MODULE module.cc)
target_link_libraries(boomsim_render_module PRIVATE boomsim_render ${CMAKE_DL_LIBS})
add_library(boomsim_video_module MODULE video_module.cc)
target_link_libraries(boomsim_video_module PRIVATE boomsim_video)
set_target_properties(boomsim_render_module PROPERTIES OUTPUT_NAME boomsim-render)
set_target_properties(boomsim_video_module PROPERTIES OUTPUT_NAME boomsim-video)
# Whatever needs the render module may make a video: both are built.
add_dependencies(boomsim_render_module boomsim_video_module)
foreach(module boomsim_render_module boomsim_video_module)
  set_target_properties(${module} PROPERTIES
    PREFIX "" SUFFIX ".so" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${module} PRIVATE -Wl,--exclude-libs,ALL)
  if(NOT BOOMSIM_SANITIZE AND NOT BOOMSIM_FUZZ)
    # Every symbol resolved at link time (under sanitizers the runtime comes from the executable).
    target_link_options(${module} PRIVATE -Wl,--no-undefined)
  endif()
  install(TARGETS ${module} LIBRARY DESTINATION ${BOOMSIM_MODULE_DIR})
endforeach()
