# The readers' fuzz targets (fuzz/fuzz_targets.hpp): the regression suite in every build; with
# TWINBENCH_FUZZ (clang, beside TWINBENCH_SANITIZE) one libFuzzer program per target, run
# by tools/fuzz.sh.
add_library(twinbench_fuzz_targets STATIC fuzz/fuzz_targets.cpp)
target_link_libraries(twinbench_fuzz_targets PUBLIC twinbench_tools twinbench_sim twinbench_core)
target_compile_definitions(twinbench_fuzz_targets PRIVATE TWINBENCH_SOURCE_DIR="${TWINBENCH_SOURCE_DIR}")
target_include_directories(twinbench_fuzz_targets PUBLIC ${TWINBENCH_SOURCE_DIR})
twinbench_warnings(twinbench_fuzz_targets)

twinbench_test(fuzz_regression_test fuzz/fuzz_regression_test.cpp)
target_link_libraries(fuzz_regression_test PRIVATE twinbench_fuzz_targets)

if(TWINBENCH_FUZZ)
  set(twinbench_fuzz_names scenario identify urdf measurement_log poses_jsonl views_json dataset
                           cloud)
  add_custom_target(fuzzers)
  foreach(name ${twinbench_fuzz_names})
    add_executable(fuzz_${name} fuzz/fuzz_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE TWINBENCH_FUZZ_TARGET="${name}")
    target_link_libraries(fuzz_${name} PRIVATE twinbench_fuzz_targets)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    twinbench_warnings(fuzz_${name})
    add_dependencies(fuzzers fuzz_${name})
  endforeach()
endif()
