# Installation (`cmake --install build [--prefix P]`): the programs, the shipped
# profiles, the systemd unit with its sysusers file, the udev rules, the daemon docs.
set(COVERIT_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING "Where the systemd unit goes (relative: under the prefix)")
set(COVERIT_SYSUSERS_DIR "lib/sysusers.d" CACHE STRING "Where the systemd-sysusers file goes (relative: under the prefix)")
set(COVERIT_UDEV_RULES_DIR "lib/udev/rules.d" CACHE STRING "Where the udev rules go (relative: under the prefix)")

set(COVERIT_INSTALL_FULL_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}")
set(COVERIT_INSTALL_FULL_DOCDIR "${CMAKE_INSTALL_FULL_DOCDIR}")
set(COVERIT_INSTALL_FULL_PROFILES "${COVERIT_INSTALLED_PROFILES}")
configure_file(systemd/coveritd.service.in ${CMAKE_CURRENT_BINARY_DIR}/coveritd.service @ONLY)

install(TARGETS coverit coveritd coverit-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/firmware_profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/coverit/firmware_profiles)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/coveritd.service DESTINATION ${COVERIT_SYSTEMD_UNIT_DIR})
install(FILES systemd/coverit.sysusers.conf DESTINATION ${COVERIT_SYSUSERS_DIR} RENAME coverit.conf)
install(FILES udev/70-coverit.rules DESTINATION ${COVERIT_UDEV_RULES_DIR})
install(FILES systemd/coveritd.json ${PROJECT_SOURCE_DIR}/docs/daemon.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
