# Suites of this area (twinbench_test(name source)).
twinbench_test(kinematic_identification_test core/identification/kinematic_identification_test.cpp)
