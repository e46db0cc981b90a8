# `cmake --install`: a relocatable tree — the executables in bin/, the shipped data in
# share/riderless/ with the source tree's layout (riderless/process/data_dir.h finds it from the
# executable's own place, so the tree may be moved), the systemd units, the docs — and the
# CPack .deb for Debian 12 (`cpack --config build/CPackConfig.cmake`).

include(GNUInstallDirs)

set(RIDERLESS_DATA_DESTINATION ${CMAKE_INSTALL_DATADIR}/riderless)
install(FILES gains/schedules/paper-prototype.json gains/schedules/paper-gain-size.json
  gains/schedules/paper-prototype-robust.json gains/schedules/paper-prototype-box.json
  DESTINATION ${RIDERLESS_DATA_DESTINATION}/gains/schedules)
install(FILES model/data/benchmark.json DESTINATION ${RIDERLESS_DATA_DESTINATION}/model/data)
install(FILES plant/data/slap-gust.json plant/data/coast-2.1-1.6.csv
  DESTINATION ${RIDERLESS_DATA_DESTINATION}/plant/data)
install(FILES monitor/monitor-config.example.json DESTINATION ${RIDERLESS_DATA_DESTINATION}/monitor)
# The README is the door; its links lead into docs/, installed beside it.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES deploy/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME deploy.md)

# The units, one per service, instance = bicycle id, written at install time so that they
# name the prefix actually installed to (`cmake --install build --prefix P`). Under /usr (the
# package) they go to /lib/systemd/system, Debian 12's place, and read /etc/riderless;
# under another prefix, P/lib/systemd/system and P/etc/riderless.
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(unitdir /lib/systemd/system)
    set(RIDERLESS_SYSCONFDIR /etc)
  else()
    set(unitdir \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\")
    set(RIDERLESS_SYSCONFDIR \"\${CMAKE_INSTALL_PREFIX}/etc\")
  endif()
  set(RIDERLESS_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(RIDERLESS_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  foreach(service plant controller monitor)
    configure_file(\"${CMAKE_SOURCE_DIR}/deploy/systemd/riderless-\${service}@.service.in\"
      \"${CMAKE_BINARY_DIR}/systemd/riderless-\${service}@.service\" @ONLY)
    file(INSTALL \"${CMAKE_BINARY_DIR}/systemd/riderless-\${service}@.service\" DESTINATION \"\${unitdir}\")
  endforeach()
")

set(CPACK_PACKAGE_NAME riderless)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "riderless")
set(CPACK_PACKAGE_CONTACT "riderless maintainers <riderless@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "DDS-based control system that keeps a riderless bicycle upright (plant, controller, monitor)")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The install step runs with DESTDIR and CMAKE_INSTALL_PREFIX /usr: the units go to
# /lib/systemd/system and name /usr/bin.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
# The shared libraries the executables link (Fast DDS, Cyclone DDS, spdlog, the solvers'
# BLAS/LAPACK, libsystemd...) become Depends: by dpkg-shlibdeps; gnuplot draws the pictures.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox")
set(CPACK_STRIP_FILES ON)
include(CPack)
