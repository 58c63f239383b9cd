# The C# binding (clients/unity/com.hapfem.client) under Debian's mono against the real daemon
# (docs/CLIENTS.md "C#"). Not in sanitizer builds: mono cannot load a sanitized library
# without the sanitizer's runtime preloaded.
if(HAPFEM_SANITIZE)
  return()
endif()
find_program(HAPFEM_MCS mcs REQUIRED)
find_program(HAPFEM_NUNIT_CONSOLE nunit-console REQUIRED)
add_test(NAME hapfem_csharp_binding
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_csharp_tests.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:hapfemd> $<TARGET_FILE_DIR:hapfem_c>
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(hapfem_csharp_binding PROPERTIES TIMEOUT 400)
