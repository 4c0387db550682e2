# libFuzzer targets, one per parser; ctest runs each for a bounded time from the seed corpus.
set(BOOMSIM_FUZZ_SECONDS 30 CACHE STRING "How long ctest runs each fuzz target")

add_executable(job_parser_fuzz job_parser_fuzz.cc)
target_link_libraries(job_parser_fuzz PRIVATE boomsim_server)
target_link_options(job_parser_fuzz PRIVATE -fsanitize=fuzzer)

set(corpus ${CMAKE_CURRENT_BINARY_DIR}/job_parser_corpus)
file(MAKE_DIRECTORY ${corpus})
add_test(NAME fuzz.job_parser
  COMMAND job_parser_fuzz -max_total_time=${BOOMSIM_FUZZ_SECONDS} -rss_limit_mb=2048
          -max_len=4096 -timeout=10 -dict=${CMAKE_CURRENT_SOURCE_DIR}/job.dict
          ${corpus} ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${PROJECT_SOURCE_DIR}/assets/jobs)
set_tests_properties(fuzz.job_parser PROPERTIES TIMEOUT 300)

add_executable(config_parser_fuzz config_parser_fuzz.cc)
target_link_libraries(config_parser_fuzz PRIVATE boomsim_server)
target_link_options(config_parser_fuzz PRIVATE -fsanitize=fuzzer)
set(config_corpus ${CMAKE_CURRENT_BINARY_DIR}/config_parser_corpus)
file(MAKE_DIRECTORY ${config_corpus})
add_test(NAME fuzz.config_parser
  COMMAND config_parser_fuzz -max_total_time=${BOOMSIM_FUZZ_SECONDS} -rss_limit_mb=2048
          -max_len=4096 -timeout=10 ${config_corpus} ${CMAKE_CURRENT_SOURCE_DIR}/config_seeds)
set_tests_properties(fuzz.config_parser PROPERTIES TIMEOUT 300)
