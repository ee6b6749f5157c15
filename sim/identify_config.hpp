#pragma once
// The configuration of `twinbench identify` (YAML; every key, unit and default in
// scenarios/README.md, "Identification configs"): the robot's URDF, the measurement log,
// the measured frames, the base guess, the noise, what loads the joints, the ladder of
// models, priors, cross-validation and the fit's settings. Parsed strictly: an unknown
// key, a wrong type or a value out of range is a YamlError naming the file and key.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/identification/tree_identification.hpp"
#include "sim/yaml_reader.hpp"

namespace twinbench {

struct IdentifyFrameConfig {
  std::string name;  ///< as in the log's columns
  std::string link;  ///< the URDF link it is fixed in
  bool pose = false;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  ///< the starting T_link_frame
};

/// One group of a rung and, for a joint group, the joints named (empty: all it applies to).
struct GroupConfig {
  TreeGroup group = TreeGroup::kBase;
  std::vector<std::string> joints;
  std::string key;  ///< its key path, for messages (ladder[2].add[0])
};

struct RungConfig {
  std::string name;
  std::vector<GroupConfig> add;
  std::string key;
};

struct IdentifyConfig {
  std::string path;        ///< the config file
  std::string urdf_path;   ///< resolved against the config's folder
  std::string log_path;    ///< "" when the config names none (then --log must)
  std::string truth_path;  ///< optional sidecar with the true parameters ("" none)
  std::vector<IdentifyFrameConfig> frames;
  std::optional<Eigen::Isometry3d> base_guess;  ///< T_tracker_root; nullopt: from the data
  TorqueSource torques = TorqueSource::kGravity;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< root frame
  std::string payload_link;                                    ///< "" none
  double payload_mass = 0.0;
  Eigen::Vector3d payload_com = Eigen::Vector3d::Zero();
  /// Empty: the standard ladder (base and frames; + joint offsets; + geometry: dh where the
  /// origins are modified DH rows, origins elsewhere; + compliance).
  std::vector<RungConfig> ladder;
  std::vector<std::pair<TreeGroup, GroupPrior>> priors;
  /// The fit: sigmas 0.2 mm / 0.1 deg (noise: fixed), Huber 3 sigmas, no outlier rounds,
  /// 5 folds, seed 1.
  TreeIdentificationSettings settings = [] {
    TreeIdentificationSettings s;
    s.sigma_t = 0.2e-3;
    s.sigma_rot = 0.1 * M_PI / 180.0;
    s.folds = 5;
    s.seed = 1;
    s.threads = 2;
    return s;
  }();
};

/// Reads and checks a config. Throws YamlError naming the file, the key and the problem.
IdentifyConfig LoadIdentifyConfig(const std::string& path);

}  // namespace twinbench
