# libsystemd (Debian libsystemd-dev) for sd_notify(3): rt's ServiceNotifier
# tells the service manager READY/WATCHDOG/STATUS/STOPPING.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# Where the unit goes: systemd.pc's systemdsystemunitdir (/lib/systemd/system on
# Debian 12) when systemd's own pkg-config file is there, else lib/systemd/system.
# Used by cmake/Install.cmake only for an install into the system prefix (/usr);
# any other prefix gets <prefix>/lib/systemd/system so `--prefix /tmp/x` stays inside /tmp/x.
pkg_get_variable(CARENAV_PKG_SYSTEMD_UNITDIR systemd systemdsystemunitdir)
if(CARENAV_PKG_SYSTEMD_UNITDIR)
  set(CARENAV_SYSTEMD_UNITDIR "${CARENAV_PKG_SYSTEMD_UNITDIR}" CACHE STRING "systemd system unit directory for a /usr install")
else()
  set(CARENAV_SYSTEMD_UNITDIR "/lib/systemd/system" CACHE STRING "systemd system unit directory for a /usr install")
endif()
