# Sources of this area, added to twinbench_core (see core/CMakeLists.txt).
target_sources(twinbench_core PRIVATE
  perception/stereo.cpp
  perception/depth_evaluation.cpp
  perception/filters.cpp
  perception/neighbor_grid.cpp
  perception/hand_segmentation.cpp
  perception/hand_cloud.cpp
  perception/rectification.cpp
  perception/model_overlay.cpp
)
