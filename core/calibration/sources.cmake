# Sources of this area, added to twinbench_core (see core/CMakeLists.txt).
target_sources(twinbench_core PRIVATE
  calibration/measurement_checks.cpp
  calibration/center_of_rotation.cpp
  calibration/sphere_fit.cpp
  calibration/axis_of_rotation.cpp
  calibration/frame_estimation.cpp
  calibration/hinge.cpp
  calibration/calibration_study.cpp
)
