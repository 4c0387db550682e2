# Run when the Debian package is made (its install step; see CMakeLists.txt here): into OUT,
# boomsim(1) and boomsimd(8) made by help2man from the built binaries' --help and the texts
# beside this file, and the Debian changelog, each gzipped as Debian wants (-9, no name, no
# time stamp). Dated by the source's last commit (SOURCE_DATE_EPOCH), so that two packages of
# one commit hold the same pages.
# -D inputs: BOOMSIM, BOOMSIMD (the binaries), SOURCE_DIR, OUT, VERSION, MAINTAINER.
find_program(HELP2MAN help2man)
find_program(GZIP gzip REQUIRED)
find_program(AWK awk REQUIRED)
if(NOT HELP2MAN)
  message(FATAL_ERROR "the Debian package's man pages are made by help2man: "
                      "apt-get install help2man")
endif()
file(MAKE_DIRECTORY ${OUT}/bin)

execute_process(COMMAND git -C ${SOURCE_DIR} log -1 --format=%ct%n%cD%n%h
                OUTPUT_VARIABLE last OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE git_failed)
if(git_failed OR NOT last)
  string(TIMESTAMP epoch "%s" UTC)
  string(TIMESTAMP date "%a, %d %b %Y %H:%M:%S +0000" UTC)
  set(commit "unknown")
else()
  string(REPLACE "\n" ";" last "${last}")
  list(GET last 0 epoch)
  list(GET last 1 date)
  list(GET last 2 commit)
endif()

function(gzip_to file)
  execute_process(COMMAND ${GZIP} -9n --stdout ${file} OUTPUT_FILE ${file}.gz
                  COMMAND_ERROR_IS_FATAL ANY)
  file(REMOVE ${file})
endfunction()

# What help2man reads: a stand-in for BINARY that prints its --help put in help2man's
# conventions by help2man.awk, and its --version.
function(stand_in name binary version)
  execute_process(COMMAND ${binary} --help COMMAND ${AWK} -f ${CMAKE_CURRENT_LIST_DIR}/help2man.awk
                  OUTPUT_FILE ${OUT}/bin/${name}.help COMMAND_ERROR_IS_FATAL ANY)
  file(WRITE ${OUT}/bin/${name}.version "${version}\n")
  file(WRITE ${OUT}/bin/${name} "#!/bin/sh\n[ \"$1\" = --version ] && exec cat \"$0.version\"\n"
                                "exec cat \"$0.help\"\n")
  file(CHMOD ${OUT}/bin/${name} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
endfunction()

# man_page NAME SECTION BINARY WHAT VERSION: the page, gzipped.
function(man_page name section binary what version)
  stand_in(${name} ${binary} "${version}")
  execute_process(
    COMMAND ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=${epoch} LC_ALL=C.UTF-8
            ${HELP2MAN} --no-info --section=${section} --name=${what}
            --include=${CMAKE_CURRENT_LIST_DIR}/${name}.h2m --output=${OUT}/${name}.${section}
            ${OUT}/bin/${name}
    COMMAND_ERROR_IS_FATAL ANY)
  gzip_to(${OUT}/${name}.${section})
endfunction()
execute_process(COMMAND ${BOOMSIM} --version OUTPUT_VARIABLE boomsim_version
                OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
man_page(boomsim 1 ${BOOMSIM} "simulate, render and report on folding-boom aerial platforms"
         "${boomsim_version}")
man_page(boomsimd 8 ${BOOMSIMD} "run the jobs queued in a boomsim spool" "boomsimd ${VERSION}")

file(WRITE ${OUT}/changelog "boomsim (${VERSION}) unstable; urgency=medium

  * Packaged by CPack (packaging/ in the boomsim sources) from commit
    ${commit}; the project's history is its git log.

 -- ${MAINTAINER}  ${date}
")
gzip_to(${OUT}/changelog)
