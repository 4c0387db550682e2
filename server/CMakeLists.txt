# server/: everything a user touches, one library per room, each linked exactly as ARCHITECTURE.md's
# room table allows (tests/structure/check_structure.py checks the #include lines against it):
#   base/     files (read, atomic write), number and command-line parsing, text escaping,
#             exit-code values, the name rule
#   job/      the job language: parsing, validation with positions, the resolved job
#   outputs/  trajectory CSV, metrics, checks, report, manifest
#   run/      the pipeline of one run; its progress protocol (a library of its own)
#   study/    studies: variants of a job, run in-process or on Slurm, their report
#   spool/    the spool protocol
#   daemon/   boomsimd
#   cli/      the `boomsim` commands: argument handling, printing, exit codes; nothing links it
# None links a drawing library: what draws goes through the render module (render/module.h).
foreach(room base job outputs run study spool daemon cli)
  add_subdirectory(${room})
endforeach()

add_executable(boomsim cli/main.cc)
target_link_libraries(boomsim PRIVATE boomsim_cli)
add_executable(boomsimd daemon/boomsimd.cc)
target_link_libraries(boomsimd PRIVATE boomsim_daemon)
set_target_properties(boomsim boomsimd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# boomsim draws through the module: building boomsim builds it.
add_dependencies(boomsim boomsim_render_module)
install(TARGETS boomsim boomsimd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `cmake --build --preset paper-figures` (or the workflow of that name): the embedded paper job's
# six figures, regenerated into build/paper/ (what CI uploads).
add_custom_target(paper-figures
  COMMAND boomsim run --out ${PROJECT_SOURCE_DIR}/build/paper --only figures,report
  DEPENDS boomsim
  COMMENT "Drawing the paper's Figs. 1-6 into build/paper/"
  VERBATIM)
