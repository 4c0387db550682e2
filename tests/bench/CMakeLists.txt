# Benchmarks: programs that print figures; never run as tests.
add_executable(simulate_bench simulate_bench.cc)
target_link_libraries(simulate_bench PRIVATE boomsim_sim)

add_executable(figures_bench figures_bench.cc)
target_link_libraries(figures_bench PRIVATE boomsim_render)

add_executable(video_bench video_bench.cc)
target_link_libraries(video_bench PRIVATE boomsim_render)
