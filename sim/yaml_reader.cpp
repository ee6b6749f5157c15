#include "sim/yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/math/pose.hpp"

namespace twinbench {

std::string ExistingFile(const Field& f) {
  namespace fs = std::filesystem;
  const fs::path yaml_dir = fs::absolute(fs::path(f.file())).parent_path();
  fs::path p(f.String());
  if (p.is_relative()) p = yaml_dir / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!fs::exists(p, ec)) f.Fail("file not found: " + p.string());
  if (!fs::is_regular_file(p, ec)) f.Fail("not a regular file: " + p.string());
  return p.string();
}

Eigen::Isometry3d ReadPose(const Field& f, const std::string& xyz_key, double metre_per_unit,
                           const std::array<FieldRange, 3>& xyz_ranges, const FieldRange& rpy_range,
                           bool required) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
  f.ReadMap([&](MapReader& m) {
    const std::optional<Field> fx = required ? m.Required(xyz_key) : m.Optional(xyz_key);
    if (fx) xyz = fx->Numbers<3>(xyz_ranges);
    const std::optional<Field> fr = required ? m.Required("rpy_deg") : m.Optional("rpy_deg");
    if (fr) rpy_deg = fr->Numbers<3>(rpy_range);
  });
  return PoseFromXyzRpy(metre_per_unit * xyz, (M_PI / 180.0) * rpy_deg);
}

YAML::Node LoadYamlDocument(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw YamlError(path + ": cannot open: no such file");
  if (!fs::is_regular_file(path, ec)) {
    throw YamlError(path + ": cannot open: not a regular file");
  }
  std::ifstream in(path);
  if (!in) throw YamlError(path + ": cannot open: file is not readable");
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(in);
  } catch (const YAML::ParserException& e) {
    throw YamlError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                    std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  }
  if (documents.size() > 1) {
    throw YamlError(path + ": expected one YAML document, got " + std::to_string(documents.size()));
  }
  return documents.empty() ? YAML::Node() : documents.front();
}

}  // namespace twinbench
