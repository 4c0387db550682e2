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

# boomsim_png: an RGB picture into PNG bytes (OpenCV's imgcodecs, whose closure is 90 shared
# objects: GDAL, GDCM, HEIF, OpenEXR...). Its own module below, so that the figures' module never
# waits for those libraries to load.
add_library(boomsim_png png.cc)
target_include_directories(boomsim_png PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(boomsim_png SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(boomsim_png PUBLIC tl::expected PRIVATE ${OPENCV_FIGURE_LIBRARIES})

# boomsim_figures: trajectories into figures (MathGL). No job files, no PNG encoder of its own
# (render/png.h: boomsim_png where it is linked in, the PNG module in boomsim-render.so).
add_library(boomsim_figures
  plot.cc
  plot_store.cc
  figures.cc
  hydraulic_figures.cc
  study_figures.cc
  bode_figures.cc
  stability_figures.cc
)
target_include_directories(boomsim_figures PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_figures
  PUBLIC boomsim_render_spec tl::expected
  PRIVATE ${MATHGL_LIBRARY} Threads::Threads gomp)  # gomp: MathGL's OpenMP, held to one thread

# boomsim_render: the figures with the PNG encoder linked in. Tests and benchmarks link it
# directly; boomsim reaches the figures only through the modules below.
add_library(boomsim_render INTERFACE)
target_link_libraries(boomsim_render INTERFACE boomsim_figures boomsim_png)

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
target_include_directories(boomsim_video SYSTEM PUBLIC ${OPENCV_INCLUDE_DIR})
target_link_libraries(boomsim_video
  PUBLIC boomsim_render ${OPENCV_videoio_LIBRARY}
  PRIVATE PkgConfig::OSMESA PkgConfig::LIBAV assimp::assimp Threads::Threads ${CMAKE_DL_LIBS})

# The render modules, loaded by boomsim only when a run draws (render/module.h): boomsim-render.so
# the figures, boomsim-png.so their PNG encoder, which boomsim-render.so starts loading on a thread
# of its own as the first figure is drawn, and boomsim-video.so the video, which it loads only
# when a video is asked for, so that figures never load the video's libraries (OSMesa and LLVM,
# assimp, libavformat, OpenCV's videoio: half of the closure). All three sit beside the binaries
# in the build tree and in lib/boomsim/ when installed; each exports one symbol.
add_library(boomsim_render_module MODULE module.cc)
target_link_libraries(boomsim_render_module PRIVATE boomsim_figures ${CMAKE_DL_LIBS})
add_library(boomsim_png_module MODULE png_module.cc)
target_link_libraries(boomsim_png_module PRIVATE boomsim_png boomsim_render_spec)
add_library(boomsim_video_module MODULE video_module.cc)
target_link_libraries(boomsim_video_module PRIVATE boomsim_video)
set_target_properties(boomsim_render_module PROPERTIES OUTPUT_NAME boomsim-render)
set_target_properties(boomsim_png_module PROPERTIES OUTPUT_NAME boomsim-png)
set_target_properties(boomsim_video_module PROPERTIES OUTPUT_NAME boomsim-video)
# Whatever needs the render module may make a PNG or a video: all three are built.
add_dependencies(boomsim_render_module boomsim_png_module boomsim_video_module)
foreach(module boomsim_render_module boomsim_png_module boomsim_video_module)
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
