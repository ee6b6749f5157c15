#pragma once
// Writing the bench's results: JSON for poses and frames, PNG for images.

#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "core/math/pose.hpp"
#include "sim/stereo_renderer.hpp"
#include "sim/twin.hpp"
#include "tools/engine/output_file.hpp"

namespace twinbench {

nlohmann::json PoseJson(const Eigen::Isometry3d& T);  ///< {matrix (row-major 4x4), xyz_m, rpy_deg}
/// {e_t_mm, e_theta_deg, translation_mm, rotation_vector_deg, axis}: the tuple and dT's 6-D
/// vector (translation and rotation vector in the frame of T_est).
nlohmann::json ErrorJson(const PoseError& e);
nlohmann::json HeldPoseJson(const HeldPose& h);
nlohmann::json IntrinsicsJson(const CameraIntrinsics& k);
/// Body id -> {name, segment} for reading a label image; segment is one of
/// hand / arm / head / torso / room.
nlohmann::json LabelLegendJson(const mjModel* model);

/// Writes `image` (RGB, CV_8UC3) as PNG; throws std::runtime_error naming the file.
void WriteRgbPng(const std::string& path, const cv::Mat& rgb);
/// Depth (m, CV_32F) as 16-bit PNG in 0.1 mm units; 0 = no depth, 65535 = 6.5535 m or more.
void WriteDepthPng(const std::string& path, const cv::Mat& depth);
/// A CV_32FC1 image as uint16: value * units_per_value rounded, 0 where <= 0 or not finite,
/// 65535 at and above it (WriteDepthPng: 1e4 units per m).
void WriteUint16Png(const std::string& path, const cv::Mat& image, double units_per_value);
/// A false-colour view of the depth between near and far (m), for looking at.
void WriteDepthPreviewPng(const std::string& path, const cv::Mat& depth, double near, double far);
/// Labels (body ids, CV_32S, -1 = none) as 16-bit PNG of id + 1 (0 = none).
void WriteLabelPng(const std::string& path, const cv::Mat& labels);
/// `j` as indented JSON, written as WriteFileAtomically does.
void WriteJson(const std::string& path, const nlohmann::json& j);

/// A verb's output folder: `given`, or out/<scenario file's stem>/<name> when it is empty.
/// Not created.
std::filesystem::path OutputDir(const std::string& given, const std::string& scenario,
                                const std::string& name);

}  // namespace twinbench
