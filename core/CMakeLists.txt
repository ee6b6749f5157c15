# twinbench_core: pure algorithms on Eigen / OpenCV / PCL data. No MuJoCo, GL, YAML or files.
# PCL stays inside .cpp files (never in public headers) and in few translation units.
add_library(twinbench_core STATIC
  math/pose.cpp
  math/field_range.cpp
  kinematics/dh.cpp
  kinematics/robot_kinematics.cpp
  kinematics/robot_errors.cpp
  kinematics/ik.cpp
  kinematics/kinematic_tree.cpp
  kinematics/robot_from_tree.cpp
  perception/point_cloud.cpp
  perception/camera.cpp
  registration/pipeline.cpp
  registration/pipeline_settings.cpp
)
# Each area lists its own sources.
include(perception/sources.cmake)
include(registration/fine_sources.cmake)
include(registration/coarse_sources.cmake)
include(calibration/sources.cmake)
include(model/sources.cmake)
include(verification/sources.cmake)
include(identification/sources.cmake)
target_include_directories(twinbench_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinbench_core
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_calib3d opencv_features2d ${PCL_LIBRARIES} nanoflann::nanoflann OpenMP::OpenMP_CXX
          NLopt::nlopt_cxx Ceres::ceres)
target_include_directories(twinbench_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(twinbench_core PRIVATE ${PCL_DEFINITIONS})
twinbench_warnings(twinbench_core)
