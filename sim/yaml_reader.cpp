#include "sim/yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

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

namespace {

// The documents of a YAML text, counted by their markers: a "---" at the start of a line
// (followed by a blank or the line's end) begins one, a "..." ends one, content outside
// both is a bare one. A marker at column 0 cannot be inside a scalar (YAML 1.2, 9.1.4).
int CountDocuments(const std::string& text) {
  int documents = 0;
  bool open = false;  // a document has begun and not ended
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const auto marker = [&](const char* m) {
      return line.compare(0, 3, m) == 0 &&
             (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    };
    const std::size_t first = line.find_first_not_of(" \t\r");
    const bool content = first != std::string::npos && line[first] != '#' && line[0] != '%';
    if (marker("---")) {
      ++documents;
      open = true;
    } else if (marker("...")) {
      open = false;
    } else if (content && !open) {
      ++documents;
      open = true;
    }
  }
  return documents;
}

}  // namespace

YAML::Node LoadYamlDocument(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw YamlError(path + ": cannot open: no such file");
  if (!fs::is_regular_file(path, ec)) {
    throw YamlError(path + ": cannot open: not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw YamlError(path + ": cannot open: file is not readable");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // YAML text holds no NUL (YAML 1.2, 5.1); a file with one is not YAML.
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    throw YamlError(path + ": byte " + std::to_string(nul + 1) + " is a NUL: not a YAML text file");
  }
  // One document, counted from its markers: yaml-cpp 0.7's LoadAll never returns on some
  // malformed text (a line starting with a stray ','), its Load does.
  if (const int documents = CountDocuments(text); documents > 1) {
    throw YamlError(path + ": expected one YAML document, got " + std::to_string(documents));
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw YamlError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                    std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  }
}

}  // namespace twinbench
