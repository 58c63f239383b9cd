# The libFuzzer targets (docs/RELIABILITY.md): datagram decode, the session state machine, the
# config parser. Every build has them as replay programs, which ctest runs on the committed
# corpus (corpus/<target>/, plus the protocol corpus and the configs) and on every crash input
# kept there; with HAPFEM_FUZZ (clang) they are also libFuzzer binaries, which
# scripts/fuzz.sh runs for a bounded time.
set(HAPFEM_FUZZ_TARGETS decode session config)
set(HAPFEM_FUZZ_LIBS_decode hapfem_protocol)
set(HAPFEM_FUZZ_LIBS_session hapfem_server)
set(HAPFEM_FUZZ_LIBS_config hapfem_server)
set(HAPFEM_FUZZ_SEEDS_decode ${PROJECT_SOURCE_DIR}/tests/protocol/corpus)
set(HAPFEM_FUZZ_SEEDS_session "")
set(HAPFEM_FUZZ_SEEDS_config ${PROJECT_SOURCE_DIR}/configs ${PROJECT_SOURCE_DIR}/tests/data/bad_scene.toml)

foreach(target IN LISTS HAPFEM_FUZZ_TARGETS)
  add_executable(hapfem_fuzz_${target}_replay fuzz_${target}.cc replay_main.cc)
  target_link_libraries(hapfem_fuzz_${target}_replay PRIVATE ${HAPFEM_FUZZ_LIBS_${target}}
                        hapfem_warnings)
  target_include_directories(hapfem_fuzz_${target}_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
  add_test(NAME FuzzCorpus.${target}
           COMMAND hapfem_fuzz_${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
                   ${HAPFEM_FUZZ_SEEDS_${target}})
  if(HAPFEM_FUZZ)
    # The corpus folders for scripts/fuzz.sh, from the same list.
    string(REPLACE ";" " " seeds "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target};${HAPFEM_FUZZ_SEEDS_${target}}")
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/hapfem_fuzz_${target}.seeds "${seeds}\n")
    add_executable(hapfem_fuzz_${target} fuzz_${target}.cc)
    target_link_libraries(hapfem_fuzz_${target} PRIVATE ${HAPFEM_FUZZ_LIBS_${target}}
                          hapfem_warnings)
    target_include_directories(hapfem_fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
    target_link_options(hapfem_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
