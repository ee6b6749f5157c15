# The twinbench command line: thin main() plus one file per verb.
add_executable(twinbench
  twinbench.cpp
  render_command.cpp
  bench_command.cpp
  outputs.cpp
  plot.cpp
)
target_link_libraries(twinbench PRIVATE twinbench_sim twinbench_core CLI11::CLI11
                      nlohmann_json::nlohmann_json ${OpenCV_LIBS} PkgConfig::OSMESA)
twinbench_warnings(twinbench)
