#pragma once
// The verbs on a user's own files (README "Verbs on your own files"): register two point
// clouds, the perception chain on a stereo pair, the tracker target calibration on a
// recording. Each reads ordinary files, takes the scenario's settings keys, writes JSON
// beside what it prints; bad input exits with 2 (InputError, CloudFileError, ScenarioError).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/registration/registration_result.hpp"

namespace twinbench {

/// A value given on the command line that cannot be used. Exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RegisterOptions {
  std::string source, target;
  /// fk-icp, sift, fpfh, shot, cshot (the thesis's methods: a coarse stage, then the fine
  /// one), or point-to-point, point-to-plane, gicp (the fine stage alone with that residual).
  std::string method = "fk-icp";
  std::vector<double> init;  ///< empty, 16 (a 4x4 matrix, row-major) or 6 (x y z m, r p y deg)
  std::string config;        ///< a YAML file with `registration:` (LoadCoreSettings)
  std::string out_dir = "out/register";
  int threads = 0;  ///< the fine stage's; 0 = the machine's cores
};
/// One registration of two files: what RegisterFiles wrote (result.json's content, the
/// aligned source) and the library call's result.
struct RegisterRun {
  nlohmann::json json;  ///< result.json
  RegistrationResult registration;
  std::filesystem::path aligned;    ///< the aligned source's file
  std::vector<std::string> inputs;  ///< a line per input cloud: points, format, left out
};
/// Two clouds in memory registered as the register verb does (the Python module's
/// `register`): `method` as RegisterOptions::method, `init` as RegisterOptions::init, the
/// settings' registration block (`config` empty: the defaults), `threads` the fine stage's
/// (0: the machine's cores). Throws InputError for a bad method or guess, ScenarioError for a
/// bad config, std::invalid_argument for a cloud with too few or non-finite points.
struct CloudRegistration {
  RegistrationResult result;
  Eigen::Isometry3d init = Eigen::Isometry3d::Identity();
  std::string fine_residual;  ///< the fine stage's residual, as written in scenarios
  double prepare_ms = 0.0;    ///< the target's search structure (and normals) made
};
CloudRegistration RegisterClouds(const PointCloud& source, const PointCloud& target,
                                 const std::string& method, const std::vector<double>& init,
                                 const std::string& config, int threads);

/// Reads SOURCE and TARGET, registers, writes result.json (the transform target <- source
/// as 4x4 and xyz / rpy, fitness, RMSE, inlier fraction, iterations, convergence, stage and
/// file times) and the aligned source. Throws InputError, CloudFileError, ScenarioError.
RegisterRun RegisterFiles(const RegisterOptions& options);
/// RegisterFiles, printed. Exit 0 converged, 3 not.
int RunRegister(const RegisterOptions& options);

struct StereoOptions {
  std::string left, right;  ///< the pair's images (8- or 16-bit, grey or colour)
  std::string camera;       ///< the camera file (ReadCameraFile)
  std::string config;       ///< a YAML with `perception:` (LoadCoreSettings)
  std::string out_dir = "out/stereo";
};
/// The perception chain on a user's pair: rectified first when the camera file declares
/// distortion or an unrectified rig (the rows' offsets before and after printed), the
/// disparity (perception.stereo), depth and cloud of every valid pixel in the left camera's
/// frame, then the pass-through, voxel grid and outlier removal of perception.*. Writes
/// disparity.png and depth.png (16-bit) with false-colour previews, cloud.pcd / cloud.ply
/// (every valid pixel, colours kept), cloud_filtered.pcd, stereo.json.
int RunStereo(const StereoOptions& options);

struct CalibrateTargetOptions {
  std::string log;    ///< a target calibration log (tools/calibration_log.hpp)
  std::string frame;  ///< the target's columns' name
  /// The two joints that turn, outer then inner (their angles make an N x M grid, Alg. 6).
  std::vector<std::string> joints;
  std::string inner_axis =
      "x";  ///< the inner joint's axis in the joint frame: x (a hand), y (a pan-tilt head)
  /// The CoR the frame is built on: HSE, HSA, SFE, SFA; empty: the config's (SFE).
  std::string method;
  std::string config;  ///< a YAML with `calibration:` (LoadCoreSettings)
  std::string truth;   ///< optional: target-log's truth.json, to compare with
  std::string out_dir = "out/calibrate_target";
};
/// Sec. 5.2 on a recording: the centre of rotation by HSE, HSA, SFE and SFA, the axes of
/// rotation of every circle and their spread, the joint frame (Alg. 6) and the target's
/// mounting T_target_joint with its spread over the poses; against a truth file when given.
int RunCalibrateTarget(const CalibrateTargetOptions& options);

struct TargetLogOptions {
  std::string scenario;
  std::string out_dir;  ///< empty = out/<scenario>/target_log
};
/// The twin's tracker target calibration grids (the hand's, the head's) as calibration logs,
/// with truth.json: each target's true mounting and the twin's own estimate.
int RunTargetLog(const TargetLogOptions& options);

struct FilesBenchOptions {
  std::string cloud;   ///< a point cloud file (e.g. a built hand model's model_tcp.pcd)
  int points = 50000;  ///< the clouds' size (the file's points, strided or repeated)
  int repeats = 5;     ///< timed runs (median)
  std::string out_dir = "out/bench_files";
};
/// `register` end to end (files read, registered, the aligned source written) beside the
/// same registration through the library call on clouds in memory; read and write speed of
/// every format.
int RunFilesBench(const FilesBenchOptions& options);

}  // namespace twinbench
