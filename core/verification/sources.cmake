# Sources of this area, added to twinbench_core (see core/CMakeLists.txt).
target_sources(twinbench_core PRIVATE
  verification/error_bounds.cpp
  verification/method_verdict.cpp
)
