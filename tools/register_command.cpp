// twinbench register: two point clouds from files registered by one of the thesis's methods
// (or a fine residual alone), the same call the campaign makes (core/registration/pipeline).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "core/math/pose.hpp"
#include "core/registration/pipeline.hpp"
#include "sim/scenario.hpp"
#include "tools/cloud_io.hpp"
#include "tools/file_commands.hpp"
#include "tools/outputs.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// --init: a rigid 4x4 matrix (row-major) or x y z (m) r p y (deg).
Eigen::Isometry3d InitialGuess(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) throw InputError("--init: a value is not finite");
  }
  if (v.empty()) return Eigen::Isometry3d::Identity();
  if (v.size() == 6) {
    return PoseFromXyzRpy(Eigen::Vector3d(v[0], v[1], v[2]),
                          Eigen::Vector3d(v[3], v[4], v[5]) * kDeg);
  }
  if (v.size() != 16) {
    throw InputError(
        "--init: expected 16 numbers (a 4x4 matrix, row-major) or 6 (x y z in m, "
        "roll pitch yaw in deg), got " +
        std::to_string(v.size()));
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw InputError("--init: the matrix's last row is not 0 0 0 1");
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || R.determinant() < 0.0) {
    throw InputError("--init: the matrix's rotation is not a rotation (R^T R off the identity by " +
                     std::to_string(off) + ", det " + std::to_string(R.determinant()) + ")");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();  // re-orthonormalised
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}

struct Method {
  RegistrationMethod method = RegistrationMethod::kFkIcp;
  std::optional<FineResidual> residual;  ///< the fine stage alone with this residual
};

Method ParseRegisterMethod(const std::string& name) {
  if (const std::optional<RegistrationMethod> m = ParseMethod(name)) return {*m, std::nullopt};
  for (FineResidual r : kFineResiduals) {
    if (name == FineResidualName(r)) return {RegistrationMethod::kFkIcp, r};
  }
  std::string known;
  for (RegistrationMethod m : AllMethods()) known += std::string(MethodName(m)) + ", ";
  for (FineResidual r : kFineResiduals) known += std::string(FineResidualName(r)) + ", ";
  known.resize(known.size() - 2);
  throw InputError("--method " + name + ": expected one of " + known);
}

nlohmann::json MatrixJson(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back({T.matrix()(r, 0), T.matrix()(r, 1), T.matrix()(r, 2), T.matrix()(r, 3)});
  }
  return rows;
}

}  // namespace

CloudRegistration RegisterClouds(const PointCloud& source, const PointCloud& target,
                                 const std::string& method_name, const std::vector<double>& init,
                                 const std::string& config, int threads) {
  const Method method = ParseRegisterMethod(method_name);
  CloudRegistration out;
  out.init = InitialGuess(init);
  CoreSettings settings;
  if (!config.empty()) settings = LoadCoreSettings(config);
  RegistrationPipelineSettings& rs = settings.registration;
  if (method.residual) rs.fine.residual = *method.residual;
  rs.fine.num_threads =
      threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  out.fine_residual = FineResidualName(rs.fine.residual);
  CheckCloud(source, "source");
  CheckCloud(target, "target");
  const auto t_prepare = std::chrono::steady_clock::now();
  const FineRegistrationTarget prepared(target, rs.fine);
  out.prepare_ms = MsSince(t_prepare);
  out.result = RegisterWithMethod(method.method, source, prepared, out.init, rs);
  return out;
}

RegisterRun RegisterFiles(const RegisterOptions& o) {
  // A bad method, guess or config is told before the files are read.
  ParseRegisterMethod(o.method);
  InitialGuess(o.init);
  if (!o.config.empty()) LoadCoreSettings(o.config);
  RegisterRun run;
  const auto t_read = std::chrono::steady_clock::now();
  CloudFileInfo source_info, target_info;
  const PointCloud source = ReadCloud(o.source, &source_info);
  const double read_source_ms = MsSince(t_read);
  const auto t_read_target = std::chrono::steady_clock::now();
  const PointCloud target = ReadCloud(o.target, &target_info);
  const double read_target_ms = MsSince(t_read_target);
  for (const auto& [path, info, size] : {std::tuple{&o.source, &source_info, source.size()},
                                         std::tuple{&o.target, &target_info, target.size()}}) {
    std::string line = *path + ": " + std::to_string(size) + " points (" + info->format +
                       (info->height > 1 ? ", organised" : "") + ")";
    if (info->invalid_points) {
      line += ", " + std::to_string(info->invalid_points) + " invalid (NaN) points left out";
    }
    if (info->normals_dropped) line += ", normals dropped (not all finite)";
    run.inputs.push_back(line);
  }

  const CloudRegistration registered =
      RegisterClouds(source, target, o.method, o.init, o.config, o.threads);
  run.registration = registered.result;
  const RegistrationResult& r = run.registration;
  const Eigen::Isometry3d& init = registered.init;
  const double prepare_ms = registered.prepare_ms;

  const std::filesystem::path out = o.out_dir;
  std::filesystem::create_directories(out);
  std::string ext = std::filesystem::path(o.source).extension().string();
  if (ext != ".ply" && ext != ".xyz") ext = ".pcd";
  run.aligned = out / ("aligned" + ext);
  const auto t_write = std::chrono::steady_clock::now();
  WriteCloud(run.aligned.string(), Transformed(source, r.T_target_source));
  const double write_ms = MsSince(t_write);

  const Eigen::Isometry3d& T = r.T_target_source;
  const Eigen::Vector3d rpy = RpyFromRotation(T.linear()) / kDeg;
  nlohmann::json& j = run.json;
  j["schema"] = "twinbench.register/1";
  j["source"] = o.source;
  j["target"] = o.target;
  j["method"] = o.method;
  j["fine_residual"] = registered.fine_residual;
  j["init"] = MatrixJson(init);
  j["T_target_source"] = MatrixJson(T);
  j["xyz_m"] = {T.translation().x(), T.translation().y(), T.translation().z()};
  j["rpy_deg"] = {rpy.x(), rpy.y(), rpy.z()};
  j["converged"] = r.converged;
  j["message"] = r.message;
  j["iterations"] = r.iterations;
  j["fitness_m2"] = std::isfinite(r.fitness) ? nlohmann::json(r.fitness) : nlohmann::json();
  j["inlier_rmse_m"] =
      std::isfinite(r.inlier_rmse) ? nlohmann::json(r.inlier_rmse) : nlohmann::json();
  j["inliers"] = r.num_inliers;
  j["inlier_fraction"] = static_cast<double>(r.num_inliers) / source.size();
  j["source_points"] = source.size();
  j["target_points"] = target.size();
  nlohmann::json stages = nlohmann::json::array();
  for (const StageTime& st : r.times) stages.push_back({{"stage", st.stage}, {"ms", st.ms}});
  j["stages"] = stages;
  j["times_ms"] = {{"read_source", read_source_ms},
                   {"read_target", read_target_ms},
                   {"prepare_target", prepare_ms},
                   {"registration", r.total_ms()},
                   {"write_aligned", write_ms}};
  j["aligned"] = run.aligned.string();
  WriteJson((out / "result.json").string(), j);
  return run;
}

int RunRegister(const RegisterOptions& o) {
  const RegisterRun run = RegisterFiles(o);
  const RegistrationResult& r = run.registration;
  const nlohmann::json& j = run.json;
  for (const std::string& line : run.inputs) std::printf("%s\n", line.c_str());
  std::printf("%s: %s after %d iterations%s\n", o.method.c_str(),
              r.converged ? "converged" : "NOT converged", r.iterations,
              r.message.empty() ? "" : (" (" + r.message + ")").c_str());
  const Eigen::Isometry3d& T = r.T_target_source;
  std::printf("T_target_source:\n");
  for (int row = 0; row < 4; ++row) {
    std::printf("  %12.8f %12.8f %12.8f %12.8f\n", T.matrix()(row, 0), T.matrix()(row, 1),
                T.matrix()(row, 2), T.matrix()(row, 3));
  }
  std::printf("xyz %.6f %.6f %.6f m, rpy %.4f %.4f %.4f deg\n", T.translation().x(),
              T.translation().y(), T.translation().z(), j["rpy_deg"][0].get<double>(),
              j["rpy_deg"][1].get<double>(), j["rpy_deg"][2].get<double>());
  std::printf("fitness %.4g m^2, inlier RMSE %.4g mm, inliers %zu of %d (%.1f %%)\n", r.fitness,
              r.inlier_rmse * 1e3, r.num_inliers, j["source_points"].get<int>(),
              100.0 * j["inlier_fraction"].get<double>());
  const nlohmann::json& t = j["times_ms"];
  std::printf("times: read %.1f + %.1f ms, prepare target %.1f ms, registration %.1f ms (",
              t["read_source"].get<double>(), t["read_target"].get<double>(),
              t["prepare_target"].get<double>(), r.total_ms());
  for (std::size_t k = 0; k < r.times.size(); ++k) {
    std::printf("%s%s %.1f", k ? ", " : "", r.times[k].stage.c_str(), r.times[k].ms);
  }
  std::printf("), write %.1f ms\nresults in %s (result.json, %s)\n",
              t["write_aligned"].get<double>(), o.out_dir.c_str(),
              run.aligned.filename().string().c_str());
  return r.converged ? 0 : 3;
}

}  // namespace twinbench
