#include "sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;
constexpr double kMetrePerMm = 1.0e-3;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Background names as written in the YAML, one table for parsing and printing.
constexpr std::array<std::pair<Background, const char*>, 3> kBackgroundNames = {{
    {Background::kNone, "none"},
    {Background::kSemiCluttered, "semi-cluttered"},
    {Background::kCluttered, "cluttered"},
}};

// A number as written in messages: "0.05", "200", "1e7".
std::string FormatNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", x);
  std::string s(buf);
  // %g writes 1e+07; the YAML reader and a human both prefer 1e7.
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::string mantissa = s.substr(0, e);
    std::string exponent = s.substr(e + 1);
    const bool negative = !exponent.empty() && exponent[0] == '-';
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) exponent.erase(0, 1);
    while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
    s = mantissa + "e" + (negative ? "-" : "") + exponent;
  }
  return s;
}

// The accepted values of one number. NaN and infinities are never accepted.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;   ///< (lo, hi] instead of [lo, hi]
  bool zero_too = false;  ///< 0 is accepted as well, outside [lo, hi]

  bool Contains(double x) const {
    if (!std::isfinite(x)) return false;
    if (zero_too && x == 0.0) return true;
    return (lo_open ? x > lo : x >= lo) && x <= hi;
  }
  std::string Text() const {
    if (lo == -kInf && hi == kInf) return "a finite number";
    const std::string interval =
        std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
    return zero_too ? "0 or a number in " + interval : "a number in " + interval;
  }
};

Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
Range AbsAtMost(double m) { return Closed(-m, m); }
Range OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
Range ZeroOr(Range r) {
  r.zero_too = true;
  return r;
}
Range AnyFinite() { return {}; }

class MapReader;

// A YAML node and where it is (file and key path), so that every check can say so.
class Field {
 public:
  Field(const std::string& file, YAML::Node node, std::string path)
      : file_(&file), node_(std::move(node)), path_(std::move(path)) {}

  const std::string& file() const { return *file_; }
  const YAML::Node& node() const { return node_; }

  Field Child(const std::string& key, YAML::Node child) const {
    return Field(*file_, std::move(child), path_.empty() ? key : path_ + "." + key);
  }
  Field Element(std::size_t i, YAML::Node child) const {
    return Field(*file_, std::move(child), path_ + "[" + std::to_string(i) + "]");
  }

  /// Throws "<file>: <key.path>: <problem>".
  [[noreturn]] void Fail(const std::string& problem) const {
    throw ScenarioError(*file_ + ": " + (path_.empty() ? "(root)" : path_) + ": " + problem);
  }

  /// What the node holds, for "expected ..., got <this>".
  std::string Describe() const {
    switch (node_.Type()) {
      case YAML::NodeType::Null:
        return "nothing (null)";
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Scalar:
        return "'" + node_.Scalar() + "'" + (IsQuoted() ? " (a quoted string)" : "");
      default:
        return "an undefined node";
    }
  }

  double Number(const Range& range) const {
    double x = 0.0;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<double>::decode(node_, x)) {
      Fail("expected a number, got " + Describe());
    }
    if (!range.Contains(x)) Fail("expected " + range.Text() + ", got " + Describe());
    return x;
  }

  unsigned Unsigned() const {
    long long x = 0;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<long long>::decode(node_, x)) {
      Fail("expected an unsigned integer, got " + Describe());
    }
    constexpr long long kMax = std::numeric_limits<unsigned>::max();
    if (x < 0 || x > kMax) {
      Fail("expected an unsigned integer in [0, " + std::to_string(kMax) + "], got " + Describe());
    }
    return static_cast<unsigned>(x);
  }

  int Int(int lo, int hi) const {
    long long x = 0;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<long long>::decode(node_, x)) {
      Fail("expected an integer, got " + Describe());
    }
    if (x < lo || x > hi) {
      Fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           Describe());
    }
    return static_cast<int>(x);
  }

  bool Bool() const {
    bool b = false;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<bool>::decode(node_, b)) {
      Fail("expected true or false, got " + Describe());
    }
    return b;
  }

  std::string String() const {
    if (!node_.IsScalar() || node_.Scalar().empty()) {
      Fail("expected a non-empty string, got " + Describe());
    }
    return node_.Scalar();
  }

  /// A list of exactly N numbers, element i in ranges[i].
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const std::array<Range, N>& ranges) const {
    if (!node_.IsSequence()) {
      Fail("expected a list of " + std::to_string(N) + " numbers, got " + Describe());
    }
    if (node_.size() != static_cast<std::size_t>(N)) {
      Fail("expected a list of " + std::to_string(N) + " numbers, got " +
           std::to_string(node_.size()));
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = Element(i, node_[i]).Number(ranges[i]);
    return v;
  }

  /// A list of exactly N numbers, each in range.
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const Range& range) const {
    std::array<Range, N> ranges;
    ranges.fill(range);
    return Numbers<N>(ranges);
  }

  /// The elements of a list, each with its index in the path.
  std::vector<Field> List() const {
    if (!node_.IsSequence()) Fail("expected a list, got " + Describe());
    std::vector<Field> elements;
    for (std::size_t i = 0; i < node_.size(); ++i) elements.push_back(Element(i, node_[i]));
    return elements;
  }

  /// Reads a map: body(MapReader&) looks up the keys it knows, then every other key is
  /// rejected as unknown, listing the keys that body looked up.
  template <typename Body>
  void ReadMap(Body&& body) const;

 private:
  // A quoted scalar ('5' or "true") is a string, never a number or a bool.
  bool IsQuoted() const { return node_.IsScalar() && node_.Tag() == "!"; }

  const std::string* file_;
  YAML::Node node_;
  std::string path_;
};

// The keys of one YAML map, and which of them the parser has looked up.
class MapReader {
 public:
  explicit MapReader(const Field& map) : map_(map) {
    if (!map.node().IsMap()) map.Fail("expected a map, got " + map.Describe());
    for (const auto& kv : map.node()) {
      if (!kv.first.IsScalar()) {
        map.Fail("expected names as keys, got a key that is " +
                 Field(map.file(), kv.first, "").Describe());
      }
      const std::string key = kv.first.Scalar();
      for (const auto& entry : entries_) {
        if (entry.first == key) map.Child(key, kv.second).Fail("duplicate key");
      }
      entries_.emplace_back(key, kv.second);
    }
  }

  std::optional<Field> Optional(const std::string& key) {
    known_.push_back(key);
    for (const auto& entry : entries_) {
      if (entry.first == key) return map_.Child(key, entry.second);
    }
    return std::nullopt;
  }

  Field Required(const std::string& key) {
    std::optional<Field> f = Optional(key);
    if (!f) map_.Child(key, YAML::Node()).Fail("missing required key");
    return *f;
  }

  // The first key, in file order, that no lookup asked for.
  void RejectUnknownKeys() const {
    for (const auto& entry : entries_) {
      if (std::find(known_.begin(), known_.end(), entry.first) != known_.end()) continue;
      std::string allowed;
      for (const std::string& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
      map_.Child(entry.first, entry.second).Fail("unknown key; allowed keys: " + allowed);
    }
  }

 private:
  Field map_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;  ///< in file order
  std::vector<std::string> known_;                           ///< keys looked up
};

template <typename Body>
void Field::ReadMap(Body&& body) const {
  MapReader reader(*this);
  body(reader);
  reader.RejectUnknownKeys();
}

// A file named in the YAML: relative paths start at the scenario file's folder.
std::string ExistingFile(const Field& f) {
  namespace fs = std::filesystem;
  const fs::path scenario_dir = fs::absolute(fs::path(f.file())).parent_path();
  fs::path p(f.String());
  if (p.is_relative()) p = scenario_dir / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!fs::exists(p, ec)) f.Fail("file not found: " + p.string());
  if (!fs::is_regular_file(p, ec)) f.Fail("not a regular file: " + p.string());
  return p.string();
}

// {xyz_<unit>: [3], rpy_deg: [3]} as a pose in metres and radians.
Eigen::Isometry3d ReadPose(const Field& f, const std::string& xyz_key, double metre_per_unit,
                           const std::array<Range, 3>& xyz_ranges, const Range& rpy_range,
                           bool required) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
  f.ReadMap([&](MapReader& m) {
    const std::optional<Field> fx = required ? m.Required(xyz_key) : m.Optional(xyz_key);
    if (fx) xyz = fx->Numbers<3>(xyz_ranges);
    const std::optional<Field> fr = required ? m.Required("rpy_deg") : m.Optional("rpy_deg");
    if (fr) rpy_deg = fr->Numbers<3>(rpy_range);
  });
  return PoseFromXyzRpy(metre_per_unit * xyz, kRadPerDeg * rpy_deg);
}

Background ReadBackground(const Field& f) {
  const std::string name = f.String();
  std::string allowed;
  for (const auto& [background, text] : kBackgroundNames) {
    if (name == text) return background;
    allowed += (allowed.empty() ? "" : ", ") + std::string(text);
  }
  f.Fail("expected one of " + allowed + ", got " + f.Describe());
}

void ReadModel(const Field& f, Scenario& s) {
  f.ReadMap([&](MapReader& m) {
    s.mjcf_path = ExistingFile(m.Required("mjcf"));
    s.urdf_path = ExistingFile(m.Required("urdf"));
  });
}

void ReadEnvironment(const Field& f, EnvironmentConfig& env) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("background")) env.background = ReadBackground(*v);
    if (auto v = m.Optional("torso_yaw_deg")) {
      env.torso_yaw = kRadPerDeg * v->Number(Closed(-180, 180));
    }
    if (auto v = m.Optional("exposure_ms")) env.exposure_ms = v->Number(OpenClosed(0, 200));
    if (auto v = m.Optional("light_scale")) env.light_scale = v->Number(Closed(0, 5));
    if (auto v = m.Optional("shadows")) env.shadows = v->Bool();
  });
}

void ReadCameraNoise(const Field& f, CameraNoiseConfig& c) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("read_sigma")) c.read_sigma = v->Number(Closed(0, 50));
    if (auto v = m.Optional("shot_gain")) c.shot_gain = v->Number(Closed(0, 5));
  });
}

void ReadSensorNoise(const Field& f, SensorNoiseConfig& c) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("motor_angle_sigma_deg")) {
      c.motor_angle_sigma = kRadPerDeg * v->Number(Closed(0, 1));
    }
    if (auto v = m.Optional("torque_sigma_nm")) c.torque_sigma = v->Number(Closed(0, 50));
  });
}

void ReadErrors(const Field& f, KinematicErrors& e, JointStiffness& k) {
  const Range offset_mm = AbsAtMost(100);
  const std::array<Range, 3> offset_xyz = {offset_mm, offset_mm, offset_mm};
  const Range gear_stiffness = Closed(100, 1e7);
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("joint_offsets_deg")) {
      e.joint_offsets = kRadPerDeg * v->Numbers<kArmDof>(AbsAtMost(10));
    }
    if (auto v = m.Optional("link_d_errors_mm")) {
      e.d_errors = kMetrePerMm * v->Numbers<kArmDof>(AbsAtMost(50));
    }
    if (auto v = m.Optional("link_a_errors_mm")) {
      e.a_errors = kMetrePerMm * v->Numbers<kArmDof>(AbsAtMost(50));
    }
    if (auto v = m.Optional("docking")) {
      e.docking = ReadPose(*v, "xyz_mm", kMetrePerMm, offset_xyz, AbsAtMost(10), false);
    }
    if (auto v = m.Optional("extrinsics")) {
      e.extrinsics = ReadPose(*v, "xyz_mm", kMetrePerMm, offset_xyz, AbsAtMost(10), false);
    }
    if (auto v = m.Optional("stiffness_nominal")) {
      k.k_nominal = v->Numbers<kArmDof>(gear_stiffness);
    }
    // An absent stiffness_true means the nominal model's stiffness is right.
    if (auto v = m.Optional("stiffness_true")) {
      k.k_true = v->Numbers<kArmDof>(gear_stiffness);
    } else {
      k.k_true = k.k_nominal;
    }
    if (auto v = m.Optional("lateral_stiffness")) {
      k.k_lateral = v->Numbers<kArmDof>(ZeroOr(Closed(100, 1e8)));
    }
  });
}

constexpr RegistrationTarget kRegistrationTargets[] = {RegistrationTarget::kModel,
                                                       RegistrationTarget::kDesign};
constexpr BoundEstimator kBoundEstimators[] = {BoundEstimator::kModel, BoundEstimator::kMax};
constexpr MeasurementSource kMeasurementSources[] = {
    MeasurementSource::kRegistration, MeasurementSource::kTracker, MeasurementSource::kTruth};

// One of `values`, written as name(value) in the YAML.
template <typename E, std::size_t N>
E ReadName(const Field& f, const E (&values)[N], const char* (*name)(E)) {
  const std::string given = f.String();
  std::string allowed;
  for (const E v : values) {
    if (given == name(v)) return v;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name(v));
  }
  f.Fail("expected one of " + allowed + ", got " + f.Describe());
}

void ReadFine(const Field& f, FineRegistrationSettings& fine) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("residual")) {
      fine.residual = ReadName(*v, kFineResiduals, &FineResidualName);
    }
    if (auto v = m.Optional("max_correspondence_distance_m")) {
      fine.max_correspondence_distance = v->Number(OpenClosed(0, 10));
    }
    if (auto v = m.Optional("refine_distance_m")) fine.refine_distance = v->Number(Closed(0, 1));
    if (auto v = m.Optional("max_iterations")) fine.max_iterations = v->Int(1, 100000);
    if (auto v = m.Optional("translation_tolerance_m")) {
      fine.translation_tolerance = v->Number(OpenClosed(0, 0.01));
    }
    if (auto v = m.Optional("rotation_tolerance_deg")) {
      fine.rotation_tolerance = kRadPerDeg * v->Number(OpenClosed(0, 1));
    }
    if (auto v = m.Optional("gicp_epsilon")) fine.gicp_epsilon = v->Number(OpenClosed(0, 1));
    if (auto v = m.Optional("covariance_neighbors")) fine.covariance_neighbors = v->Int(3, 200);
    if (auto v = m.Optional("anderson_depth")) fine.anderson_depth = v->Int(0, 20);
    if (auto v = m.Optional("warm_up_points")) fine.warm_up_points = v->Int(0, 1000000);
  });
}

void ReadStereo(const Field& f, StereoMatcherSettings& st) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("mode")) st.mode = ReadName(*v, kStereoModes, &StereoModeName);
    if (auto v = m.Optional("min_depth_m")) st.min_depth = v->Number(OpenClosed(0, 10));
    if (auto v = m.Optional("max_depth_m")) st.max_depth = v->Number(OpenClosed(0, 10));
    if (st.min_depth >= st.max_depth) {
      f.Fail("min_depth_m (" + FormatNumber(st.min_depth) + ") must be below max_depth_m (" +
             FormatNumber(st.max_depth) + ")");
    }
    if (auto v = m.Optional("block_size")) {
      st.block_size = v->Int(1, 21);
      if (st.block_size % 2 == 0) v->Fail("expected an odd integer, got " + v->Describe());
    }
    if (auto v = m.Optional("p1")) st.p1 = v->Int(0, 100000);
    if (auto v = m.Optional("p2")) st.p2 = v->Int(0, 1000000);
    if (auto v = m.Optional("uniqueness_ratio")) st.uniqueness_ratio = v->Int(0, 100);
    if (auto v = m.Optional("speckle_window_size")) st.speckle_window_size = v->Int(0, 100000);
    if (auto v = m.Optional("speckle_range")) st.speckle_range = v->Int(0, 100);
    if (auto v = m.Optional("disp12_max_diff")) st.disp12_max_diff = v->Int(-1, 100);
    if (auto v = m.Optional("discontinuity_jump_px")) {
      st.discontinuity_jump = v->Number(Closed(0, 100));
    }
    if (auto v = m.Optional("discontinuity_radius_px")) st.discontinuity_radius = v->Int(1, 20);
    if (auto v = m.Optional("subpixel_radius_px")) st.subpixel_radius = v->Int(0, 10);
    if (auto v = m.Optional("subpixel_iterations")) st.subpixel_iterations = v->Int(1, 20);
    if (auto v = m.Optional("census_aggregation")) {
      st.census_aggregation = v->Int(1, 21);
      if (st.census_aggregation % 2 == 0) v->Fail("expected an odd integer, got " + v->Describe());
    }
  });
}

void ReadSegmentation(const Field& f, HandSegmentationSettings& seg) {
  const Range box = AbsAtMost(1);
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("box_min_m")) seg.box_min = v->Numbers<3>(box);
    if (auto v = m.Optional("box_max_m")) seg.box_max = v->Numbers<3>(box);
    for (int i = 0; i < 3; ++i) {
      if (seg.box_min[i] >= seg.box_max[i]) {
        f.Fail("box_min_m must lie below box_max_m on every axis, not on axis " +
               std::to_string(i));
      }
    }
    if (auto v = m.Optional("cluster_tolerance_m")) {
      seg.cluster_tolerance = v->Number(OpenClosed(0, 0.1));
    }
    if (auto v = m.Optional("min_cluster_size")) seg.min_cluster_size = v->Int(1, 1000000);
    if (auto v = m.Optional("keep_radius_m")) seg.keep_radius = v->Number(OpenClosed(0, 1));
  });
}

void ReadOutliers(const Field& f, HandCloudSettings& p) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("enabled")) p.remove_outliers = v->Bool();
    if (auto v = m.Optional("k")) p.outliers.k = v->Int(1, 1000);
    if (auto v = m.Optional("d_thres")) p.outliers.d_thres = v->Number(Closed(0, 100));
    if (auto v = m.Optional("two_sided")) p.outliers.two_sided = v->Bool();
  });
}

void ReadPerception(const Field& f, HandCloudSettings& p) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("stereo")) ReadStereo(*v, p.stereo);
    if (auto v = m.Optional("pass_through_max_m")) {
      p.pass_through.max = v->Number(OpenClosed(0, 10));
    }
    if (auto v = m.Optional("voxel_leaf_m")) p.voxel_leaf = v->Number(ZeroOr(Closed(1e-4, 0.05)));
    if (auto v = m.Optional("outlier_removal")) ReadOutliers(*v, p);
    if (auto v = m.Optional("segmentation")) ReadSegmentation(*v, p.segmentation);
  });
}

void ReadSift(const Field& f, SiftSettings& sift) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("min_scale_m")) sift.min_scale = v->Number(OpenClosed(0, 0.1));
    if (auto v = m.Optional("octaves")) sift.octaves = v->Int(1, 10);
    if (auto v = m.Optional("scales_per_octave")) sift.scales_per_octave = v->Int(1, 20);
    if (auto v = m.Optional("min_contrast")) sift.min_contrast = v->Number(Closed(0, 255));
    if (auto v = m.Optional("max_correspondence_distance_m")) {
      sift.max_correspondence_distance = v->Number(OpenClosed(0, 10));
    }
    if (auto v = m.Optional("max_iterations")) sift.max_iterations = v->Int(1, 100000);
  });
}

void ReadCoarse(const Field& f, CoarseRegistrationSettings& c) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("normal_radius_m")) c.normal_radius = v->Number(OpenClosed(0, 0.2));
    if (auto v = m.Optional("feature_radius_m")) c.feature_radius = v->Number(OpenClosed(0, 0.2));
    if (auto v = m.Optional("sac_samples")) c.sac_samples = v->Int(3, 10);
    if (auto v = m.Optional("min_sample_distance_m")) {
      c.min_sample_distance = v->Number(Closed(0, 0.5));
    }
    if (auto v = m.Optional("correspondence_randomness")) {
      c.correspondence_randomness = v->Int(1, 100);
    }
    if (auto v = m.Optional("max_iterations")) c.max_iterations = v->Int(1, 1000000);
    if (auto v = m.Optional("max_correspondence_distance_m")) {
      c.max_correspondence_distance = v->Number(OpenClosed(0, 10));
    }
    if (auto v = m.Optional("voxel_leaf_m")) c.voxel_leaf = v->Number(ZeroOr(Closed(1e-4, 0.05)));
    if (auto v = m.Optional("keypoint_spacing_m")) {
      c.keypoint_spacing = v->Number(ZeroOr(Closed(1e-4, 0.1)));
    }
  });
}

void ReadRegistration(const Field& f, RegistrationPipelineSettings& r) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("fine")) ReadFine(*v, r.fine);
    if (auto v = m.Optional("sift")) ReadSift(*v, r.sift);
    if (auto v = m.Optional("fpfh")) ReadCoarse(*v, r.fpfh);
    if (auto v = m.Optional("shot")) ReadCoarse(*v, r.shot);
    if (auto v = m.Optional("cshot")) ReadCoarse(*v, r.cshot);
  });
}

void ReadTracker(const Field& f, TrackerConfig& t) {
  const Range offset_mm = AbsAtMost(500);
  const std::array<Range, 3> offset_xyz = {offset_mm, offset_mm, offset_mm};
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("cameras_enabled")) {
      const std::vector<Field> list = v->List();
      if (list.size() != kTrackerCameras) {
        v->Fail("expected a list of " + std::to_string(kTrackerCameras) + " booleans, got " +
                std::to_string(list.size()));
      }
      for (int i = 0; i < kTrackerCameras; ++i) t.camera_enabled[i] = list[i].Bool();
    }
    if (auto v = m.Optional("translation_sigma_mm")) {
      t.translation_sigma = kMetrePerMm * v->Number(Closed(0, 20));
    }
    if (auto v = m.Optional("rotation_sigma_deg")) {
      t.rotation_sigma = kRadPerDeg * v->Number(Closed(0, 10));
    }
    if (auto v = m.Optional("rate_hz")) t.rate_hz = v->Number(OpenClosed(0, 10000));
    if (auto v = m.Optional("min_cameras")) t.min_cameras = v->Int(1, kTrackerCameras);
    if (auto v = m.Optional("head_target")) {
      t.T_head_target = ReadPose(*v, "xyz_mm", kMetrePerMm, offset_xyz, Closed(-180, 180), true);
    }
    if (auto v = m.Optional("hand_target")) {
      t.T_tcp_target = ReadPose(*v, "xyz_mm", kMetrePerMm, offset_xyz, Closed(-180, 180), true);
    }
  });
}

void ReadVerification(const Field& f, VerificationConfig& c) {
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("model_from")) {
      const std::string path =
          (std::filesystem::path(f.file()).parent_path() / v->String()).string();
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) v->Fail("no such scenario: " + path);
      c.model_from = path;
    }
    if (auto v = m.Optional("poses")) c.poses = v->Int(1, 100000);
    if (auto v = m.Optional("methods")) {
      c.methods.clear();
      for (const Field& e : v->List()) {
        const std::optional<RegistrationMethod> method = ParseMethod(e.String());
        if (!method) {
          e.Fail("expected one of fk-icp, sift, fpfh, shot, cshot, got " + e.Describe());
        }
        c.methods.push_back(*method);
      }
      if (c.methods.empty()) v->Fail("expected at least one method, got an empty list");
    }
    if (auto v = m.Optional("target")) {
      c.target = ReadName(*v, kRegistrationTargets, &RegistrationTargetName);
    }
    if (auto v = m.Optional("depth_range_m")) {
      const Eigen::Vector2d r = v->Numbers<2>(Closed(0.1, 2.0));
      if (r[0] >= r[1]) v->Fail("expected [min, max] with min < max");
      c.z_min = r[0];
      c.z_max = r[1];
    }
    if (auto v = m.Optional("hand_margin_m")) c.hand_margin = v->Number(Closed(0, 0.5));
    if (auto v = m.Optional("tcp_z_angle_range_deg")) {
      const Eigen::Vector2d r = v->Numbers<2>(Closed(-360, 360));
      if (r[0] > r[1]) v->Fail("expected [min, max] with min <= max");
      c.angle_min = kRadPerDeg * r[0];
      c.angle_max = kRadPerDeg * r[1];
    }
    if (auto v = m.Optional("tolerance_mm")) {
      c.verdict.bound_t = kMetrePerMm * v->Number(OpenClosed(0, 100));
    }
    if (auto v = m.Optional("tolerance_deg")) {
      c.verdict.bound_theta = kRadPerDeg * v->Number(OpenClosed(0, 90));
    }
    if (auto v = m.Optional("min_success_percent")) {
      c.verdict.min_success_percent = v->Number(Closed(0, 100));
    }
    if (auto v = m.Optional("min_points_fraction")) c.min_points_fraction = v->Number(Closed(0, 1));
    if (auto v = m.Optional("frames_per_pose")) c.frames_per_pose = v->Int(1, 100);
    if (auto v = m.Optional("bound_estimator")) {
      c.verdict.estimator = ReadName(*v, kBoundEstimators, &BoundEstimatorName);
    }
    if (auto v = m.Optional("head_range_deg")) {
      c.head_range = kRadPerDeg * v->Numbers<2>(Closed(0, 90));
    }
    if (auto v = m.Optional("payload_kg")) {
      c.payload = v->Numbers<2>(Closed(0, 50));
      if (c.payload[0] > c.payload[1]) v->Fail("expected [min, max] with min <= max");
    }
    if (auto v = m.Optional("payload_offset_m")) c.payload_offset = v->Numbers<3>(Closed(-1, 1));
    if (auto v = m.Optional("pose_design")) {
      v->ReadMap([&](MapReader& d) {
        if (auto w = d.Optional("candidates")) c.design_candidates = w->Int(0, 100000);
        if (auto w = d.Optional("sigma_mm")) {
          c.design_sigma_t = kMetrePerMm * w->Numbers<3>(OpenClosed(0, 100));
        }
        if (auto w = d.Optional("sigma_deg")) {
          c.design_sigma_rot = kRadPerDeg * w->Numbers<3>(OpenClosed(0, 90));
        }
      });
    }
    if (auto v = m.Optional("tracker")) c.tracker = v->Bool();
    if (auto v = m.Optional("tracker_hand_configurations")) {
      c.tracker_hand_configurations = v->Int(1, 20);
    }
  });
}

void ReadIdentification(const Field& f, IdentificationConfig& c) {
  IdentificationSettings& id = c.settings;
  RecoveryRules& rules = c.rules;
  f.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("parameters")) {
      id.choice = IdentificationChoice::None();
      for (const Field& e : v->List()) {
        const std::optional<ParameterGroup> g = ParseParameterGroup(e.String());
        if (!g) e.Fail("expected one of " + ParameterGroupNames() + ", got " + e.Describe());
        id.choice.Set(*g, true);
      }
      if (v->List().empty()) v->Fail("expected at least one parameter group, got an empty list");
    }
    if (auto v = m.Optional("source")) {
      c.source = ReadName(*v, kMeasurementSources, &MeasurementSourceName);
    }
    if (auto v = m.Optional("method")) {
      c.method = v->String();
      if (!ParseMethod(c.method)) {
        v->Fail("expected one of fk-icp, sift, fpfh, shot, cshot, got " + v->Describe());
      }
    }
    if (auto v = m.Optional("held_out_every")) c.held_out_every = v->Int(0, 1000);
    if (auto v = m.Optional("sigma_mm")) id.sigma_t = kMetrePerMm * v->Number(OpenClosed(0, 100));
    if (auto v = m.Optional("sigma_deg")) id.sigma_rot = kRadPerDeg * v->Number(OpenClosed(0, 90));
    if (auto v = m.Optional("outlier_sigmas")) {
      id.outlier_sigmas = v->Number(Closed(0, 1000));
      if (id.outlier_sigmas > 0.0 && id.outlier_sigmas < 4.0) {
        v->Fail("expected 0 (off) or at least 4 (sigmas of a 6-D residual), got " + v->Describe());
      }
    }
    if (auto v = m.Optional("noise")) {
      const std::string noise = v->String();
      if (noise != "estimated" && noise != "fixed") {
        v->Fail("expected estimated or fixed, got " + v->Describe());
      }
      id.estimate_noise = noise == "estimated";
    }
    ParameterTolerances& tol = rules.tolerances;
    if (auto v = m.Optional("tolerance_offset_deg")) {
      tol.joint_angle = kRadPerDeg * v->Number(OpenClosed(0, 90));
    }
    if (auto v = m.Optional("tolerance_stiffness_percent")) {
      tol.stiffness_fraction = 0.01 * v->Number(OpenClosed(0, 1000));
    }
    if (auto v = m.Optional("tolerance_mm")) {
      tol.translation = kMetrePerMm * v->Number(OpenClosed(0, 100));
    }
    if (auto v = m.Optional("tolerance_deg")) {
      tol.rotation = kRadPerDeg * v->Number(OpenClosed(0, 90));
    }
    if (auto v = m.Optional("max_held_out_error_mm")) {
      rules.max_held_out_error = kMetrePerMm * v->Number(OpenClosed(0, 1000));
    }
    if (auto v = m.Optional("max_unexplained_mm")) {
      rules.max_unexplained_t = kMetrePerMm * v->Number(OpenClosed(0, 100));
    }
    if (auto v = m.Optional("max_unexplained_deg")) {
      rules.max_unexplained_rot = kRadPerDeg * v->Number(OpenClosed(0, 90));
    }
    if (auto v = m.Optional("expect")) {
      const std::string expect = v->String();
      if (expect != "recovery" && expect != "unexplained") {
        v->Fail("expected recovery or unexplained, got " + v->Describe());
      }
      rules.expect_recovery = expect == "recovery";
    }
  });
}

PoseConfig ReadPoseConfig(const Field& f) {
  PoseConfig pose;
  const Range arm_deg = AbsAtMost(210);
  f.ReadMap([&](MapReader& m) {
    // Pan in [-90, 90] deg, tilt in [-20, 40] deg.
    pose.head = kRadPerDeg * m.Required("head_deg").Numbers<2>({Closed(-90, 90), Closed(-20, 40)});
    const std::optional<Field> arm = m.Optional("arm_deg");
    const std::optional<Field> tcp = m.Optional("tcp_in_sensor");
    const std::optional<Field> preferred = m.Optional("ik_preferred_deg");
    if (arm.has_value() == tcp.has_value()) f.Fail("give exactly one of arm_deg or tcp_in_sensor");
    if (arm) pose.arm = kRadPerDeg * arm->Numbers<kArmDof>(arm_deg);
    if (tcp) {
      // The target must lie in front of the sensor (z along the line of sight).
      pose.T_sensor_tcp = ReadPose(*tcp, "xyz_m", 1.0, {AnyFinite(), AnyFinite(), Closed(0.1, 1.5)},
                                   Closed(-180, 180), true);
    }
    if (preferred) {
      if (!tcp) preferred->Fail("only allowed together with tcp_in_sensor");
      pose.ik_preferred = kRadPerDeg * preferred->Numbers<kArmDof>(arm_deg);
    }
  });
  return pose;
}

// The whole file, one document, or a ScenarioError naming the file (and line, if malformed).
YAML::Node LoadDocument(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ScenarioError(path + ": cannot open: no such file");
  if (!fs::is_regular_file(path, ec)) {
    throw ScenarioError(path + ": cannot open: not a regular file");
  }
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open: file is not readable");
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(in);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  }
  if (documents.size() > 1) {
    throw ScenarioError(path + ": expected one YAML document, got " +
                        std::to_string(documents.size()));
  }
  return documents.empty() ? YAML::Node() : documents.front();
}

// `over` laid onto a copy of `base`: maps merge key by key, anything else replaces.
YAML::Node Overlay(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    out[key] = out[key] ? Overlay(out[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

// The document with its `extends: <file>` chain resolved: the base scenario (a file in
// the same folder, so that its relative paths mean the same) overlaid with this one.
YAML::Node LoadResolved(const std::string& path, int depth) {
  YAML::Node doc = LoadDocument(path);
  if (!doc.IsMap() || !doc["extends"]) return doc;
  const Field f(path, doc["extends"], "extends");
  const std::string name = f.String();
  if (name.find('/') != std::string::npos) {
    f.Fail("expected the name of a scenario in the same folder, got '" + name + "'");
  }
  if (depth >= 8) f.Fail("more than 8 levels of extends (a cycle?)");
  const std::string base = (std::filesystem::path(path).parent_path() / name).string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(base, ec)) f.Fail("no such scenario: " + base);
  doc.remove("extends");
  return Overlay(LoadResolved(base, depth + 1), doc);
}

}  // namespace

Scenario LoadScenario(const std::string& path) {
  Scenario s;
  s.path = path;
  const Field root(s.path, LoadResolved(path, 0), "");
  root.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("seed")) s.seed = v->Unsigned();
    ReadModel(m.Required("model"), s);
    if (auto v = m.Optional("environment")) ReadEnvironment(*v, s.environment);
    if (auto v = m.Optional("camera_noise")) ReadCameraNoise(*v, s.camera_noise);
    if (auto v = m.Optional("sensor_noise")) ReadSensorNoise(*v, s.sensor_noise);
    if (auto v = m.Optional("errors")) ReadErrors(*v, s.errors, s.stiffness);
    if (auto v = m.Optional("perception")) ReadPerception(*v, s.perception);
    if (auto v = m.Optional("registration")) ReadRegistration(*v, s.registration);
    if (auto v = m.Optional("tracker")) ReadTracker(*v, s.tracker);
    if (auto v = m.Optional("verification")) ReadVerification(*v, s.verification);
    if (auto v = m.Optional("identification")) ReadIdentification(*v, s.identification);
    const Field poses = m.Required("poses");
    const std::vector<Field> list = poses.List();
    if (list.empty()) poses.Fail("expected at least one pose, got an empty list");
    for (const Field& p : list) s.poses.push_back(ReadPoseConfig(p));
  });
  return s;
}

std::string ResolvedScenarioYaml(const std::string& path, bool without_identification) {
  YAML::Node doc = LoadResolved(path, 0);
  if (without_identification && doc.IsMap()) doc.remove("identification");
  YAML::Emitter e;
  e << doc;
  return e.c_str();
}

const char* RegistrationTargetName(RegistrationTarget t) {
  return t == RegistrationTarget::kModel ? "model" : "design";
}

const char* BoundEstimatorName(BoundEstimator e) {
  return e == BoundEstimator::kModel ? "model" : "max";
}

const char* MeasurementSourceName(MeasurementSource s) {
  switch (s) {
    case MeasurementSource::kRegistration:
      return "registration";
    case MeasurementSource::kTracker:
      return "tracker";
    case MeasurementSource::kTruth:
      return "truth";
  }
  return "unknown";
}

const char* BackgroundName(Background b) {
  for (const auto& [background, text] : kBackgroundNames) {
    if (background == b) return text;
  }
  return "unknown";
}

}  // namespace twinbench
