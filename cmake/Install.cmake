# Installation of everything that is not an executable (the targets install
# themselves into bin): shipped configurations, maps, the default configuration
# and the systemd unit.
#
# Layout (prefix P, normally /usr):
#   P/bin/carenav ...                     executables (install(TARGETS) in each module)
#   P/share/carenav/*.yaml                the shipped configurations (config/*.yaml)
#   P/share/carenav/maps/                 the maps (config/maps/)
#   /etc/carenav/carenav.yaml             the default configuration (P/etc/... unless P is /usr)
#   /lib/systemd/system/carenav*.service  the units (P/lib/systemd/system unless P is /usr):
#                                         carenav, and the bench units carenav-canbus and
#                                         carenav-drive-emulator (installed, not enabled)
#
# share/carenav mirrors config/: config_loader resolves relative paths in a
# YAML file (map:, people.replay.file:) against the file's own folder, so
# sim.yaml's `map: maps/ward.yaml` keeps working after installation. The
# default /etc configuration lives elsewhere, so its relative paths are made
# absolute (into P/share/carenav) when it is installed.
#
# /etc and the unit folder are chosen at install time, not configure time, so
# `cmake --install build --prefix /tmp/x` stays inside /tmp/x and the .deb
# (CPack with DESTDIR, prefix /usr) gets /etc/carenav and /lib/systemd/system.
file(GLOB CARENAV_SHIPPED_CONFIGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/*.yaml)
install(FILES ${CARENAV_SHIPPED_CONFIGS} DESTINATION share/carenav)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/maps/ DESTINATION share/carenav/maps)

# The robot's default configuration is the ward simulation: it is the only
# complete configuration the project ships, and a simulation commands no
# motors, so a freshly installed package never moves a robot until the operator
# puts the robot's hardware configuration in /etc/carenav/carenav.yaml.
set(CARENAV_DEFAULT_CONFIG "${PROJECT_SOURCE_DIR}/config/sim.yaml" CACHE FILEPATH
    "configuration installed as /etc/carenav/carenav.yaml")

string(CONCAT CARENAV_INSTALL_CODE "
  set(_src \"${PROJECT_SOURCE_DIR}\")
  set(_stage \"${PROJECT_BINARY_DIR}/install-staging\")
  set(_default_config \"${CARENAV_DEFAULT_CONFIG}\")
  set(_system_unitdir \"${CARENAV_SYSTEMD_UNITDIR}\")
" [[
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(_etc "/etc/carenav")
    set(_unitdir "${_system_unitdir}")
  else()
    set(_etc "${CMAKE_INSTALL_PREFIX}/etc/carenav")
    set(_unitdir "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
  endif()
  set(_share "${CMAKE_INSTALL_PREFIX}/share/carenav")
  file(MAKE_DIRECTORY "${_stage}")

  # Default configuration: relative map:/file: values become absolute under share/carenav.
  file(READ "${_default_config}" _yaml)
  string(REGEX REPLACE "(\n[ ]*(map|file):[ ]+)([^/ \n#\"'][^ \n#]*)" "\\1${_share}/\\3" _yaml "\n${_yaml}")
  string(SUBSTRING "${_yaml}" 1 -1 _yaml)
  get_filename_component(_name "${_default_config}" NAME)
  file(WRITE "${_stage}/carenav.yaml"
       "# Installed from ${_name}; paths made absolute for this location.\n"
       "# Replace with the robot's hardware configuration (`carenav --config FILE` checks it).\n"
       "${_yaml}")
  file(INSTALL DESTINATION "${_etc}" TYPE FILE FILES "${_stage}/carenav.yaml")

  # The units (carenav, and the bench ones: virtual CAN bus, drive emulator),
  # with ExecStart and the configuration path for this prefix.
  foreach(_name carenav.service carenav-canbus.service carenav-drive-emulator.service)
    file(READ "${_src}/config/${_name}" _unit)
    string(REPLACE "=/usr/bin/carenav" "=${CMAKE_INSTALL_PREFIX}/bin/carenav" _unit "${_unit}")
    string(REPLACE "/etc/carenav/" "${_etc}/" _unit "${_unit}")
    file(WRITE "${_stage}/${_name}" "${_unit}")
    file(INSTALL DESTINATION "${_unitdir}" TYPE FILE FILES "${_stage}/${_name}")
  endforeach()
]])
install(CODE "${CARENAV_INSTALL_CODE}")
