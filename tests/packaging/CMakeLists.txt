# What a user who installs hapfem gets (docs/CLIENTS.md "Install and link"): portable client
# libraries, an install tree that outside projects build and run against, Debian packages that
# pass lintian, hardened systemd units. Not in sanitizer builds: every program that loads a
# sanitized library needs the sanitizer's runtime, which no user has.
if(HAPFEM_SANITIZE)
  return()
endif()

add_test(NAME hapfem_client_libraries_are_portable
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/portable_check.sh $<TARGET_FILE:hapfem_c>
                 $<TARGET_FILE:hapfem_client_portable> $<TARGET_FILE:hapfem_protocol_portable>)

add_test(NAME hapfem_installed_tree_serves_outside_projects
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumers.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/consumers ${PROJECT_SOURCE_DIR})
add_test(NAME hapfem_debian_packages_pass_lintian
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/debian_packages.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/debs ${HAPFEM_ABI_VERSION})
# Both install the whole tree (cpack does too); one at a time.
set_tests_properties(hapfem_installed_tree_serves_outside_projects
                     hapfem_debian_packages_pass_lintian
                     PROPERTIES TIMEOUT 600 RESOURCE_LOCK hapfem_install_tree)

find_program(HAPFEM_SYSTEMD_ANALYZE systemd-analyze)
if(HAPFEM_SYSTEMD_ANALYZE)
  add_test(NAME hapfem_units_exposure_at_most_2_5
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/unit_exposure.sh 2.5
                   ${PROJECT_BINARY_DIR}/packaging/hapfemd.service
                   ${PROJECT_BINARY_DIR}/packaging/hapfemd@.service)
endif()
