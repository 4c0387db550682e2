# packaging/: the Debian package of boomsim and its daemon (issue 31), made by CPack's DEB
# generator from the tree CMake built:
#   cmake --workflow --preset package   ->   build/package/boomsim_<version>_amd64.deb
#   cpack --config BUILD/CPackConfig.cmake -B DIR   (any built tree: what tests/integration/
#                                                    package_test.cc does with the release tree)
# CPack rather than dpkg-buildpackage and a debian/ folder: the package is the install() rules
# the project already has, packed from an existing build in seconds (a debian/ folder would
# rebuild everything from source, a quarter of an hour here, and want a top-level folder of its
# own); the version is project(VERSION)'s. What debhelper would have added is written here:
# the maintainer scripts (postinst, prerm, postrm, with dh_installsystemd's snippets), the
# conffiles list, copyright, the Debian changelog and the man pages (help2man), gzipped the way
# Debian wants. README.md here says what the package holds and does, and lintian's verdict.

# What only the package installs: the unit, the config, the man pages, copyright, changelog and
# the documentation (README.md, docs/*.md).
# Component `deb`, left out of a plain `cmake --install` (EXCLUDE_FROM_ALL): its absolute
# destinations (/etc, /lib/systemd) would otherwise be written on the machine itself by
# `cmake --install build/release --prefix /opt/boomsim`.
set(BOOMSIM_DEB_DOCS ${CMAKE_CURRENT_BINARY_DIR}/deb-docs)
set(BOOMSIM_PACKAGE_MAINTAINER
    "boomsim maintainers <maintainers@users.noreply.boomsim.example>"
    CACHE STRING "The Maintainer field of the Debian package (and its changelog's signer)")
install(FILES ${PROJECT_SOURCE_DIR}/server/daemon/boomsimd.service
        DESTINATION /lib/systemd/system COMPONENT deb EXCLUDE_FROM_ALL)
install(FILES boomsimd.toml DESTINATION /etc/boomsim COMPONENT deb EXCLUDE_FROM_ALL)
# The man pages and the changelog are made when the package is (boomsim and boomsimd are
# built by then, and need not be rebuilt for them), by packaging/deb_docs.cmake.
install(CODE "execute_process(COMMAND \"${CMAKE_COMMAND}\"
    \"-DBOOMSIM=$<TARGET_FILE:boomsim>\" \"-DBOOMSIMD=$<TARGET_FILE:boomsimd>\"
    \"-DSOURCE_DIR=${PROJECT_SOURCE_DIR}\" \"-DOUT=${BOOMSIM_DEB_DOCS}\"
    \"-DVERSION=${PROJECT_VERSION}\" \"-DMAINTAINER=${BOOMSIM_PACKAGE_MAINTAINER}\"
    -P \"${CMAKE_CURRENT_SOURCE_DIR}/deb_docs.cmake\" COMMAND_ERROR_IS_FATAL ANY)"
        COMPONENT deb EXCLUDE_FROM_ALL)
install(FILES ${BOOMSIM_DEB_DOCS}/boomsim.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
        COMPONENT deb EXCLUDE_FROM_ALL)
install(FILES ${BOOMSIM_DEB_DOCS}/boomsimd.8.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man8
        COMPONENT deb EXCLUDE_FROM_ALL)
install(FILES copyright ${BOOMSIM_DEB_DOCS}/changelog.gz ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT deb EXCLUDE_FROM_ALL)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
        COMPONENT deb EXCLUDE_FROM_ALL FILES_MATCHING PATTERN "*.md")

set(CPACK_GENERATOR DEB)
# The project's own install rules (component Unspecified: binaries, module, assets) and `deb`.
set(CPACK_INSTALL_CMAKE_PROJECTS
    "${PROJECT_BINARY_DIR};${PROJECT_NAME};Unspecified;/"
    "${PROJECT_BINARY_DIR};${PROJECT_NAME};deb;/")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # boomsim_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${BOOMSIM_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "simulator, renderer and job spool for folding-boom aerial platforms")
set(CPACK_PACKAGE_DESCRIPTION
    "boomsim simulates the flexible two-boom model of a folding-boom aerial
platform vehicle under a backstepping controller (or baseline controllers)
from a TOML job file, and writes the sampled trajectory, publication-quality
figures, an H.264 video rendered off-screen (no GPU, no X server) and a
self-contained HTML report.

boomsimd, run by the boomsimd systemd unit as the boomsim user, runs the
jobs that the members of the boomsim group submit into the spool
/var/spool/boomsim.")
# Depends: the runtime libraries of the binaries and the render module as dpkg-shlibdeps finds
# them, and adduser, which the maintainer scripts call.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS adduser)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/conffiles ${CMAKE_CURRENT_SOURCE_DIR}/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/prerm ${CMAKE_CURRENT_SOURCE_DIR}/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
