// poses.jsonl: one PoseRecord per line.
#include <stdexcept>

#include "tools/engine/schema.hpp"
#include "tools/engine/schema_parts.hpp"

namespace twinbench {

using schema::kDeg;

namespace {

std::vector<double> Values(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json ErrorJson(const ErrorRecord& e) {
  return {{"e_t_mm", e.e_t_mm},
          {"e_theta_deg", e.e_theta_deg},
          {"translation_mm", Values(e.translation_mm)},
          {"rotation_vector_deg", Values(e.rotation_vector_deg)},
          {"axis", Values(e.axis)}};
}

ErrorRecord ErrorFrom(const JsonIn& j) {
  j.OnlyKeys({"e_t_mm", "e_theta_deg", "translation_mm", "rotation_vector_deg", "axis"});
  ErrorRecord e;
  e.e_t_mm = j.At("e_t_mm").Number();
  e.e_theta_deg = j.At("e_theta_deg").Number();
  e.translation_mm = j.At("translation_mm").Numbers<3>();
  e.rotation_vector_deg = j.At("rotation_vector_deg").Numbers<3>();
  e.axis = j.At("axis").Numbers<3>();
  return e;
}

nlohmann::json JointsJson(const JointRecord& q, bool truth) {
  nlohmann::json j = {{"torso_deg", q.torso_deg},
                      {"head_deg", Values(q.head_deg)},
                      {"commanded_deg", Values(q.commanded_deg)},
                      {"motor_deg", Values(q.motor_deg)},
                      {"torque_nm", Values(q.torque_nm)},
                      {"payload_kg", q.payload_kg}};
  if (truth) j["true_link_deg"] = Values(q.true_link_deg);
  return j;
}

JointRecord JointsFrom(const JsonIn& j, bool truth) {
  j.OnlyKeys({"torso_deg", "head_deg", "commanded_deg", "motor_deg", "torque_nm", "true_link_deg",
              "payload_kg"});
  JointRecord q;
  q.torso_deg = j.At("torso_deg").Number();
  q.head_deg = j.At("head_deg").Numbers<2>();
  q.commanded_deg = j.At("commanded_deg").Numbers<kArmDof>();
  q.motor_deg = j.At("motor_deg").Numbers<kArmDof>();
  q.torque_nm = j.At("torque_nm").Numbers<kArmDof>();
  if (truth) {
    q.true_link_deg = j.At("true_link_deg").Numbers<kArmDof>();
  } else if (const auto t = j.Find("true_link_deg")) {
    t->Fail("a truth in a record without the truth (no T_sensor_tcp_true)");
  }
  q.payload_kg = j.At("payload_kg").Number();
  return q;
}

nlohmann::json MethodJson(const MethodRecord& m, bool truth) {
  nlohmann::json r = {{"ms", m.ms},
                      {"converged", m.converged},
                      {"fitness", m.fitness},
                      {"iterations", m.iterations},
                      {"frames_registered", m.frames_registered}};
  if (m.registered) {
    r["T_sensor_tcp"] = schema::Pose(m.registered->T_sensor_tcp);
    r["error"] = ErrorJson(m.registered->error);
    if (truth) r["registration_error"] = ErrorJson(m.registered->registration_error);
  }
  return r;
}

MethodRecord MethodFrom(const std::string& name, const JsonIn& j, bool truth) {
  j.OnlyKeys({"ms", "converged", "fitness", "iterations", "frames_registered", "T_sensor_tcp",
              "error", "registration_error"});
  MethodRecord m;
  const std::optional<RegistrationMethod> method = ParseMethod(name);
  if (!method) j.Fail("not a registration method (fk-icp, sift, fpfh, shot, cshot)");
  m.method = *method;
  m.ms = j.At("ms").Number();
  m.converged = j.At("converged").Bool();
  m.fitness = j.At("fitness").Number();
  m.iterations = j.At("iterations").Int();
  m.frames_registered = j.At("frames_registered").Int();
  if (const auto T = j.Find("T_sensor_tcp")) {
    RegisteredTcp reg;
    reg.T_sensor_tcp = schema::Pose(*T);
    reg.error = ErrorFrom(j.At("error"));
    if (truth) {
      reg.registration_error = ErrorFrom(j.At("registration_error"));
    } else if (const auto e = j.Find("registration_error")) {
      e->Fail("a truth in a record without the truth (no T_sensor_tcp_true)");
    }
    m.registered = reg;
  } else if (j.Find("error") || j.Find("registration_error")) {
    j.Fail("error tuples without a T_sensor_tcp");
  }
  return m;
}

nlohmann::json TrackerJson(const TrackerRecord& t, bool truth) {
  nlohmann::json j = {
      {"seen", t.seen}, {"head_cameras", t.head_cameras}, {"hand_cameras", t.hand_cameras}};
  if (t.measurement) {
    j["error"] = ErrorJson(t.measurement->error);
    if (truth) {
      j["vs_truth"] = ErrorJson(t.measurement->vs_truth);
      j["true_error_head_frame"] = ErrorJson(t.measurement->true_error_head_frame);
    }
    j["T_sensor_tcp"] = schema::Pose(t.measurement->T_sensor_tcp);
  }
  return j;
}

TrackerRecord TrackerFrom(const JsonIn& j, bool truth) {
  j.OnlyKeys({"seen", "head_cameras", "hand_cameras", "error", "vs_truth", "true_error_head_frame",
              "T_sensor_tcp"});
  TrackerRecord t;
  t.seen = j.At("seen").Bool();
  t.head_cameras = j.At("head_cameras").Int();
  t.hand_cameras = j.At("hand_cameras").Int();
  if (t.seen) {
    TrackerTcpRecord m;
    m.error = ErrorFrom(j.At("error"));
    if (truth) {
      m.vs_truth = ErrorFrom(j.At("vs_truth"));
      m.true_error_head_frame = ErrorFrom(j.At("true_error_head_frame"));
    } else if (j.Find("vs_truth") || j.Find("true_error_head_frame")) {
      j.Fail("a truth in a record without the truth (no T_sensor_tcp_true)");
    }
    m.T_sensor_tcp = schema::Pose(j.At("T_sensor_tcp"));
    t.measurement = m;
  }
  return t;
}

}  // namespace

const MethodRecord* PoseRecord::Method(RegistrationMethod m) const {
  for (const MethodRecord& r : methods) {
    if (r.method == m) return &r;
  }
  return nullptr;
}

ErrorRecord ErrorRecord::Of(const PoseError& e) {
  constexpr double kRadToDeg = 180.0 / M_PI;
  ErrorRecord r;
  r.e_t_mm = e.e_t * 1e3;
  r.e_theta_deg = e.e_theta * kRadToDeg;
  r.translation_mm = e.dT.translation() * 1e3;
  r.rotation_vector_deg = RotationLog(e.dT.linear()) * kRadToDeg;
  r.axis = e.axis;
  return r;
}

PoseError ErrorRecord::ToPoseError() const {
  PoseError e;
  e.e_t = e_t_mm * 1e-3;
  e.e_theta = e_theta_deg * kDeg;
  e.dT.translation() = translation_mm * 1e-3;
  e.dT.linear() = RotationExp(rotation_vector_deg * kDeg);
  e.axis = axis;
  return e;
}

IdentificationSample SampleOf(const PoseRecord& pose, const Eigen::Isometry3d& T) {
  const JointRecord& q = pose.joints;
  IdentificationSample s;
  s.torso_yaw = q.torso_deg * kDeg;
  for (int k = 0; k < 2; ++k) s.head[k] = q.head_deg[k] * kDeg;
  for (int k = 0; k < kArmDof; ++k) {
    s.motor_angles[k] = q.motor_deg[k] * kDeg;
    s.torques[k] = q.torque_nm[k] * 1.0;
  }
  s.T_sensor_tcp = T;
  return s;
}

nlohmann::json WithoutTimes(const nlohmann::json& j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      if (k == "ms" || (k.size() > 3 && k.compare(k.size() - 3, 3, "_ms") == 0)) continue;
      out[k] = WithoutTimes(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : j) out.push_back(WithoutTimes(e));
    return out;
  }
  return j;
}

nlohmann::json ToJson(const PoseRecord& r) {
  nlohmann::json j;
  j["schema_version"] = kSchemaVersion;
  j["pose"] = r.pose;
  if (r.design_candidate) j["design_candidate"] = *r.design_candidate;
  j["T_sensor_tcp_commanded"] = schema::Pose(r.T_sensor_tcp_commanded);
  j["T_sensor_tcp_fk"] = schema::Pose(r.T_sensor_tcp_fk);
  if (r.truth) {
    j["T_sensor_tcp_true"] = schema::Pose(r.T_sensor_tcp_true);
    j["true_error"] = ErrorJson(r.true_error);
  }
  j["hand_points"] = r.hand_points;
  j["frames"] = r.frames;
  j["methods"] = nlohmann::json::object();
  for (const MethodRecord& m : r.methods) {
    j["methods"][MethodName(m.method)] = MethodJson(m, r.truth);
  }
  j["joints"] = JointsJson(r.joints, r.truth);
  if (r.tracker) j["tracker"] = TrackerJson(*r.tracker, r.truth);
  j["perception_ms"] = r.perception_ms;
  j["pose_ms"] = r.pose_ms;
  return j;
}

PoseRecord PoseRecordFromJson(const nlohmann::json& json, const std::string& where) {
  const JsonIn j(json, where);
  CheckSchemaVersion(j, kSchemaVersion);
  j.OnlyKeys({"schema_version", "pose", "design_candidate", "T_sensor_tcp_commanded",
              "T_sensor_tcp_fk", "T_sensor_tcp_true", "true_error", "hand_points", "frames",
              "methods", "joints", "tracker", "perception_ms", "pose_ms"});
  PoseRecord r;
  r.pose = j.At("pose").Int();
  if (r.pose < 0) j.At("pose").Fail("expected a pose index >= 0");
  if (const auto d = j.Find("design_candidate")) r.design_candidate = d->Int();
  r.T_sensor_tcp_commanded = schema::Pose(j.At("T_sensor_tcp_commanded"));
  r.T_sensor_tcp_fk = schema::Pose(j.At("T_sensor_tcp_fk"));
  // The truth, when the record has it (a real robot's replay has none).
  r.truth = j.Find("T_sensor_tcp_true").has_value();
  if (r.truth) {
    r.T_sensor_tcp_true = schema::Pose(j.At("T_sensor_tcp_true"));
    r.true_error = ErrorFrom(j.At("true_error"));
  } else if (const auto t = j.Find("true_error")) {
    t->Fail("a true error without T_sensor_tcp_true");
  }
  r.hand_points = j.At("hand_points").Int();
  r.frames = j.At("frames").Int();
  for (const auto& [name, m] : j.At("methods").Members()) {
    r.methods.push_back(MethodFrom(name, m, r.truth));
  }
  r.joints = JointsFrom(j.At("joints"), r.truth);
  if (const auto t = j.Find("tracker")) r.tracker = TrackerFrom(*t, r.truth);
  r.perception_ms = j.At("perception_ms").Number();
  r.pose_ms = j.At("pose_ms").Number();
  return r;
}

}  // namespace twinbench
