// twinbench_open3d_peer: Open3D's ICP as a separate program, so that Open3D (and the GL
// libraries it brings) never loads into the process that renders with OSMesa.
//   twinbench_open3d_peer SOURCE.xyz TARGET.xyz INITIAL.txt THREADS
// .xyz: one "x y z" per line (m); INITIAL.txt: 16 numbers, row-major 4x4.
// Prints one line per method: name;milliseconds;fitness;16 numbers of the result.
#include <open3d/Open3D.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

namespace {

bool ReadXyz(const char* path, open3d::geometry::PointCloud& cloud) {
  std::ifstream f(path);
  double x, y, z;
  while (f >> x >> y >> z) cloud.points_.emplace_back(x, y, z);
  return !cloud.points_.empty();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s SOURCE.xyz TARGET.xyz INITIAL.txt THREADS\n", argv[0]);
    return 2;
  }
  open3d::geometry::PointCloud src, tgt;
  if (!ReadXyz(argv[1], src) || !ReadXyz(argv[2], tgt)) {
    std::fprintf(stderr, "twinbench_open3d_peer: could not read %s or %s\n", argv[1], argv[2]);
    return 1;
  }
  Eigen::Matrix4d initial;
  std::ifstream fi(argv[3]);
  for (int i = 0; i < 16; ++i) fi >> initial(i / 4, i % 4);
  if (!fi) {
    std::fprintf(stderr, "twinbench_open3d_peer: could not read %s\n", argv[3]);
    return 1;
  }
  namespace reg = open3d::pipelines::registration;
  const reg::ICPConvergenceCriteria criteria(1e-12, 1e-12, 100);
  tgt.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(20));
  for (const bool plane : {false, true}) {
    const auto t0 = std::chrono::steady_clock::now();
    const reg::RegistrationResult r =
        plane ? reg::RegistrationICP(src, tgt, 1.0, initial,
                                     reg::TransformationEstimationPointToPlane(), criteria)
              : reg::RegistrationICP(src, tgt, 1.0, initial,
                                     reg::TransformationEstimationPointToPoint(), criteria);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s;%.3f;%.9g", plane ? "Open3D ICP point-to-plane" : "Open3D ICP point-to-point",
                ms, r.fitness_);
    for (int i = 0; i < 16; ++i) std::printf(";%.17g", r.transformation_(i / 4, i % 4));
    std::printf("\n");
  }
  return 0;
}
