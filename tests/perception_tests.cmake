# Suites of this area (twinbench_test(name source)).
twinbench_test(stereo_test core/perception/stereo_test.cpp)
target_link_libraries(stereo_test PRIVATE twinbench_tools)  # WritePng
twinbench_test(filters_test core/perception/filters_test.cpp)
twinbench_test(neighbor_grid_test core/perception/neighbor_grid_test.cpp)
twinbench_test(hand_segmentation_test core/perception/hand_segmentation_test.cpp)
twinbench_test(hand_cloud_test core/perception/hand_cloud_test.cpp)
twinbench_test(rectification_test core/perception/rectification_test.cpp)
twinbench_test(model_overlay_test core/perception/model_overlay_test.cpp)
