# The Grafana dashboard and the Prometheus alert rules (configs/monitoring) against promtool and
# a real hapfemd's /metrics (docs/OPERATIONS.md "Dashboard and alerts").
find_program(HAPFEM_PROMTOOL promtool REQUIRED)
add_test(NAME hapfem_dashboard_and_alerts
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/monitoring_check.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:hapfemd> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(hapfem_dashboard_and_alerts PROPERTIES TIMEOUT 120)
