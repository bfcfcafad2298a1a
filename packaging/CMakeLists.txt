# Everything `cmake --install` puts beside the programs and libraries, by component: the
# rover's unit, system user, udev rule and configuration; the ground's desktop files; the
# docs. cmake/RosaPackaging.cmake makes the Debian packages of the components.

# Configuration files go to /etc when the prefix is /usr (GNUInstallDirs' rule), else to
# <prefix>/etc; kept relative when under the prefix, so `cmake --install --prefix` and
# DESTDIR both move them.
set(ROSA_FULL_CONFDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/rosa)
if(CMAKE_INSTALL_FULL_SYSCONFDIR STREQUAL "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}")
  set(sysconf_destination ${CMAKE_INSTALL_SYSCONFDIR})
else()
  set(sysconf_destination ${CMAKE_INSTALL_FULL_SYSCONFDIR})
endif()
set(ROSA_SYSTEMD_UNITDIR lib/systemd/system CACHE STRING
    "Where the systemd unit goes, relative to the prefix")
set(ROSA_SYSUSERSDIR lib/sysusers.d CACHE STRING
    "Where the sysusers.d file (the rosa user) goes, relative to the prefix")
set(ROSA_FULL_SYSUSERSDIR ${CMAKE_INSTALL_PREFIX}/${ROSA_SYSUSERSDIR})
set(ROSA_FULL_UDEVRULESDIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/udev/rules.d)

# The rover: rosad's unit with this build's paths, its user, the udev rule, the config.
configure_file(rosad.service.in rosad.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rosad.service DESTINATION ${ROSA_SYSTEMD_UNITDIR}
        COMPONENT rover)
install(FILES rosa.sysusers DESTINATION ${ROSA_SYSUSERSDIR} RENAME rosa.conf COMPONENT rover)
install(FILES 99-rosa-marker.rules DESTINATION ${sysconf_destination}/udev/rules.d
        COMPONENT rover)
install(FILES rosad.json DESTINATION ${sysconf_destination}/rosa COMPONENT rover)
# The rosa-rover package's maintainer scripts and conffiles (cmake/RosaPackaging.cmake).
foreach(script postinst prerm postrm conffiles)
  configure_file(debian/rover-${script}.in debian/rover/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
                                  GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()

# The ground: one desktop file per window.
if(ROSA_BUILD_GUI)
  install(FILES ptu-control.desktop marker-control.desktop ground-station.desktop
                rosa-vision.desktop led-tracker.desktop
          DESTINATION ${CMAKE_INSTALL_DATADIR}/applications COMPONENT ground)
endif()

# The docs, in share/doc/rosa: the rover's pages with rosad, the hub's with rosa-hub,
# every other page (operator guides, protocols, formats) with the ground programs.
set(docs ${PROJECT_SOURCE_DIR}/docs)
set(rover_docs rosad.md safety.md mobility.md can-frames.md marker-protocol.md
               camera-protocol.md site-frame.md transport.md)
set(hub_docs hub-protocol.md)
list(TRANSFORM rover_docs PREPEND ${docs}/)
list(TRANSFORM hub_docs PREPEND ${docs}/)
file(GLOB ground_docs CONFIGURE_DEPENDS ${docs}/*.md)
list(REMOVE_ITEM ground_docs ${rover_docs} ${hub_docs})
install(FILES ${rover_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT rover)
install(FILES ${hub_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT hub)
install(FILES ${ground_docs} ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}
        COMPONENT ground)
install(DIRECTORY ${docs}/operator ${docs}/images DESTINATION ${CMAKE_INSTALL_DOCDIR}
        COMPONENT ground)
