# Suites of this area (twinbench_test(name source)).
twinbench_test(center_of_rotation_test core/calibration/center_of_rotation_test.cpp)
twinbench_test(sphere_fit_test core/calibration/sphere_fit_test.cpp)
twinbench_test(axis_of_rotation_test core/calibration/axis_of_rotation_test.cpp)
twinbench_test(frame_estimation_test core/calibration/frame_estimation_test.cpp)
twinbench_test(calibration_study_test core/calibration/calibration_study_test.cpp)
twinbench_test(hinge_test core/calibration/hinge_test.cpp)
