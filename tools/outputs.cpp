#include "tools/outputs.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tools/image_io.hpp"

namespace twinbench {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

void Write(const std::string& path, const cv::Mat& image) { WritePng(path, image); }

nlohmann::json Vec(const Eigen::VectorXd& v, double scale = 1.0) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i] * scale);
  return j;
}

std::string Segment(const std::string& body) {
  if (body == "hand" || body.rfind("finger_", 0) == 0) return "hand";
  if (body.rfind("link", 0) == 0 || body == "arm_base") return "arm";
  if (body.rfind("head", 0) == 0) return "head";
  if (body == "torso") return "torso";
  return "room";
}
}  // namespace

nlohmann::json PoseJson(const Eigen::Isometry3d& T) {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.push_back(T.matrix()(r, c));
  }
  return {{"matrix", m},
          {"xyz_m", Vec(T.translation())},
          {"rpy_deg", Vec(RpyFromRotation(T.linear()), kRadToDeg)}};
}

nlohmann::json ErrorJson(const PoseError& e) {
  return {{"e_t_mm", e.e_t * 1e3},
          {"e_theta_deg", e.e_theta * kRadToDeg},
          {"translation_mm", Vec(e.dT.translation(), 1e3)},
          {"rotation_vector_deg", Vec(RotationLog(e.dT.linear()), kRadToDeg)},
          {"axis", Vec(e.axis)}};
}

nlohmann::json HeldPoseJson(const HeldPose& h) {
  nlohmann::json j;
  j["torso_yaw_deg"] = h.commanded.torso_yaw * kRadToDeg;
  j["head_deg"] = Vec(h.commanded.head, kRadToDeg);
  j["arm_commanded_deg"] = Vec(h.commanded.arm, kRadToDeg);
  j["arm_true_link_deg"] = Vec(h.truth.arm, kRadToDeg);
  j["arm_motor_deg"] = Vec(h.motor_angles, kRadToDeg);
  j["arm_torque_nm"] = Vec(h.torques);
  j["arm_measured_motor_deg"] = Vec(h.measured_motor_angles, kRadToDeg);
  j["arm_measured_torque_nm"] = Vec(h.measured_torques);
  j["arm_nominal_estimate_deg"] = Vec(h.nominal_estimate.arm, kRadToDeg);
  nlohmann::json lateral = nlohmann::json::array();
  for (const auto& l : h.lateral) lateral.push_back(Vec(l, kRadToDeg));
  j["lateral_deflection_deg"] = lateral;
  j["equilibrium"] = {{"iterations", h.equilibrium_iterations},
                      {"converged", h.equilibrium_converged}};
  j["T_world_tcp_true"] = PoseJson(h.T_world_tcp_true);
  j["T_world_tcp_fk"] = PoseJson(h.T_world_tcp_fk);
  j["T_world_sensor_true"] = PoseJson(h.T_world_sensor_true);
  j["T_world_sensor_fk"] = PoseJson(h.T_world_sensor_fk);
  j["T_sensor_tcp_true"] = PoseJson(h.T_sensor_tcp_true);
  j["T_sensor_tcp_fk"] = PoseJson(h.T_sensor_tcp_fk);
  j["tcp_error_world"] = ErrorJson(h.tcp_error_world);
  j["tcp_error_sensor"] = ErrorJson(h.tcp_error_sensor);
  return j;
}

nlohmann::json IntrinsicsJson(const CameraIntrinsics& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
          {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
}

nlohmann::json LabelLegendJson(const mjModel* model) {
  nlohmann::json j = nlohmann::json::object();
  for (int b = 0; b < model->nbody; ++b) {
    const char* name = mj_id2name(model, mjOBJ_BODY, b);
    const std::string n = name ? name : (b == 0 ? "world" : "body" + std::to_string(b));
    j[std::to_string(b + 1)] = {{"body_id", b}, {"name", n}, {"segment", Segment(n)}};
  }
  return j;
}

void WriteRgbPng(const std::string& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  Write(path, bgr);
}

void WriteUint16Png(const std::string& path, const cv::Mat& image, double units_per_value) {
  cv::Mat out(image.size(), CV_16UC1);
  for (int r = 0; r < image.rows; ++r) {
    const float* z = image.ptr<float>(r);
    auto* o = out.ptr<std::uint16_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      const double v = z[c] * units_per_value;
      o[c] = !(v > 0.0) ? 0 : (v >= 65535.0 ? 65535 : static_cast<std::uint16_t>(v + 0.5));
    }
  }
  Write(path, out);
}

void WriteDepthPng(const std::string& path, const cv::Mat& depth) {
  WriteUint16Png(path, depth, 1e4);
}

void WriteDepthPreviewPng(const std::string& path, const cv::Mat& depth, double near, double far) {
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8UC1, -255.0 / (far - near), 255.0 * far / (far - near));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), depth > far);
  Write(path, colour);
}

void WriteLabelPng(const std::string& path, const cv::Mat& labels) {
  cv::Mat out;
  labels.convertTo(out, CV_16UC1, 1.0, 1.0);
  Write(path, out);
}

void WriteJson(const std::string& path, const nlohmann::json& j) {
  WriteFileAtomically(path, j.dump(2) + '\n');
}

std::filesystem::path OutputDir(const std::string& given, const std::string& scenario,
                                const std::string& name) {
  return given.empty()
             ? std::filesystem::path("out") / std::filesystem::path(scenario).stem() / name
             : std::filesystem::path(given);
}

}  // namespace twinbench
