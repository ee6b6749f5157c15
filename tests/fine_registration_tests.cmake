# Suites of this area (twinbench_test(name source)).
twinbench_test(fine_registration_test core/registration/fine_registration_test.cpp)
