#pragma once
// Paths to the repository's data, from the source tree (not the working directory).
#include <string>

namespace twinbench::test {
inline std::string SourcePath(const std::string& relative) {
  return std::string(TWINBENCH_SOURCE_DIR) + "/" + relative;
}
inline std::string TwinMjcf() { return SourcePath("models/twin.xml"); }
inline std::string TwinUrdf() { return SourcePath("models/twin_nominal.urdf"); }
}  // namespace twinbench::test
