# Run at every build (cmake -P): the commit and whether tracked files differ from it, into
# OUTPUT from sim/version.cc.in; configure_file leaves OUTPUT untouched when nothing changed.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE BOOMSIM_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE commit_result ERROR_QUIET)
set(BOOMSIM_TREE_CLEAN true)
if(NOT commit_result EQUAL 0 OR NOT BOOMSIM_COMMIT)
  set(BOOMSIM_COMMIT unknown)
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE changes RESULT_VARIABLE status_result ERROR_QUIET)
  if(NOT status_result EQUAL 0 OR changes)
    set(BOOMSIM_TREE_CLEAN false)
  endif()
endif()
set(BOOMSIM_VERSION ${VERSION})
configure_file(${SOURCE_DIR}/sim/version.cc.in ${OUTPUT} @ONLY)
