// Open3D's ICP for the benchmark, run as a child process (tools/open3d_peer_main.cpp) when
// the build found Open3D; Open3D is an optional dependency of the benchmark only.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/peers.hpp"

namespace twinbench {

bool HaveOpen3d() {
#ifdef TWINBENCH_OPEN3D_PEER
  return std::filesystem::exists(TWINBENCH_OPEN3D_PEER);
#else
  return false;
#endif
}

std::vector<PeerResult> RunOpen3dPeers(const PointCloud& source, const PointCloud& target,
                                       const Eigen::Isometry3d& initial, int threads) {
  std::vector<PeerResult> out;
#ifdef TWINBENCH_OPEN3D_PEER
  if (!HaveOpen3d()) return out;
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "twinbench_open3d_peer";
  fs::create_directories(dir);
  auto write = [](const fs::path& p, const PointCloud& c) {
    std::ofstream f(p);
    f.precision(9);
    for (const auto& q : c.points) f << q.x() << ' ' << q.y() << ' ' << q.z() << '\n';
  };
  write(dir / "source.xyz", source);
  write(dir / "target.xyz", target);
  {
    std::ofstream f(dir / "initial.txt");
    f.precision(17);
    for (int i = 0; i < 16; ++i) f << initial.matrix()(i / 4, i % 4) << ' ';
  }
  const std::string cmd = "OMP_NUM_THREADS=" + std::to_string(threads) + " " +
                          std::string(TWINBENCH_OPEN3D_PEER) + " " + (dir / "source.xyz").string() +
                          " " + (dir / "target.xyz").string() + " " +
                          (dir / "initial.txt").string() + " " + std::to_string(threads);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char line[4096];
  while (fgets(line, sizeof(line), p)) {
    std::stringstream ss(line);
    std::string field;
    PeerResult r;
    std::getline(ss, r.name, ';');
    std::getline(ss, field, ';');
    r.ms = std::stod(field);
    std::getline(ss, field, ';');
    r.converged = std::stod(field) > 0.0;
    for (int i = 0; i < 16 && std::getline(ss, field, ';'); ++i) {
      r.T_target_source.matrix()(i / 4, i % 4) = std::stod(field);
    }
    out.push_back(r);
  }
  pclose(p);
#else
  (void)source;
  (void)target;
  (void)initial;
  (void)threads;
#endif
  return out;
}

}  // namespace twinbench
