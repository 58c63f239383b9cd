# One test executable per module, files mirroring the code they test.
include(GoogleTest)

add_subdirectory(solver)
add_subdirectory(io)
add_subdirectory(mesher)
add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(clients)
add_subdirectory(reliability)
add_subdirectory(fuzz)
add_subdirectory(packaging)
add_subdirectory(csharp)
add_subdirectory(monitoring)
add_subdirectory(devices)

if(HAPFEM_BUILD_BENCH)
# hapfem-bench runs a small sweep and writes the JSON keys docs/PERFORMANCE.md describes (a
# smoke test: it measures nothing; timings are the benchmark's business, not ctest's).
add_test(NAME hapfem_bench_smoke
         COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:hapfem-bench>
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench_smoke.json
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.cmake)

# hapfem-haptics --quick: the haptic checks run and write their JSON (their figures are the
# tool's business, docs/HAPTICS.md; the contact's physics is asserted by ProxyContactTest), and
# the passivity controller keeps each simulated device stable across the network's delay.
add_test(NAME hapfem_haptics_smoke
         COMMAND hapfem-haptics --quick --json ${CMAKE_CURRENT_BINARY_DIR}/haptics_smoke.json
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME hapfem_haptics_passivity_holds_across_delay
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/haptics_passivity_check.py
                 ${CMAKE_CURRENT_BINARY_DIR}/haptics_smoke.json)
set_tests_properties(hapfem_haptics_smoke PROPERTIES FIXTURES_SETUP haptics_json)
set_tests_properties(hapfem_haptics_passivity_holds_across_delay
                     PROPERTIES FIXTURES_REQUIRED haptics_json)
endif()
