# The twinbench command line: thin main() plus one file per verb.
add_executable(twinbench
  twinbench.cpp
  render_command.cpp
  bench_command.cpp
  outputs.cpp
  plot.cpp
  bench_data.cpp
  bench_registration_command.cpp
  feature_eval_command.cpp
  perception_eval_command.cpp
  calib_study_command.cpp
  tracker_commands.cpp
  tracker_run.cpp
  build_model_command.cpp
  campaign_command.cpp
  campaign_report.cpp
  recover_report.cpp
  html.cpp
  campaign_data.cpp
  recover_command.cpp
  cloud_io.cpp
  pcl_peers.cpp
  open3d_peers.cpp
)
target_link_libraries(twinbench PRIVATE twinbench_sim twinbench_core CLI11::CLI11
                      nlohmann_json::nlohmann_json ${OpenCV_LIBS} PkgConfig::OSMESA)
target_include_directories(twinbench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(twinbench PRIVATE pcl_registration pcl_common)
# GCC 12 reports false array-bounds positives inside PCL's Eigen templates.
set_source_files_properties(pcl_peers.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
# Open3D is an optional peer of the registration benchmark, in a program of its own so that
# it never loads into the process that renders with OSMesa.
find_package(Open3D QUIET)
if(Open3D_FOUND)
  add_executable(twinbench_open3d_peer open3d_peer_main.cpp)
  target_link_libraries(twinbench_open3d_peer PRIVATE Open3D::Open3D)
  target_compile_definitions(twinbench PRIVATE
                             TWINBENCH_OPEN3D_PEER="$<TARGET_FILE:twinbench_open3d_peer>")
  add_dependencies(twinbench twinbench_open3d_peer)
  message(STATUS "twinbench: Open3D ${Open3D_VERSION} found, used as a benchmark peer")
endif()
twinbench_warnings(twinbench)
