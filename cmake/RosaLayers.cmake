# The layering rules of docs/architecture.md, checked when CMake configures: a link that
# breaks one stops the configure, naming the two targets, so the tree cannot drift
# from the map.

# Every target `target` links, directly or through others (public or private: a static
# library carries its private links to the program).
function(_rosa_link_closure target out)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue current)
    if(NOT TARGET ${current})
      continue()
    endif()
    get_target_property(real ${current} ALIASED_TARGET)
    if(real)
      set(current ${real})
    endif()
    if(current IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${current})
    get_target_property(type ${current} TYPE)
    set(links "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${current} LINK_LIBRARIES)
      if(direct)
        list(APPEND links ${direct})
      endif()
    endif()
    get_target_property(interface ${current} INTERFACE_LINK_LIBRARIES)
    if(interface)
      list(APPEND links ${interface})
    endif()
    foreach(link IN LISTS links)
      # $<LINK_ONLY:x> and $<BUILD_INTERFACE:x> name x; other generator expressions are not
      # targets of ours.
      string(REGEX REPLACE "^\\$<(LINK_ONLY|BUILD_INTERFACE):(.*)>$" "\\2" link "${link}")
      if(TARGET ${link})
        list(APPEND queue ${link})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# rosa_forbid_links(TARGETS a b ... FORBIDDEN x y ... [MATCHING regex] WHY "..."): none of
# TARGETS (those that exist in this configuration) may reach a FORBIDDEN target, or a
# target whose name matches MATCHING.
function(rosa_forbid_links)
  cmake_parse_arguments(ARG "" "MATCHING;WHY" "TARGETS;FORBIDDEN" ${ARGN})
  foreach(target IN LISTS ARG_TARGETS)
    if(NOT TARGET ${target})
      continue()
    endif()
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
      continue()  # a library left out of this configuration (ROSA_BUILD_QT=OFF)
    endif()
    _rosa_link_closure(${target} reached)
    foreach(r IN LISTS reached)
      set(bad FALSE)
      if(r IN_LIST ARG_FORBIDDEN)
        set(bad TRUE)
      elseif(ARG_MATCHING AND r MATCHES "${ARG_MATCHING}")
        set(bad TRUE)
      endif()
      if(bad AND NOT r STREQUAL target)
        message(FATAL_ERROR "rosa layering: ${target} links ${r}, which it must not: "
                            "${ARG_WHY} (docs/architecture.md, \"Layers\")")
      endif()
    endforeach()
  endforeach()
endfunction()

function(rosa_check_layers)
  # The ground side speaks to the rover only through the hub and the shared protocol
  # libraries: it never links the rover's daemon, modules, engine or CAN drive.
  set(ground rosa_mobility_client rosa_marker_client rosa_camera_client
             rosa_ground_station_control rosa_marker_control rosa_ptu_control
             rosa_rosa_vision_control rosa_tracking
             ground_station marker_control ptu_control rosa_vision)
  rosa_forbid_links(TARGETS ${ground}
    FORBIDDEN rosa_rosad rosa_rosad_marker rosa_rosad_mobility rosa_rosad_camera
              rosa_mobility
    WHY "a ground-side library or window reaches the rover only through the hub")
  # The rover's daemon and its modules: no Qt at all, and nothing of the ground side.
  rosa_forbid_links(TARGETS rosad rosa_rosad rosa_rosad_marker rosa_rosad_mobility
                            rosa_rosad_camera rosa-hub
    FORBIDDEN rosa_mobility_client rosa_marker_client rosa_camera_client rosa_tracking
              rosa_mission rosa_hub_qt
    MATCHING "^Qt5::"
    WHY "the rover and the lander's hub run without Qt and without the ground's code")
  # Libraries never link Qt Widgets: windows are thin views over them.
  get_property(libraries GLOBAL PROPERTY ROSA_LIBRARIES)
  rosa_forbid_links(TARGETS ${libraries}
    FORBIDDEN Qt5::Widgets Qt5::Gui
    WHY "libraries hold the logic and never link Qt Widgets")
endfunction()
