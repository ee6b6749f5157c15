// Recorded datasets (tools/engine/dataset.hpp).
#include "tools/engine/dataset.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/kinematics/robot_errors.hpp"
#include "core/kinematics/robot_from_tree.hpp"
#include "sim/twin.hpp"
#include "sim/urdf_kinematics.hpp"
#include "sim/urdf_tree.hpp"
#include "sim/yaml_reader.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/image_io.hpp"
#include "tools/outputs.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "twinbench.dataset/1";
constexpr const char* kJointsSchema = "twinbench.dataset_joints/1";
constexpr const char* kTrackerSchema = "twinbench.dataset_tracker/1";
constexpr const char* kTruthSchema = "twinbench.dataset_truth/1";

std::string G17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + G17(v[k]);
  return s + "]";
}

std::vector<double> MatrixValues(const Eigen::Isometry3d& T) {
  std::vector<double> v;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) v.push_back(T.matrix()(r, c));
  }
  return v;
}

// A pose from 16 row-major numbers whose rotation part is orthonormal.
std::optional<std::string> PoseFromValues(const std::vector<double>& v, Eigen::Isometry3d* T) {
  if (v.size() != 16) return "expected 16 numbers (a row-major 4x4 matrix)";
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
  }
  if (!m.allFinite()) return "expected finite numbers";
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) return "last row not 0 0 0 1";
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    return "its rotation is not orthonormal";
  }
  T->matrix() = m;
  return std::nullopt;
}

nlohmann::json PoseOut(const Eigen::Isometry3d& T) { return {{"matrix", MatrixValues(T)}}; }

Eigen::Isometry3d PoseIn(const JsonIn& j) {
  j.OnlyKeys({"matrix"});
  std::vector<double> v;
  for (const JsonIn& e : j.At("matrix").Array()) v.push_back(e.Number());
  Eigen::Isometry3d T;
  if (const auto problem = PoseFromValues(v, &T)) j.At("matrix").Fail(*problem);
  return T;
}

Eigen::Isometry3d PoseIn(const Field& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (f.node().IsMap() && f.node()["matrix"]) {
    f.ReadMap([&](MapReader& m) {
      const Field mf = m.Required("matrix");
      std::vector<double> v;
      for (const Field& e : mf.List()) v.push_back(e.Number(AbsAtMost(1e9)));
      if (const auto problem = PoseFromValues(v, &T)) mf.Fail(*problem);
    });
    return T;
  }
  return ReadPose(f, "xyz_m", 1.0, {AbsAtMost(1e3), AbsAtMost(1e3), AbsAtMost(1e3)},
                  Closed(-180, 180), true);
}

std::string CameraYaml(const DatasetCamera& c) {
  return "{fx: " + G17(c.intrinsics.fx) + ", fy: " + G17(c.intrinsics.fy) +
         ", cx: " + G17(c.intrinsics.cx) + ", cy: " + G17(c.intrinsics.cy) +
         ", distortion_model: " + c.distortion_model + ", distortion: " + List(c.distortion) + "}";
}

DatasetCamera ReadCamera(const Field& f, int width, int height) {
  DatasetCamera c;
  c.intrinsics.width = width;
  c.intrinsics.height = height;
  f.ReadMap([&](MapReader& m) {
    c.intrinsics.fx = m.Required("fx").Number(OpenClosed(0, 1e6));
    c.intrinsics.fy = m.Required("fy").Number(OpenClosed(0, 1e6));
    c.intrinsics.cx = m.Required("cx").Number(Closed(-1e5, 1e5));
    c.intrinsics.cy = m.Required("cy").Number(Closed(-1e5, 1e5));
    if (const auto model = m.Optional("distortion_model")) {
      c.distortion_model = model->String();
      if (c.distortion_model != "none" && c.distortion_model != "plumb_bob" &&
          c.distortion_model != "rational") {
        model->Fail("expected none, plumb_bob or rational, got " + model->Describe());
      }
    }
    if (const auto d = m.Optional("distortion")) {
      for (const Field& e : d->List()) c.distortion.push_back(e.Number(AbsAtMost(1e6)));
      const std::size_t want = c.distortion_model == "plumb_bob"  ? 5
                               : c.distortion_model == "rational" ? 8
                                                                  : 0;
      if (c.distortion.size() != want && !(want == 0 && c.distortion.empty())) {
        d->Fail("expected " + std::to_string(want) + " coefficients for " + c.distortion_model +
                ", got " + std::to_string(c.distortion.size()));
      }
    } else if (c.distortion_model != "none") {
      m.Required("distortion");
    }
  });
  return c;
}

// image_size and cameras (dataset.yaml's, a camera file's).
void ReadRig(MapReader& m, DatasetInfo& info) {
  const Eigen::Vector2d size = m.Required("image_size").Numbers<2>(Closed(1, 20000));
  const int width = static_cast<int>(size[0]), height = static_cast<int>(size[1]);
  m.Required("cameras").ReadMap([&](MapReader& c) {
    info.left = ReadCamera(c.Required("left"), width, height);
    info.right = ReadCamera(c.Required("right"), width, height);
    info.T_left_right = PoseIn(c.Required("right_in_left"));
    if (const auto r = c.Optional("rectified")) info.rectified = r->Bool();
  });
}

// The folder name of a pose's sample, and back.
std::string SampleName(int pose) {
  char b[32];
  std::snprintf(b, sizeof b, "pose_%05d", pose);
  return b;
}

std::optional<int> PoseOfName(const std::string& name) {
  if (name.size() < 6 || name.rfind("pose_", 0) != 0) return std::nullopt;
  int v = 0;
  for (std::size_t k = 5; k < name.size(); ++k) {
    if (!std::isdigit(static_cast<unsigned char>(name[k]))) return std::nullopt;
    v = 10 * v + (name[k] - '0');
    if (v > 100000000) return std::nullopt;
  }
  return v;
}

// Joint values by name for the dataset's roles (rad, or Nm for torques).
nlohmann::json Named(const std::vector<std::string>& names, const ArmVector& v) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < kArmDof; ++k) j[names[k]] = v[k];
  return j;
}

ArmVector ReadNamed(const JsonIn& j, const std::vector<std::string>& names,
                    const std::string& what) {
  ArmVector v;
  std::vector<const char*> keys;
  for (const std::string& n : names) keys.push_back(n.c_str());
  for (const auto& [key, value] : j.Members()) {
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      value.Fail("'" + key + "' is no " + what +
                 " joint of the dataset's robot (robot.arm_joints)");
    }
  }
  for (int k = 0; k < kArmDof; ++k) {
    const std::optional<JsonIn> e = j.Find(names[k]);
    if (!e) j.Fail("no value for the joint '" + names[k] + "'");
    v[k] = e->Number();
    if (!std::isfinite(v[k])) e->Fail("expected a finite number");
  }
  return v;
}

nlohmann::json CommandedJson(const DatasetInfo& info, const RobotConfiguration& c) {
  nlohmann::json j = Named(info.arm_joints, c.arm);
  j[info.torso_joint] = c.torso_yaw;
  j[info.head_joints[0]] = c.head[0];
  j[info.head_joints[1]] = c.head[1];
  return j;
}

RobotConfiguration ReadCommanded(const DatasetInfo& info, const JsonIn& j) {
  RobotConfiguration c;
  std::vector<std::string> all = info.arm_joints;
  all.push_back(info.torso_joint);
  all.insert(all.end(), info.head_joints.begin(), info.head_joints.end());
  for (const auto& [key, value] : j.Members()) {
    if (std::find(all.begin(), all.end(), key) == all.end()) {
      value.Fail("'" + key + "' is no joint of the dataset's robot (robot.*_joints)");
    }
  }
  auto get = [&](const std::string& name) {
    const std::optional<JsonIn> e = j.Find(name);
    if (!e) j.Fail("no value for the joint '" + name + "'");
    const double v = e->Number();
    if (!std::isfinite(v)) e->Fail("expected a finite number");
    return v;
  };
  for (int k = 0; k < kArmDof; ++k) c.arm[k] = get(info.arm_joints[k]);
  c.torso_yaw = get(info.torso_joint);
  c.head = Eigen::Vector2d(get(info.head_joints[0]), get(info.head_joints[1]));
  return c;
}

// What the robot makes of its measurements: theta_nom = delta + tau / K_nom (Eq. 4.6) with
// the commanded head and torso, and its FK (as Twin::Hold does).
void NominalSide(const RobotKinematics& nominal, const ArmVector& k_nominal, HeldPose& h) {
  h.nominal_estimate = h.commanded;
  h.nominal_estimate.arm =
      FlexibleJointLinkAngles(h.measured_motor_angles, h.measured_torques, k_nominal);
  const RobotFrames fk = ComputeFrames(nominal, h.nominal_estimate);
  h.T_world_tcp_fk = fk.T_world_tcp;
  h.T_world_sensor_fk = fk.T_world_sensor;
  h.T_sensor_tcp_fk = fk.T_sensor_tcp;
}

cv::Mat ReadImage(const fs::path& path, const DatasetInfo& info, const std::string& where) {
  if (!fs::exists(path)) throw DatasetError(where + ": " + path.filename().string() + ": missing");
  cv::Mat raw;
  try {
    raw = ReadImageFile(path.string());
  } catch (const ImageFileError& e) {
    throw DatasetError(where + ": " + path.filename().string() + ": " + e.detail());
  }
  if (raw.cols != info.left.intrinsics.width || raw.rows != info.left.intrinsics.height) {
    throw DatasetError(where + ": " + path.filename().string() + ": " + std::to_string(raw.cols) +
                       "x" + std::to_string(raw.rows) + " pixels, but the declared image_size is " +
                       std::to_string(info.left.intrinsics.width) + "x" +
                       std::to_string(info.left.intrinsics.height));
  }
  cv::Mat eight;
  if (raw.depth() == CV_16U) {
    raw.convertTo(eight, CV_8U, 1.0 / 257.0);
  } else if (raw.depth() == CV_8U) {
    eight = raw;
  } else {
    throw DatasetError(where + ": " + path.filename().string() +
                       ": expected an 8- or 16-bit image");
  }
  cv::Mat rgb;
  switch (eight.channels()) {
    case 1:
      cv::cvtColor(eight, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 3:
      cv::cvtColor(eight, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(eight, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      throw DatasetError(where + ": " + path.filename().string() +
                         ": expected 1, 3 or 4 channels, got " + std::to_string(eight.channels()));
  }
  return rgb;
}

std::string FrameName(const char* side, int frame) {
  return std::string(side) + (frame == 0 ? "" : "_" + std::to_string(frame)) + ".png";
}

nlohmann::json ReadJsonFile(const fs::path& path, const std::string& where) {
  if (!fs::exists(path)) throw DatasetError(where + ": " + path.filename().string() + ": missing");
  try {
    return ParseJsonFile(path.string());
  } catch (const RecordError& e) {
    throw DatasetError(where + ": " + e.what());
  }
}

}  // namespace

DatasetInfo TwinDatasetInfo(const CampaignContext& context, const fs::path& dir,
                            const std::string& source) {
  const CampaignSettings& settings = context.settings;
  const VerificationConfig& vc = settings.verification();
  DatasetInfo info;
  info.dir = dir;
  info.source = source;
  info.scenario = fs::absolute(settings.scenario.path).lexically_normal().string();
  {
    const Twin twin = MakeTwin(settings.scenario);
    info.left.intrinsics = info.right.intrinsics = StereoIntrinsicsOf(twin.model());
    info.T_left_right.translation() = Eigen::Vector3d(twin.true_kinematics().baseline, 0, 0);
  }
  info.urdf = fs::absolute(settings.scenario.urdf_path).lexically_normal().string();
  info.stiffness_nominal = settings.scenario.stiffness.k_nominal;
  info.hand_model =
      fs::absolute(settings.model_dir /
                   (vc.target == RegistrationTarget::kDesign ? "design_tcp.pcd" : "model_tcp.pcd"))
          .lexically_normal()
          .string();
  info.frames_per_sample = vc.frames_per_pose;
  if (context.tracker) {
    info.tracker_calibration.emplace(context.tracker->T_headtarget_J,
                                     context.tracker->T_handtarget_tcp);
  }
  return info;
}

fs::path SampleDir(const DatasetInfo& info, int pose) {
  return info.dir / "samples" / SampleName(pose);
}

void WriteDatasetInfo(const DatasetInfo& info) {
  fs::create_directories(info.dir / "samples");
  std::ostringstream y;
  y << "# A twinbench dataset (README \"Datasets\"): angles in rad, lengths in m, torques in Nm;\n"
       "# poses as row-major 4x4 matrices.\n"
    << "format: " << kFormat << "\n"
    << "source: \"" << info.source << "\"\n";
  if (!info.scenario.empty()) y << "scenario: \"" << info.scenario << "\"\n";
  y << "image_size: [" << info.left.intrinsics.width << ", " << info.left.intrinsics.height << "]\n"
    << "cameras:\n  left: " << CameraYaml(info.left) << "\n  right: " << CameraYaml(info.right)
    << "\n  right_in_left: {matrix: " << List(MatrixValues(info.T_left_right)) << "}\n"
    << "  rectified: " << (info.rectified ? "true" : "false") << "\n"
    << "robot:\n  urdf: \"" << info.urdf << "\"\n  camera_link: " << info.camera_link
    << "\n  tcp_link: " << info.tcp_link << "\n  torso_joint: " << info.torso_joint
    << "\n  head_joints: [" << info.head_joints[0] << ", " << info.head_joints[1]
    << "]\n  arm_joints: [";
  for (int k = 0; k < kArmDof; ++k) y << (k ? ", " : "") << info.arm_joints[k];
  y << "]\n  stiffness_nominal_nm_per_rad: "
    << List(std::vector<double>(info.stiffness_nominal.data(),
                                info.stiffness_nominal.data() + kArmDof))
    << "\n";
  if (!info.hand_model.empty()) y << "hand:\n  model: \"" << info.hand_model << "\"\n";
  y << "frames_per_sample: " << info.frames_per_sample << "\n";
  if (info.tracker_calibration) {
    y << "tracker:\n  T_headtarget_J: {matrix: "
      << List(MatrixValues(info.tracker_calibration->first))
      << "}\n  T_handtarget_tcp: {matrix: " << List(MatrixValues(info.tracker_calibration->second))
      << "}\n";
  }
  WriteFileAtomically(info.dir / "dataset.yaml", y.str());
}

DatasetInfo ReadDatasetInfo(const fs::path& dir) {
  DatasetInfo info;
  info.dir = dir;
  const std::string file = (dir / "dataset.yaml").string();
  if (!fs::is_directory(dir)) throw DatasetError(dir.string() + ": no such dataset folder");
  if (!fs::exists(file))
    throw DatasetError(file + ": missing (a dataset folder holds dataset.yaml)");
  try {
    const Field root(file, LoadYamlDocument(file), "");
    root.ReadMap([&](MapReader& m) {
      const Field format = m.Required("format");
      if (format.String() != kFormat) format.Fail(std::string("expected ") + kFormat);
      if (const auto s = m.Optional("source")) info.source = s->String();
      if (const auto s = m.Optional("scenario")) info.scenario = s->String();
      ReadRig(m, info);
      m.Required("robot").ReadMap([&](MapReader& r) {
        info.urdf = ExistingFile(r.Required("urdf"));
        if (const auto f = r.Optional("camera_link")) info.camera_link = f->String();
        if (const auto f = r.Optional("tcp_link")) info.tcp_link = f->String();
        if (const auto f = r.Optional("torso_joint")) info.torso_joint = f->String();
        if (const auto f = r.Optional("head_joints")) {
          info.head_joints.clear();
          for (const Field& e : f->List()) info.head_joints.push_back(e.String());
          if (info.head_joints.size() != 2) f->Fail("expected 2 joints (pan, tilt)");
        }
        if (const auto f = r.Optional("arm_joints")) {
          info.arm_joints.clear();
          for (const Field& e : f->List()) info.arm_joints.push_back(e.String());
          if (info.arm_joints.size() != kArmDof) f->Fail("expected 7 joints");
        }
        const Field k = r.Required("stiffness_nominal_nm_per_rad");
        info.stiffness_nominal = k.Numbers<kArmDof>(Closed(1, 1e9));
      });
      if (const auto h = m.Optional("hand")) {
        h->ReadMap([&](MapReader& hm) { info.hand_model = ExistingFile(hm.Required("model")); });
      }
      if (const auto f = m.Optional("frames_per_sample")) info.frames_per_sample = f->Int(1, 1000);
      if (const auto t = m.Optional("tracker")) {
        t->ReadMap([&](MapReader& tm) {
          info.tracker_calibration.emplace(PoseIn(tm.Required("T_headtarget_J")),
                                           PoseIn(tm.Required("T_handtarget_tcp")));
        });
      }
    });
  } catch (const YamlError& e) {
    throw DatasetError(e.what());
  }
  const fs::path samples = dir / "samples";
  if (!fs::is_directory(samples)) throw DatasetError(samples.string() + ": missing");
  for (const auto& e : fs::directory_iterator(samples)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos) continue;
    const std::optional<int> pose = e.is_directory() ? PoseOfName(name) : std::nullopt;
    if (!pose) {
      throw DatasetError(e.path().string() + ": not a sample (samples/ holds folders pose_NNNNN)");
    }
    info.poses.push_back(*pose);
  }
  std::sort(info.poses.begin(), info.poses.end());
  if (info.poses.empty()) throw DatasetError(samples.string() + ": no sample");
  return info;
}

void WriteDatasetSample(const DatasetInfo& info, const PoseAcquisition& a, bool truth) {
  // Written under a temporary name and renamed: a sample folder is always whole.
  const fs::path final_dir = SampleDir(info, a.pose);
  const fs::path dir = final_dir.string() + ".tmp";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    WriteRgbPng((dir / FrameName("left", static_cast<int>(f))).string(),
                a.frames[f].frame.left_rgb);
    WriteRgbPng((dir / FrameName("right", static_cast<int>(f))).string(),
                a.frames[f].frame.right_rgb);
  }
  const HeldPose& h = a.frames.front().held;
  nlohmann::json j;
  j["schema"] = kJointsSchema;
  j["pose"] = a.pose;
  j["frames"] = a.frames.size();
  j["commanded"] = CommandedJson(info, h.commanded);
  j["measured"] = Named(info.arm_joints, h.measured_motor_angles);
  j["torques_nm"] = Named(info.arm_joints, h.measured_torques);
  j["payload_kg"] = a.payload;
  j["T_sensor_tcp_commanded"] = PoseOut(a.T_sensor_tcp_commanded);
  if (a.design_candidate) j["design_candidate"] = *a.design_candidate;
  // Plain writes: the sample's folder is renamed into place when whole.
  WriteJson((dir / "joints.json").string(), j);
  if (a.tracker) {
    const TrackerErrorSample& t = *a.tracker;
    nlohmann::json tj;
    tj["schema"] = kTrackerSchema;
    tj["seen"] = t.targets.ok;
    tj["head_cameras"] = t.targets.head_cameras;
    tj["hand_cameras"] = t.targets.hand_cameras;
    if (t.targets.ok) {
      tj["head_target"] = PoseOut(t.targets.T_art_headtarget);
      tj["hand_target"] = PoseOut(t.targets.T_art_handtarget);
    }
    // The robot's own reading at the tracker's measurement.
    tj["joints"] = {{"commanded", CommandedJson(info, t.held.commanded)},
                    {"measured", Named(info.arm_joints, t.held.measured_motor_angles)},
                    {"torques_nm", Named(info.arm_joints, t.held.measured_torques)}};
    WriteJson((dir / "tracker.json").string(), tj);
  }
  if (truth) {
    nlohmann::json tr;
    tr["schema"] = kTruthSchema;
    tr["true_link_rad"] = Named(info.arm_joints, h.truth.arm);
    tr["T_sensor_tcp_true"] = PoseOut(h.T_sensor_tcp_true);
    if (a.tracker && a.tracker->T_J_tcp_true) {
      tr["tracker_T_J_tcp_true"] = PoseOut(*a.tracker->T_J_tcp_true);
    }
    WriteJson((dir / "truth.json").string(), tr);
  }
  fs::remove_all(final_dir);
  fs::rename(dir, final_dir);
}

RobotKinematics DatasetNominal(const DatasetInfo& info) {
  const std::string where = (info.dir / "dataset.yaml").string() + ": robot: ";
  RobotRoles roles;
  roles.torso_joint = info.torso_joint;
  std::copy(info.head_joints.begin(), info.head_joints.end(), roles.head_joints.begin());
  std::copy(info.arm_joints.begin(), info.arm_joints.end(), roles.arm_joints.begin());
  roles.camera_link = info.camera_link;
  roles.tcp_link = info.tcp_link;
  RobotKinematics kin;
  try {
    kin = RobotKinematicsFromTree(LoadUrdfTree(info.urdf), roles,
                                  info.T_left_right.translation().x());
  } catch (const UrdfError& e) {
    throw DatasetError(where + e.what());
  } catch (const std::invalid_argument& e) {
    throw DatasetError(where + info.urdf + ": " + e.what() +
                       " (the bench's robot: a torso joint, a pan-tilt head carrying the camera "
                       "and a 7-joint arm carrying the TCP, each joint a modified DH row)");
  }
  // The twin's URDF: the model the live twin uses, to the last bit (the rows read back from
  // its origins agree to ~1e-16, not exactly).
  const RobotRoles twin;
  if (roles.torso_joint == twin.torso_joint && roles.head_joints == twin.head_joints &&
      roles.arm_joints == twin.arm_joints && roles.camera_link == twin.camera_link &&
      roles.tcp_link == twin.tcp_link) {
    try {
      const RobotKinematics exact = NominalKinematicsFromUrdf(UrdfKinematics::Load(info.urdf));
      const RobotConfiguration zero;
      if ((ComputeFrames(exact, zero).T_sensor_tcp.matrix() -
           ComputeFrames(kin, zero).T_sensor_tcp.matrix())
              .cwiseAbs()
              .maxCoeff() < 1e-9) {
        return exact;
      }
    } catch (const std::runtime_error&) {
      // Not the twin's DH table: another robot with the twin's names.
    }
  }
  return kin;
}

void UseDatasetRobot(const DatasetInfo& info, Scenario& scenario,
                     std::optional<RobotKinematics>& robot) {
  robot = DatasetNominal(info);
  scenario.urdf_path = info.urdf;
  scenario.stiffness.k_nominal = info.stiffness_nominal;
}

std::optional<StereoRectification> DatasetRectification(const DatasetInfo& info) {
  if (info.rectified && info.left.distortion.empty() && info.right.distortion.empty()) {
    return std::nullopt;
  }
  try {
    return MakeStereoRectification({info.left.intrinsics, info.left.distortion},
                                   {info.right.intrinsics, info.right.distortion},
                                   info.T_left_right);
  } catch (const std::invalid_argument& e) {
    throw DatasetError((info.dir / "dataset.yaml").string() + ": cameras: " + e.what());
  }
}

RectificationCheck CheckDatasetRectification(const DatasetInfo& info,
                                             const StereoRectification& rectification) {
  RectificationCheck c;
  c.pose = info.poses.front();
  const fs::path dir = SampleDir(info, c.pose);
  const std::string where = info.dir.string() + ": sample " + SampleName(c.pose);
  const cv::Mat left = ReadImage(dir / FrameName("left", 0), info, where);
  const cv::Mat right = ReadImage(dir / FrameName("right", 0), info, where);
  c.before = MeasureRectification(left, right);
  cv::Mat l, r;
  Rectify(rectification, left, right, &l, &r);
  c.after = MeasureRectification(l, r);
  return c;
}

namespace {

PoseAcquisition ReadSample(const DatasetInfo& info, int pose, const RobotKinematics& nominal,
                           bool* has_truth, const StereoRectification* rectification,
                           bool read_images);

}  // namespace

PoseAcquisition ReadDatasetSample(const DatasetInfo& info, int pose, const RobotKinematics& nominal,
                                  bool* has_truth, const StereoRectification* rectification) {
  return ReadSample(info, pose, nominal, has_truth, rectification, true);
}

DatasetCheck CheckDatasetSamples(DatasetInfo& info, const RobotKinematics& nominal, bool skip_bad) {
  DatasetCheck check;
  std::vector<int> kept;
  for (int pose : info.poses) {
    bool truth = false;
    if (!skip_bad) {
      ReadSample(info, pose, nominal, &truth, nullptr, false);
    } else {
      try {
        ReadSample(info, pose, nominal, &truth, nullptr, true);
      } catch (const DatasetError& e) {
        check.skipped.push_back({pose, e.what()});
        continue;
      }
    }
    kept.push_back(pose);
    check.with_truth += truth;
  }
  if (kept.empty()) {
    throw DatasetError(info.dir.string() + ": every one of its " +
                       std::to_string(info.poses.size()) +
                       " samples is bad (the first: " + check.skipped.front().reason + ")");
  }
  info.poses = kept;
  return check;
}

namespace {

PoseAcquisition ReadSample(const DatasetInfo& info, int pose, const RobotKinematics& nominal,
                           bool* has_truth, const StereoRectification* rectification,
                           bool read_images) {
  const fs::path dir = SampleDir(info, pose);
  const std::string where = info.dir.string() + ": sample " + SampleName(pose);
  PoseAcquisition a;
  a.pose = pose;
  HeldPose h;
  try {
    const fs::path jf = dir / "joints.json";
    const nlohmann::json jd = ReadJsonFile(jf, where);
    const JsonIn j(jd, where + ": joints.json");
    j.OnlyKeys({"schema", "pose", "frames", "timestamp_s", "commanded", "measured", "torques_nm",
                "payload_kg", "T_sensor_tcp_commanded", "design_candidate"});
    if (j.At("schema").String() != kJointsSchema)
      j.At("schema").Fail(std::string("expected ") + kJointsSchema);
    if (j.At("pose").Int() != pose)
      j.At("pose").Fail("is not the folder's pose " + std::to_string(pose));
    const int frames = j.At("frames").Int();
    if (frames < 1 || frames > 1000) j.At("frames").Fail("expected 1 to 1000 frames");
    h.commanded = ReadCommanded(info, j.At("commanded"));
    h.measured_motor_angles = ReadNamed(j.At("measured"), info.arm_joints, "arm");
    h.measured_torques = ReadNamed(j.At("torques_nm"), info.arm_joints, "arm");
    if (const auto p = j.Find("payload_kg")) a.payload = p->Number();
    if (const auto t = j.Find("T_sensor_tcp_commanded")) a.T_sensor_tcp_commanded = PoseIn(*t);
    if (const auto d = j.Find("design_candidate")) a.design_candidate = d->Int();
    NominalSide(nominal, info.stiffness_nominal, h);
    // The truth, when the sample has it (the twin).
    const fs::path tf = dir / "truth.json";
    const bool truth = fs::exists(tf);
    if (has_truth) *has_truth = truth;
    a.truth = truth;
    std::optional<Eigen::Isometry3d> T_J_tcp_true;
    if (truth) {
      const nlohmann::json td = ReadJsonFile(tf, where);
      const JsonIn t(td, where + ": truth.json");
      t.OnlyKeys({"schema", "true_link_rad", "T_sensor_tcp_true", "tracker_T_J_tcp_true"});
      if (t.At("schema").String() != kTruthSchema)
        t.At("schema").Fail(std::string("expected ") + kTruthSchema);
      h.truth = h.commanded;
      h.truth.arm = ReadNamed(t.At("true_link_rad"), info.arm_joints, "arm");
      h.T_sensor_tcp_true = PoseIn(t.At("T_sensor_tcp_true"));
      h.tcp_error_sensor = ComputePoseError(h.T_sensor_tcp_true, h.T_sensor_tcp_fk);
      if (const auto tt = t.Find("tracker_T_J_tcp_true")) T_J_tcp_true = PoseIn(*tt);
    } else {
      // Not known: NaN throughout, never written (PoseRecord::truth).
      h.truth = h.commanded;
      h.truth.arm.setConstant(NAN);
      h.T_sensor_tcp_true.matrix().setConstant(NAN);
      h.tcp_error_sensor = ComputePoseError(h.T_sensor_tcp_true, h.T_sensor_tcp_fk);
    }
    // The frames.
    HandView view;
    view.camera = info.left.intrinsics;
    view.baseline = info.T_left_right.translation().x();
    view.held = h;
    if (rectification) {
      view.camera = rectification->camera;
      view.baseline = rectification->baseline;
      view.R_rect_sensor = rectification->R_rect_sensor;
    }
    for (int f = 0; f < frames && !read_images; ++f) {
      for (const char* side : {"left", "right"}) {
        if (!fs::exists(dir / FrameName(side, f))) {
          throw DatasetError(where + ": " + FrameName(side, f) + ": missing");
        }
      }
    }
    for (int f = 0; f < frames && read_images; ++f) {
      const cv::Mat left = ReadImage(dir / FrameName("left", f), info, where);
      const cv::Mat right = ReadImage(dir / FrameName("right", f), info, where);
      if (rectification) {
        view.frame.left_rgb = cv::Mat();
        view.frame.right_rgb = cv::Mat();
        Rectify(*rectification, left, right, &view.frame.left_rgb, &view.frame.right_rgb);
      } else {
        view.frame.left_rgb = left;
        view.frame.right_rgb = right;
      }
      a.frames.push_back(view);
    }
    // The tracker.
    const fs::path kf = dir / "tracker.json";
    if (info.tracker_calibration && fs::exists(kf)) {
      const nlohmann::json kd = ReadJsonFile(kf, where);
      const JsonIn k(kd, where + ": tracker.json");
      k.OnlyKeys({"schema", "seen", "head_cameras", "hand_cameras", "head_target", "hand_target",
                  "joints", "timestamp_s"});
      if (k.At("schema").String() != kTrackerSchema)
        k.At("schema").Fail(std::string("expected ") + kTrackerSchema);
      TrackerTargets targets;
      targets.ok = k.At("seen").Bool();
      targets.head_cameras = k.At("head_cameras").Int();
      targets.hand_cameras = k.At("hand_cameras").Int();
      if (targets.ok) {
        targets.T_art_headtarget = PoseIn(k.At("head_target"));
        targets.T_art_handtarget = PoseIn(k.At("hand_target"));
      }
      HeldPose th;
      const JsonIn kj = k.At("joints");
      kj.OnlyKeys({"commanded", "measured", "torques_nm"});
      th.commanded = ReadCommanded(info, kj.At("commanded"));
      th.measured_motor_angles = ReadNamed(kj.At("measured"), info.arm_joints, "arm");
      th.measured_torques = ReadNamed(kj.At("torques_nm"), info.arm_joints, "arm");
      NominalSide(nominal, info.stiffness_nominal, th);
      a.tracker = TcpErrorFromTargets(targets, info.tracker_calibration->first,
                                      info.tracker_calibration->second, nominal,
                                      th.nominal_estimate, T_J_tcp_true);
      a.tracker->held = th;
    }
  } catch (const RecordError& e) {
    throw DatasetError(e.what());
  }
  return a;
}

}  // namespace

namespace {

class DatasetSource : public PoseSource {
 public:
  explicit DatasetSource(const DatasetInfo& info)
      : info_(info), nominal_(DatasetNominal(info)), rectification_(DatasetRectification(info)) {}
  PoseAcquisition Acquire(int pose, int* /*unreachable_draws*/) override {
    return ReadDatasetSample(info_, pose, nominal_, nullptr,
                             rectification_ ? &*rectification_ : nullptr);
  }
  const RobotKinematics& Nominal() const override { return nominal_; }

 private:
  const DatasetInfo& info_;
  const RobotKinematics nominal_;
  const std::optional<StereoRectification> rectification_;
};

}  // namespace

DatasetInfo ReadCameraFile(const fs::path& file) {
  DatasetInfo info;
  info.dir = file.parent_path();
  if (!fs::is_regular_file(file)) throw DatasetError(file.string() + ": no such camera file");
  try {
    const std::string name = file.string();
    const Field root(name, LoadYamlDocument(name), "");
    root.ReadMap([&](MapReader& m) { ReadRig(m, info); });
  } catch (const YamlError& e) {
    throw DatasetError(e.what());
  }
  if (!(info.T_left_right.translation().x() > 0.0)) {
    throw DatasetError(file.string() +
                       ": cameras.right_in_left: the right camera must lie along "
                       "the left camera's +x (a positive baseline)");
  }
  return info;
}

cv::Mat ReadRigImage(const fs::path& path, const DatasetInfo& rig) {
  return ReadImage(path, rig, path.parent_path().string());
}

PoseSourceFactory DatasetSources(const DatasetInfo& info) {
  return [&info] { return std::make_unique<DatasetSource>(info); };
}

}  // namespace twinbench
