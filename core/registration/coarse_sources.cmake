# Sources of this area, added to twinbench_core (see core/CMakeLists.txt).
# PCL is included by descriptors.cpp (normals, FPFH, SHOT, CSHOT) and sift_keypoints.cpp only.
target_sources(twinbench_core PRIVATE
  registration/coarse_registration.cpp
  registration/coarse_sampling.cpp
  registration/coarse_matching.cpp
  registration/coarse_sac_ia.cpp
  registration/descriptors.cpp
  registration/sift_keypoints.cpp
  registration/feature_evaluation.cpp
)
