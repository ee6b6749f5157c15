find_package(GTest REQUIRED)
include(GoogleTest)

# Test data made by the twin (rendered hand clouds), shared by the suites.
add_library(twinbench_test_support STATIC support/rendered_hand.cpp)
target_link_libraries(twinbench_test_support PUBLIC twinbench_sim twinbench_core)
target_compile_definitions(twinbench_test_support PRIVATE TWINBENCH_SOURCE_DIR="${TWINBENCH_SOURCE_DIR}")
target_include_directories(twinbench_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
twinbench_warnings(twinbench_test_support)

# One executable per test file; tests find data through TWINBENCH_SOURCE_DIR, never the
# working directory.
function(twinbench_test name source)
  add_executable(${name} ${source} test_paths.hpp)
  target_link_libraries(${name} PRIVATE twinbench_test_support twinbench_sim twinbench_core
                        GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TWINBENCH_SOURCE_DIR="${TWINBENCH_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  twinbench_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

twinbench_test(pose_test core/math/pose_test.cpp)
twinbench_test(ik_test core/kinematics/ik_test.cpp)
twinbench_test(kinematic_tree_test core/kinematics/kinematic_tree_test.cpp)
twinbench_test(kinematics_agreement_test sim/kinematics_agreement_test.cpp)
twinbench_test(stereo_renderer_test sim/stereo_renderer_test.cpp)
target_link_libraries(stereo_renderer_test PRIVATE twinbench_tools)  # WritePng
twinbench_test(scenario_test sim/scenario_test.cpp)
twinbench_test(scenario_fields_test sim/scenario_fields_test.cpp)
twinbench_test(urdf_tree_test sim/urdf_tree_test.cpp)
twinbench_test(twin_test sim/twin_test.cpp)
twinbench_test(twin_render_test sim/twin_render_test.cpp)
# The end-to-end tests of the command line (they run the twinbench executable): not in the
# sanitizer job (TWINBENCH_CLI_TESTS off), which runs the unit tests.
if(TWINBENCH_CLI_TESTS)
  twinbench_test(cli_test tools/cli_test.cpp)
  target_compile_definitions(cli_test PRIVATE TWINBENCH_EXE="$<TARGET_FILE:twinbench>")
  target_link_libraries(cli_test PRIVATE twinbench_tools nlohmann_json::nlohmann_json)
  add_dependencies(cli_test twinbench)
  twinbench_test(dataset_cli_test tools/dataset_cli_test.cpp)
  target_compile_definitions(dataset_cli_test PRIVATE TWINBENCH_EXE="$<TARGET_FILE:twinbench>")
  target_link_libraries(dataset_cli_test PRIVATE twinbench_tools nlohmann_json::nlohmann_json)
  add_dependencies(dataset_cli_test twinbench)
  twinbench_test(file_cli_test tools/file_cli_test.cpp)
  target_compile_definitions(file_cli_test PRIVATE TWINBENCH_EXE="$<TARGET_FILE:twinbench>")
  target_link_libraries(file_cli_test PRIVATE twinbench_tools nlohmann_json::nlohmann_json)
  add_dependencies(file_cli_test twinbench)
  twinbench_test(fault_cli_test tools/fault_cli_test.cpp)
  target_compile_definitions(fault_cli_test PRIVATE TWINBENCH_EXE="$<TARGET_FILE:twinbench>")
  target_link_libraries(fault_cli_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(fault_cli_test twinbench)
  twinbench_test(identify_cli_test tools/identify_cli_test.cpp)
  target_compile_definitions(identify_cli_test PRIVATE TWINBENCH_EXE="$<TARGET_FILE:twinbench>")
  target_link_libraries(identify_cli_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(identify_cli_test twinbench)
endif()
twinbench_test(camera_test core/perception/camera_test.cpp)

# Each area registers its own suites.
include(perception_tests.cmake)
include(fine_registration_tests.cmake)
include(coarse_registration_tests.cmake)
include(calibration_tests.cmake)
include(model_tests.cmake)
include(verification_tests.cmake)
include(identification_tests.cmake)
twinbench_test(tracker_test sim/tracker_test.cpp)
twinbench_test(target_calibration_test sim/target_calibration_test.cpp)
twinbench_test(model_build_test sim/model_build_test.cpp)

# The tools library's own suites: the engines' records, schema and reports.
function(twinbench_tools_test name source)
  twinbench_test(${name} ${source})
  target_link_libraries(${name} PRIVATE twinbench_tools)
endfunction()
twinbench_tools_test(pose_log_test tools/pose_log_test.cpp)
twinbench_tools_test(golden_test tools/golden_test.cpp)
twinbench_tools_test(report_test tools/report_test.cpp)
twinbench_tools_test(campaign_pictures_test tools/campaign_pictures_test.cpp)
twinbench_tools_test(campaign_poses_test tools/campaign_poses_test.cpp)
twinbench_tools_test(identify_test tools/identify_test.cpp)
twinbench_tools_test(dataset_test tools/dataset_test.cpp)
# PCL writes and reads files beside the bench's readers and writers (pcl_io only here: the
# bench's own processes never load it).
# OpenCV's imgcodecs beside the bench's image reader and writer (only here: the bench's own
# processes never load it).
twinbench_tools_test(image_io_test tools/image_io_test.cpp)
target_link_libraries(image_io_test PRIVATE opencv_imgcodecs)
twinbench_tools_test(cloud_io_test tools/cloud_io_test.cpp)
target_link_libraries(cloud_io_test PRIVATE pcl_io pcl_common)
target_include_directories(cloud_io_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# Monte Carlo studies (issue 18): the study file, the engine's aggregation, the verb on
# threads, on two MPI ranks (when the build has MPI), killed and resumed.
twinbench_test(study_config_test sim/study_config_test.cpp)
twinbench_tools_test(study_test tools/study_test.cpp)
if(TWINBENCH_CLI_TESTS)
  twinbench_tools_test(study_cli_test tools/study_cli_test.cpp)
  target_compile_definitions(study_cli_test PRIVATE TWINBENCH_EXE="$<TARGET_FILE:twinbench>")
  target_link_libraries(study_cli_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(study_cli_test twinbench)
  if(TWINBENCH_WITH_MPI AND MPI_CXX_FOUND)
    target_compile_definitions(study_cli_test PRIVATE TWINBENCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()

# The reports in headless Chromium (tools/check_report.py, standard library only; Debian's
# chromium from tools/setup.sh).
twinbench_tools_test(browser_report_test tools/browser_report_test.cpp)
if(EXISTS /usr/bin/python3)
  set(twinbench_report_python /usr/bin/python3)
else()
  set(twinbench_report_python python3)
endif()
target_compile_definitions(browser_report_test PRIVATE TWINBENCH_PYTHON="${twinbench_report_python}")

# The readers' fuzz targets and their regressions (tests/fuzz/).
include(fuzz_tests.cmake)
