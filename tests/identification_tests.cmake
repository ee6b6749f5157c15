# Suites of this area (twinbench_test(name source)).
twinbench_test(kinematic_identification_test core/identification/kinematic_identification_test.cpp)
twinbench_test(pose_design_test core/identification/pose_design_test.cpp)
