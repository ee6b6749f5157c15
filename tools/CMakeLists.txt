# twinbench_tools: the engines (campaign, recover: tools/engine/), their records and schema,
# the reports and the verbs, as a library; the twinbench program is its thin main().
add_library(twinbench_tools STATIC
  engine/json_reader.cpp
  engine/schema_parts.cpp
  engine/schema_pose.cpp
  engine/schema_campaign.cpp
  engine/schema_recover.cpp
  engine/output_file.cpp
  engine/pose_log.cpp
  engine/campaign_settings.cpp
  engine/campaign_poses.cpp
  engine/campaign_engine.cpp
  engine/campaign_evaluation.cpp
  engine/recover_engine.cpp
  engine/identify_engine.cpp
  engine/dataset.cpp
  engine/study_engine.cpp
  engine/schema_study.cpp
  study_command.cpp
  study_report.cpp
  render_command.cpp
  bench_command.cpp
  image_io.cpp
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
  campaign_output.cpp
  campaign_report.cpp
  campaign_pictures.cpp
  depth_sweep_command.cpp
  recover_command.cpp
  recover_output.cpp
  recover_report.cpp
  identify_command.cpp
  identify_output.cpp
  bench_identify_command.cpp
  bench_replay_command.cpp
  bench_pipeline_command.cpp
  html.cpp
  cloud_io.cpp
  register_command.cpp
  bench_files_command.cpp
  stereo_command.cpp
  calibration_log.cpp
  calibrate_target_command.cpp
  pcl_peers.cpp
  open3d_peers.cpp
)
target_include_directories(twinbench_tools PUBLIC ${PROJECT_SOURCE_DIR})
# PCD's binary_compressed data is LZF (Debian's liblzf; PCL's own copy lives in pcl_io,
# which would load VTK into the process that renders with OSMesa).
find_path(LZF_INCLUDE_DIR lzf.h PATH_SUFFIXES liblzf REQUIRED)
find_library(LZF_LIBRARY lzf REQUIRED)
target_include_directories(twinbench_tools SYSTEM PRIVATE ${LZF_INCLUDE_DIR})
# Images through libpng and libjpeg, not OpenCV's imgcodecs (tools/image_io.hpp).
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
target_link_libraries(twinbench_tools
  PUBLIC twinbench_sim twinbench_core nlohmann_json::nlohmann_json
         opencv_core opencv_imgproc opencv_calib3d
  PRIVATE PkgConfig::OSMESA pcl_registration pcl_common ${LZF_LIBRARY} PNG::PNG JPEG::JPEG)
target_include_directories(twinbench_tools SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# GCC 12 reports false array-bounds positives inside PCL's Eigen templates.
set_source_files_properties(pcl_peers.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)
twinbench_warnings(twinbench_tools)

# The study verb's MPI runner (TWINBENCH_WITH_MPI, found in the top-level CMakeLists.txt).
if(TWINBENCH_WITH_MPI AND MPI_CXX_FOUND)
  target_sources(twinbench_tools PRIVATE study_mpi.cpp)
  target_link_libraries(twinbench_tools PRIVATE MPI::MPI_CXX)
  target_compile_definitions(twinbench_tools PRIVATE TWINBENCH_HAVE_MPI=1)
  message(STATUS "twinbench: MPI ${MPI_CXX_VERSION} found: the study verb runs on MPI ranks")
else()
  message(STATUS "twinbench: no MPI: the study verb runs on threads only")
endif()

add_executable(twinbench twinbench.cpp cli.cpp)
target_link_libraries(twinbench PRIVATE twinbench_tools CLI11::CLI11 PkgConfig::OSMESA)
twinbench_warnings(twinbench)

# Open3D is an optional peer of the registration benchmark, in a program of its own so that
# it never loads into the process that renders with OSMesa.
find_package(Open3D QUIET)
if(Open3D_FOUND)
  add_executable(twinbench_open3d_peer open3d_peer_main.cpp)
  target_link_libraries(twinbench_open3d_peer PRIVATE Open3D::Open3D)
  target_compile_definitions(twinbench_tools PRIVATE
                             TWINBENCH_OPEN3D_PEER="$<TARGET_FILE:twinbench_open3d_peer>")
  add_dependencies(twinbench_tools twinbench_open3d_peer)
  message(STATUS "twinbench: Open3D ${Open3D_VERSION} found, used as a benchmark peer")
endif()
