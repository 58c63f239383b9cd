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

# The generated Python package on Debian's runtime (python3-flatbuffers, /usr/bin/python3).
add_test(NAME protocol_python_generated_code
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_schema_test.py
                 ${HAPFEM_PROTOCOL_PYTHON_DIR})
