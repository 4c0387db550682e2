# boomsim_render: trajectories into pictures (figures now; the 3D video later). No job files.
add_library(boomsim_render
  plot.cc
  png.cc
  figures.cc
)
target_include_directories(boomsim_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(boomsim_render
  PUBLIC boomsim_sim tl::expected
  PRIVATE ${MATHGL_LIBRARY} ${OPENCV_LIBRARIES})
target_include_directories(boomsim_render SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
