# Sources of this area, added to twinbench_core (see core/CMakeLists.txt).
target_sources(twinbench_core PRIVATE
  identification/parameters.cpp
  identification/least_squares.cpp
  identification/kinematic_identification.cpp
  identification/pose_design.cpp
  identification/attribution.cpp
  identification/recovery_verdict.cpp
  identification/tree_model.cpp
  identification/tree_identification.cpp
  identification/tree_simulation.cpp
)
