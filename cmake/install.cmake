# Installing uavform (`cmake --install`, GNUInstallDirs) and packaging it
# for Debian (CPack, scripts/package.sh). Only the uavform binary and its
# data are installed: no test, benchmark or the mesh generator.
#
#   bin/uavform
#   share/uavform/{scenes,studies,assets}     found by io/data_files.hpp
#   share/doc/uavform/{README.md,docs/}
#   share/man/man1/uavform.1.gz              from `uavform --help` (help2man)
#   share/bash-completion/completions/uavform
include(GNUInstallDirs)
# Folders readable by everyone, whatever the umask of the one installing.
set(CMAKE_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ
                                                WORLD_EXECUTE)

# The build tree's own share/uavform: links to the source tree's data, so the
# binary of a build finds its studies as an installed one does.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/uavform)
foreach(d scenes studies assets)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${d} ${CMAKE_BINARY_DIR}/share/uavform/${d} SYMBOLIC)
endforeach()

install(TARGETS uavform RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes studies DESTINATION ${CMAKE_INSTALL_DATADIR}/uavform FILES_MATCHING PATTERN "*.toml")
install(FILES assets/cessna172_0p35.glb assets/cessna172_0p35_lod1.glb assets/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/uavform/assets)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES app/completion/uavform.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME uavform)

# The man page, from the binary's own --help and --version.
find_program(HELP2MAN help2man REQUIRED)
find_program(GZIP gzip REQUIRED)
set(UAVFORM_MAN ${CMAKE_BINARY_DIR}/man/uavform.1)
add_custom_command(
  OUTPUT ${UAVFORM_MAN}.gz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
  COMMAND ${CMAKE_COMMAND} -DUAVFORM=$<TARGET_FILE:uavform> -DOUT=${CMAKE_BINARY_DIR}/man/commands.h2m
          -P ${CMAKE_SOURCE_DIR}/cmake/man_commands.cmake
  COMMAND ${HELP2MAN} --no-info --section=1
          "--name=formation reconfiguration of fixed-wing UAVs: simulate, render, study"
          --include=${CMAKE_BINARY_DIR}/man/commands.h2m --include=${CMAKE_SOURCE_DIR}/app/man_extra.h2m
          --output=${UAVFORM_MAN} $<TARGET_FILE:uavform>
  COMMAND ${GZIP} -9 -n -f ${UAVFORM_MAN}
  DEPENDS uavform ${CMAKE_SOURCE_DIR}/app/man_extra.h2m ${CMAKE_SOURCE_DIR}/cmake/man_commands.cmake
  COMMENT "Writing the man page uavform.1 (help2man)"
  VERBATIM)
add_custom_target(uavform_man ALL DEPENDS ${UAVFORM_MAN}.gz)
install(FILES ${UAVFORM_MAN}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# CMake gives the default folder permissions above only to the folders it
# installs, not to the parents it creates on the way (bin/, share/, ...):
# under umask 077 those would be private. Open every folder of ours, and,
# in a staging folder (DESTDIR: CPack), the prefix itself (./usr/ of the
# package); an install into an existing prefix leaves the prefix as it is.
set(UAVFORM_INSTALLED_DIRS ${CMAKE_INSTALL_BINDIR} ${CMAKE_INSTALL_DATAROOTDIR} ${CMAKE_INSTALL_DATADIR}/uavform
    ${CMAKE_INSTALL_DATADIR}/uavform/assets ${CMAKE_INSTALL_DOCDIR}/.. ${CMAKE_INSTALL_DOCDIR} ${CMAKE_INSTALL_MANDIR}
    ${CMAKE_INSTALL_MANDIR}/man1 ${CMAKE_INSTALL_DATADIR}/bash-completion ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(CODE "
  set(dirs ${UAVFORM_INSTALLED_DIRS})
  if(NOT \"\$ENV{DESTDIR}\" STREQUAL \"\")
    list(APPEND dirs .)
  endif()
  foreach(d \${dirs})
    if(IS_ABSOLUTE \"\${d}\")
      set(p \"\$ENV{DESTDIR}\${d}\")
    else()
      set(p \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/\${d}\")
    endif()
    if(IS_DIRECTORY \"\${p}\")
      file(CHMOD \"\${p}\" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
    endif()
  endforeach()")

# The Debian package: uavform_<version>_amd64.deb. Depends are what the
# binary links (dpkg-shlibdeps), the font it draws with and PLplot's cairo
# driver, which PLplot loads at run time for the figures; the GL backends
# it loads at run time and ffmpeg are recommended: without them only
# rendering or video stops, with one line saying what is missing.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME uavform)
set(CPACK_PACKAGE_VERSION ${UAVFORM_VERSION})
set(CPACK_PACKAGE_CONTACT "uavform developers <uavform@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "formation reconfiguration of fixed-wing UAVs: simulate, render, study")
string(CONCAT CPACK_DEBIAN_PACKAGE_DESCRIPTION
       "Simulates leader-follower formation reconfiguration of fixed-wing UAVs under the\n"
       "multiplayer Stackelberg-Nash game of Zhu & Wu (Drones 2025, 9(6), 439), renders\n"
       "it headlessly (OSMesa or EGL) into PNG frames, videos and figures, and runs\n"
       "studies of many variants on one machine or a Slurm cluster.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fonts-dejavu-core, plplot-driver-cairo")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libosmesa6, libegl1, libegl-mesa0, ffmpeg")
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/package)
include(CPack)
