# A Debian package of the controller: `cpack -G DEB` in a configured build
# (after building everything that installs) writes carenav_<version>_<arch>.deb.
# The package installs into /usr, /etc/carenav and /lib/systemd/system
# (cmake/Install.cmake), creates the carenav system user and enables the unit.
set(CPACK_PACKAGE_NAME carenav)
set(CPACK_PACKAGE_VENDOR "carenav project")
set(CPACK_PACKAGE_CONTACT "carenav maintainers <carenav@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "navigation controller for an assistive robot")
set(CPACK_PACKAGE_DESCRIPTION "carenav drives a mobile assistive robot among people: laser, depth and IR \
cameras in, wheel commands over CAN out. It runs at boot as carenav.service (systemd, Type=notify).")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
# Absolute destinations (/etc/carenav, /lib/systemd/system) go through DESTDIR;
# with DESTDIR, CPack installs with CMAKE_INSTALL_PREFIX=CPACK_INSTALL_PREFIX,
# so both say /usr whatever the build's own CMAKE_INSTALL_PREFIX is.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Library dependencies from dpkg-shlibdeps; adduser for the system user in
# postinst, init-system-helpers for deb-systemd-helper/deb-systemd-invoke.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, init-system-helpers (>= 1.52)")

# Maintainer scripts in the shape dh_installsystemd/dh_installdeb generate;
# conffiles keeps the operator's /etc/carenav/carenav.yaml over upgrades.
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/cmake/debian/postinst
    ${PROJECT_SOURCE_DIR}/cmake/debian/prerm
    ${PROJECT_SOURCE_DIR}/cmake/debian/postrm
    ${PROJECT_SOURCE_DIR}/cmake/debian/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)
