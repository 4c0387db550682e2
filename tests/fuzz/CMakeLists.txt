# libFuzzer targets, one per parser; ctest runs each for a bounded time from its seed corpus.
set(BOOMSIM_FUZZ_SECONDS 30 CACHE STRING "How long ctest runs each fuzz target")

# boomsim_fuzz(NAME SEED_FOLDER... [DICT FILE] LINK ROOMS...): the target NAME from NAME.cc and its ctest
# fuzz.NAME, which runs from a corpus in the build tree and the seed folders.
function(boomsim_fuzz name)
  cmake_parse_arguments(FUZZ "" "DICT" "LINK" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_link_libraries(${name}_fuzz PRIVATE ${FUZZ_LINK})
  target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  file(MAKE_DIRECTORY ${corpus})
  set(dict "")
  if(FUZZ_DICT)
    set(dict -dict=${FUZZ_DICT})
  endif()
  add_test(NAME fuzz.${name}
    COMMAND ${name}_fuzz -max_total_time=${BOOMSIM_FUZZ_SECONDS} -rss_limit_mb=2048
            -max_len=4096 -timeout=10 ${dict} ${corpus} ${FUZZ_UNPARSED_ARGUMENTS})
  set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 300)
endfunction()

boomsim_fuzz(job_parser ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${PROJECT_SOURCE_DIR}/assets/jobs
             DICT ${CMAKE_CURRENT_SOURCE_DIR}/job.dict LINK boomsim_job)
boomsim_fuzz(config_parser ${CMAKE_CURRENT_SOURCE_DIR}/config_seeds LINK boomsim_daemon boomsim_outputs)
boomsim_fuzz(study_parser ${CMAKE_CURRENT_SOURCE_DIR}/study_seeds
             DICT ${CMAKE_CURRENT_SOURCE_DIR}/job.dict LINK boomsim_study)
