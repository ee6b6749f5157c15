# twinbench_core: pure algorithms on Eigen / OpenCV / PCL data. No MuJoCo, GL, YAML or files.
add_library(twinbench_core STATIC
  math/pose.cpp
  kinematics/dh.cpp
  kinematics/robot_kinematics.cpp
  kinematics/robot_errors.cpp
  kinematics/ik.cpp
  perception/point_cloud.cpp
  perception/camera.cpp
)
target_include_directories(twinbench_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinbench_core PUBLIC Eigen3::Eigen opencv_core)
twinbench_warnings(twinbench_core)
