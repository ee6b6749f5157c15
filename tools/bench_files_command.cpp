// twinbench bench files: what reading and writing files costs `register`, beside the library
// call, and each format's read and write speed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <thread>

#include "core/math/pose.hpp"
#include "core/registration/pipeline.hpp"
#include "tools/cloud_io.hpp"
#include "tools/file_commands.hpp"

namespace twinbench {
namespace {

double MedianMs(int repeats, const std::function<void()>& f) {
  std::vector<double> ms;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

// `n` points of `cloud`, strided (or repeated, jittered by a micrometre, when it has fewer).
PointCloud Resized(const PointCloud& cloud, int n) {
  PointCloud out;
  const bool rgb = cloud.has_colors();
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i) * cloud.size() / n;
    const float jitter = 1e-6f * static_cast<float>(i / static_cast<int>(cloud.size()));
    out.points.push_back(cloud.points[k] + Eigen::Vector3f::Constant(jitter));
    if (rgb) out.colors.push_back(cloud.colors[k]);
  }
  return out;
}

}  // namespace

int RunFilesBench(const FilesBenchOptions& o) {
  const PointCloud base = ReadCloud(o.cloud);
  const PointCloud target = Resized(base, o.points);
  const Eigen::Isometry3d moved =
      PoseFromXyzRpy(Eigen::Vector3d(0.01, -0.005, 0.008), Eigen::Vector3d(0.05, -0.03, 0.04));
  const PointCloud source = Transformed(target, moved);
  const std::filesystem::path out = o.out_dir;
  std::filesystem::create_directories(out);
  std::printf("twinbench bench files: %d points (%s%s), median of %d runs, -> %s\n", o.points,
              o.cloud.c_str(), target.has_colors() ? ", with colours" : "", o.repeats,
              out.string().c_str());

  // Each format written and read.
  std::printf("\n  %-28s %10s %10s %12s %12s\n", "format", "MB", "write ms", "read ms",
              "read MB/s");
  struct Format {
    const char* name;
    std::string file;
    std::function<void(const std::string&, const PointCloud&)> write;
  };
  const std::vector<Format> formats = {
      {"pcd binary", "binary.pcd", [](auto& p, auto& c) { WritePcd(p, c, PcdData::kBinary); }},
      {"pcd binary_compressed", "compressed.pcd",
       [](auto& p, auto& c) { WritePcd(p, c, PcdData::kBinaryCompressed); }},
      {"pcd ascii", "ascii.pcd", [](auto& p, auto& c) { WritePcd(p, c, PcdData::kAscii); }},
      {"ply binary", "binary.ply", [](auto& p, auto& c) { WritePly(p, c, true); }},
      {"ply ascii", "ascii.ply", [](auto& p, auto& c) { WritePly(p, c, false); }},
      {"xyz", "cloud.xyz", [](auto& p, auto& c) { WriteCloud(p, c); }}};
  for (const Format& f : formats) {
    const std::string path = (out / f.file).string();
    const double write_ms = MedianMs(o.repeats, [&] { f.write(path, target); });
    const double mb = std::filesystem::file_size(path) / 1e6;
    const double read_ms = MedianMs(o.repeats, [&] { ReadCloud(path); });
    std::printf("  %-28s %10.2f %10.2f %12.2f %12.0f\n", f.name, mb, write_ms, read_ms,
                mb / (read_ms / 1e3));
  }

  // register end to end against the library call, fk-icp from the identity.
  const std::string source_file = (out / "source.pcd").string();
  const std::string target_file = (out / "binary.pcd").string();
  WritePcd(source_file, source, PcdData::kBinary);
  RegistrationPipelineSettings settings;
  settings.fine.num_threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  RegistrationResult result;
  const double library_ms = MedianMs(o.repeats, [&] {
    const FineRegistrationTarget prepared(target, settings.fine);
    result = RegisterWithMethod(RegistrationMethod::kFkIcp, source, prepared,
                                Eigen::Isometry3d::Identity(), settings);
  });
  RegisterOptions r;
  r.source = source_file;
  r.target = target_file;
  r.out_dir = (out / "register").string();
  RegisterRun verb;
  const double verb_ms = MedianMs(o.repeats, [&] { verb = RegisterFiles(r); });
  const Eigen::Isometry3d err = result.T_target_source * moved;
  std::printf(
      "\n  library call (clouds in memory: prepare target + register) %10.1f ms  (error %.4f mm, "
      "%d iterations)\n  register verb end to end (read, prepare, register, write)  %10.1f ms\n"
      "  file reading and writing: %.1f ms, %.0f %% of the verb's time\n",
      library_ms, err.translation().norm() * 1e3, result.iterations, verb_ms, verb_ms - library_ms,
      100.0 * (verb_ms - library_ms) / verb_ms);
  const nlohmann::json& t = verb.json["times_ms"];
  std::printf(
      "  (the verb's own times: read %.1f + %.1f ms, prepare %.1f ms, register %.1f ms, "
      "write %.1f ms)\n",
      t["read_source"].get<double>(), t["read_target"].get<double>(),
      t["prepare_target"].get<double>(), t["registration"].get<double>(),
      t["write_aligned"].get<double>());
  return verb.registration.converged && result.converged ? 0 : 1;
}

}  // namespace twinbench
