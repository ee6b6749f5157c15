# Suites of this area (twinbench_test(name source)).
twinbench_test(coarse_registration_test core/registration/coarse_registration_test.cpp)
twinbench_test(feature_evaluation_test core/registration/feature_evaluation_test.cpp)
