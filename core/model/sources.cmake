# Sources of this area, added to twinbench_core (see core/CMakeLists.txt).
target_sources(twinbench_core PRIVATE
  model/view_selection.cpp
  model/metaview.cpp
  model/visibility.cpp
  model/model_builder.cpp
)
