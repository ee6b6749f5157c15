# Suites of this area (twinbench_test(name source)).
twinbench_test(error_bounds_test core/verification/error_bounds_test.cpp)
twinbench_test(method_verdict_test core/verification/method_verdict_test.cpp)
