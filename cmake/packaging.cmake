# Debian packages from the install components (cmake/install.cmake), by CPack's DEB generator:
#   cpack -G DEB --config build/release/CPackConfig.cmake
# tests/packaging builds them and runs lintian on each. Every package carries the copyright
# file and a Debian changelog in /usr/share/doc/<package>, as Debian policy asks.
set(HAPFEM_RUNTIME_PACKAGE libhapfem-client${HAPFEM_ABI_VERSION})  # named for its SONAME
set(HAPFEM_DEB_PACKAGES server:hapfem runtime:${HAPFEM_RUNTIME_PACKAGE} dev:libhapfem-client-dev
    python:python3-hapfem)
set(HAPFEM_MAINTAINER "hapfem developers <developers@hapfem.invalid>" CACHE STRING
    "The Maintainer of the Debian packages")

string(TIMESTAMP HAPFEM_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
foreach(entry IN LISTS HAPFEM_DEB_PACKAGES)
  string(REPLACE ":" ";" entry ${entry})
  list(GET entry 0 component)
  list(GET entry 1 package)
  set(HAPFEM_DEB_PACKAGE ${package})
  set(doc ${PROJECT_BINARY_DIR}/packaging/doc/${package})
  configure_file(packaging/changelog.in ${doc}/changelog @ONLY)
  execute_process(COMMAND gzip -9nf ${doc}/changelog COMMAND_ERROR_IS_FATAL ANY)
  install(FILES packaging/copyright ${doc}/changelog.gz
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${package} COMPONENT ${component})
  string(TOUPPER ${component} COMPONENT)
  set(CPACK_DEBIAN_${COMPONENT}_PACKAGE_NAME ${package})
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hapfem)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT ${HAPFEM_MAINTAINER})
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL server runtime dev python)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)

set(CPACK_DEBIAN_SERVER_PACKAGE_SECTION science)
set(CPACK_DEBIAN_SERVER_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/packaging/conffiles)
set(CPACK_COMPONENT_SERVER_DESCRIPTION
"real-time soft-body simulation server for haptics and VR
hapfemd steps a deformable tetrahedral body at 1 kHz with the grouped
corotated FEM of \"Local Volume Based Corotated FEM\" and serves it over UDP:
haptic probes get their contact force every tick, viewers the deformed
surface. Also the tools hapfem-load (load tester), hapfem-device (haptic
device bridge), hapfem-view (viewer) and hapfem-sim, the systemd units
hapfemd.service and hapfemd@.service, and the example scenes.")

set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION libs)
# A shlibs file for the packages that link the library, and ldconfig run by trigger.
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/packaging/triggers)
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
"hapfem client library (C API)
libhapfem_client connects a program to hapfemd, the real-time soft-body
simulation server: it sends haptic probe poses and reads back contact
models, the surface mesh and vertex frames. Built for any x86-64.")

set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "${HAPFEM_RUNTIME_PACKAGE} (= ${PROJECT_VERSION}), libeigen3-dev, libflatbuffers-dev, libsodium-dev, pkg-config")
set(CPACK_COMPONENT_DEV_DESCRIPTION
"hapfem client library: development files
Headers of the C API (<hapfem/hapfem_client.h>) and of the C++ client
library, the static C++ client library, the CMake package (find_package
hapfem: hapfem::c_api, hapfem::client) and hapfem_client.pc.")

set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_PYTHON_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "python3 (>= 3.9), python3-flatbuffers, python3-numpy")
set(CPACK_DEBIAN_PYTHON_PACKAGE_RECOMMENDS "python3-nacl")  # the sealed mode
set(CPACK_COMPONENT_PYTHON_DESCRIPTION
"hapfem client for Python 3
A single-threaded client of hapfemd, the real-time soft-body simulation
server: the handshake, haptic probe poses, the newest contact model, the
surface mesh and vertex frames as numpy arrays, commands (hapfem_client),
with the protocol's generated code (hapfem.wire).")
