# Suites of this area (twinbench_test(name source)).
twinbench_test(kinematic_identification_test core/identification/kinematic_identification_test.cpp)
twinbench_test(pose_design_test core/identification/pose_design_test.cpp)
twinbench_test(parameters_test core/identification/parameters_test.cpp)
twinbench_test(attribution_test core/identification/attribution_test.cpp)
twinbench_test(recovery_verdict_test core/identification/recovery_verdict_test.cpp)
twinbench_test(tree_identification_test core/identification/tree_identification_test.cpp)
