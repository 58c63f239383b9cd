# Runs hapfem-bench on 192 and 648 tets (the first has too few tets for the auto group count)
# and checks the JSON it writes.
execute_process(
  COMMAND ${BENCH} --resolutions 2 3 --groups 1 2 --steps 100 --no-headline --json ${OUT}
  RESULT_VARIABLE result OUTPUT_QUIET)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "hapfem-bench failed: ${result}")
endif()
file(READ ${OUT} json)
foreach(key method mode tets groups threads step_ms_median step_ms_p99 floor_ms gap_rel
            bind_iterations_mean
            max_tets_1khz_1thread max_tets_1khz_2threads speedup_vs_reference_24k)
  string(FIND "${json}" "\"${key}\"" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "hapfem-bench JSON lacks \"${key}\"")
  endif()
endforeach()
foreach(mode robust-auto robust faithful corotated-reference)
  string(FIND "${json}" "\"${mode}\"" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "hapfem-bench JSON has no ${mode} row")
  endif()
endforeach()
