# ctest service_install: `cmake --install` into a temporary prefix, then the
# files the layout in cmake/Install.cmake promises, and the installed binary
# run on the installed configurations (relative and absolute map paths resolve).
# -DBUILD_DIR=... -DPREFIX=... -DSOURCE_DIR=...
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}):\n${out}\n${err}")
endif()

set(failures "")
foreach(f bin/carenav share/carenav/sim.yaml share/carenav/maps/ward.yaml share/carenav/maps/ward.pgm
          etc/carenav/carenav.yaml lib/systemd/system/carenav.service
          lib/systemd/system/carenav-canbus.service lib/systemd/system/carenav-drive-emulator.service)
  if(NOT EXISTS "${PREFIX}/${f}")
    string(APPEND failures "missing ${PREFIX}/${f}\n")
  endif()
endforeach()
foreach(f "${PREFIX}/share/carenav/carenav.service" "${PREFIX}/usr" "${PREFIX}/share/carenav/config")
  if(EXISTS "${f}")
    string(APPEND failures "unexpected ${f}\n")
  endif()
endforeach()

# The default configuration names the installed map by its absolute path; the
# unit names this prefix's binary and configuration.
# string(FIND), not MATCHES: the prefix is a path, not a regular expression.
file(READ "${PREFIX}/etc/carenav/carenav.yaml" etc_yaml)
string(FIND "${etc_yaml}" "\nmap: ${PREFIX}/share/carenav/maps/ward.yaml\n" at)
if(at LESS 0)
  string(APPEND failures "etc/carenav/carenav.yaml: map not made absolute:\n${etc_yaml}\n")
endif()
file(READ "${PREFIX}/lib/systemd/system/carenav.service" unit)
string(FIND "${unit}" "\nExecStart=${PREFIX}/bin/carenav --config ${PREFIX}/etc/carenav/carenav.yaml --realtime" at)
if(at LESS 0)
  string(APPEND failures "installed unit: ExecStart not rewritten for the prefix\n")
endif()

# Both configurations load (a configuration error is exit 2 with "configuration
# error"); 1 simulated second, deterministic, ends as a timeout (exit 1).
foreach(cfg "${PREFIX}/etc/carenav/carenav.yaml" "${PREFIX}/share/carenav/sim.yaml")
  execute_process(COMMAND "${PREFIX}/bin/carenav" --config "${cfg}" --duration 1 --quiet
                  WORKING_DIRECTORY "${PREFIX}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  TIMEOUT 120)
  if(NOT out MATCHES "carenav: timeout \\(fast")
    string(APPEND failures "installed carenav on ${cfg} did not run (exit ${rc}):\n${out}${err}\n")
  endif()
endforeach()

# The installed units, whose ExecStart binaries exist now, verify too.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
  foreach(name carenav carenav-canbus carenav-drive-emulator)
    if(NOT EXISTS "${PREFIX}/bin/${name}")
      message(STATUS "${name} not built: ${name}.service not verified")
      continue()
    endif()
    execute_process(COMMAND "${SYSTEMD_ANALYZE}" verify --man=no "${PREFIX}/lib/systemd/system/${name}.service"
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    if(NOT rc EQUAL 0 OR "${out}${err}" MATCHES "carenav")
      string(APPEND failures "systemd-analyze verify on the installed ${name}.service:\n${out}${err}\n")
    endif()
  endforeach()
else()
  message(STATUS "systemd-analyze not installed: installed unit not verified")
endif()

file(REMOVE_RECURSE "${PREFIX}")
if(failures)
  message(FATAL_ERROR "${failures}")
endif()
message(STATUS "install layout OK")
