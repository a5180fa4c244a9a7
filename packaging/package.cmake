# The Debian package (`cpack -G DEB` in the build folder: ambd_<version>_amd64.deb there) and the
# install rules it is made of, laid out as Debian policy wants:
#   /usr/bin/ambd
#   /etc/ambd/                  the daemon's config and the files it names (conffiles: an edit
#                               survives upgrades); relative paths in a config resolve against
#                               its own folder, so /etc/ambd holds the same tree as config/
#   /usr/share/ambd/            every shipped config: plants, controllers, scenarios, supervisor
#                               files, operator scripts (read-only reference data)
#   /usr/share/ambd/ui/         the dashboard's built assets (web/ui)
#   /usr/share/doc/ambd/        docs/, copyright, changelog.gz
#   /lib/systemd/system/ambd.service, /usr/lib/sysusers.d/ambd.conf
# `cmake --install build/ci --prefix /usr` (with DESTDIR for a staging root) installs the same
# tree; /etc/ambd and /lib/systemd/system are absolute, so they ignore the prefix.
include(GNUInstallDirs)

set(AMBD_CONF_DIR /etc/ambd)
set(AMBD_UNIT_DIR /lib/systemd/system)

install(TARGETS ambd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The daemon's default config and what it names, by path relative to config/ (a file missing
# here makes tests/package/check_deb.sh's `ambd check-config /etc/ambd/ambd.json` fail).
set(AMBD_CONFFILES
    ambd.json
    plants/paper_a.json
    controllers/pid_paper_a.json
    supervisor/supervisor.json
    supervisor/theta_schedule_paper_a_notch.json)
set(conffiles_text "")
foreach(f IN LISTS AMBD_CONFFILES)
  get_filename_component(sub ${f} DIRECTORY)
  install(FILES config/${f} DESTINATION ${AMBD_CONF_DIR}/${sub})
  string(APPEND conffiles_text "${AMBD_CONF_DIR}/${f}\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/packaging/conffiles "${conffiles_text}")

# ambd.json is in /etc/ambd; every other shipped config (ambd_compound.json, scenarios, ...).
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ambd
        FILES_MATCHING PATTERN "*.json" PATTERN "ambd.json" EXCLUDE)

# The dashboard's built assets (cmake/web_ui.cmake), web.ui_dir's default for /usr/bin/ambd.
install(DIRECTORY ${AMBD_UI_DIST}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ambd/ui)

install(FILES config/ambd.service DESTINATION ${AMBD_UNIT_DIR})
# lib/, not CMAKE_INSTALL_LIBDIR: sysusers.d has no multiarch folder.
install(FILES config/ambd-sysusers.conf DESTINATION lib/sysusers.d RENAME ambd.conf)

install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES packaging/debian/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Debian's changelog, compressed as policy wants (gzip -9n: no name, no timestamp, so the
# package builds byte for byte the same). Its newest entry must be this version.
file(STRINGS packaging/debian/changelog changelog_head LIMIT_COUNT 1)
if(NOT changelog_head MATCHES "^ambd \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "packaging/debian/changelog: the newest entry is \"${changelog_head}\", "
                      "not version ${PROJECT_VERSION} (project() in CMakeLists.txt)")
endif()
find_program(GZIP_EXECUTABLE gzip REQUIRED)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS packaging/debian/changelog)
set(changelog_gz ${CMAKE_CURRENT_BINARY_DIR}/packaging/changelog.gz)
execute_process(COMMAND ${GZIP_EXECUTABLE} -9n -c ${CMAKE_CURRENT_SOURCE_DIR}/packaging/debian/changelog
                OUTPUT_FILE ${changelog_gz} COMMAND_ERROR_IS_FATAL ANY)
install(FILES ${changelog_gz} DESTINATION ${CMAKE_INSTALL_DOCDIR})

# CPack: only the DEB generator is set up. `cpack` packs what is built and does not build it
# first (that would build every test too): `cmake --build --preset ci --target ambd` before.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ambd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES TRUE)
set(AMBD_PACKAGE_MAINTAINER
    "Ambd maintainers <maintainers@users.noreply.ambd.example>"
    CACHE STRING "The Maintainer field of the Debian package")
set(CPACK_PACKAGE_CONTACT "${AMBD_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # ambd_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "supervisory controller daemon for active magnetic bearing rigs")
# The extended description (CPack indents it and turns the empty line into " .").
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "ambd levitates the rotor of an active magnetic bearing rig, suppresses its
harmonic vibration, decouples its radial channels and supervises all of it
through a state machine, on a real-time control thread. It runs a built-in
plant model (ambd run, ambd simulate) so that it works without a rig.

The package ships the daemon, its systemd unit (not enabled), the default
config in /etc/ambd and the shipped scenarios and configs in /usr/share/ambd.")
# Depends from the binary's shared libraries (dpkg-shlibdeps), plus what the maintainer scripts
# call: systemd-sysusers (package systemd).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_BINARY_DIR}/packaging/conffiles
    ${CMAKE_CURRENT_SOURCE_DIR}/packaging/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/packaging/debian/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/packaging/debian/postrm)
# Maintainer scripts 0755, conffiles 0644, whatever the checkout's modes.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
