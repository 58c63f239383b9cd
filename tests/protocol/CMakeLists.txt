add_executable(hapfem_protocol_tests
  ../solver/allocation_counter.cc
  chunking_test.cc
  clock_sync_test.cc
  codec_test.cc
  corpus_test.cc
  datagram_gate_test.cc
  schema_test.cc
  sealing_test.cc
)
target_link_libraries(hapfem_protocol_tests PRIVATE hapfem_protocol hapfem_test_files GTest::gtest_main hapfem_warnings)
target_compile_definitions(hapfem_protocol_tests PRIVATE
  HAPFEM_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
gtest_discover_tests(hapfem_protocol_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)

# Writes the corpus: one valid datagram per message type.
add_executable(hapfem-wire-corpus write_corpus.cc)
target_link_libraries(hapfem-wire-corpus PRIVATE hapfem_protocol hapfem_warnings)

# The Python package's generated code (clients/python/hapfem/wire) on Debian's runtime
# (python3-flatbuffers, /usr/bin/python3), and that it is what flatc makes of the schema now
# (scripts/generate-python-protocol.sh writes it).
add_test(NAME protocol_python_generated_code
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_schema_test.py
                 ${PROJECT_SOURCE_DIR}/clients/python)
add_test(NAME python_protocol_code_is_current
         COMMAND bash -c "diff -r -x __pycache__ \"$0\" \"$1\" || { echo 'stale: run scripts/generate-python-protocol.sh'; exit 1; }"
                 ${HAPFEM_PROTOCOL_PYTHON_DIR}/hapfem ${PROJECT_SOURCE_DIR}/clients/python/hapfem)
