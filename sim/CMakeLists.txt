# twinbench_sim: the MuJoCo twin, OSMesa rendering, scenarios, the nominal URDF model.
add_library(twinbench_sim STATIC
  mujoco_handles.cpp
  stereo_renderer.cpp
  yaml_reader.cpp
  scenario.cpp
  urdf_kinematics.cpp
  urdf_tree.cpp
  measurement_log.cpp
  identify_config.cpp
  study_config.cpp
  twin.cpp
  hand_views.cpp
  tracker.cpp
  target_calibration.cpp
  model_views.cpp
)
target_include_directories(twinbench_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinbench_sim
  PUBLIC twinbench_core mujoco::mujoco opencv_core opencv_imgproc yaml-cpp
  PRIVATE PkgConfig::OSMESA urdfdom::urdfdom_model console_bridge::console_bridge PkgConfig::TINYXML)
twinbench_warnings(twinbench_sim)
