// Target calibration logs (tools/calibration_log.hpp).
#include "tools/calibration_log.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "tools/outputs.hpp"

namespace twinbench {
namespace {

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

CalibrationLog ReadCalibrationLog(const std::string& path, const std::string& frame,
                                  const std::vector<std::string>& joints) {
  std::ifstream in(path);
  if (!in) throw CalibrationLogError(path + ": cannot open");
  CalibrationLog log;
  log.joints = joints;
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    header = Cells(line);
    break;
  }
  if (header.empty()) throw CalibrationLogError(path + ": no header line");
  auto column = [&](const std::string& name) -> int {
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (header[k] == name) return static_cast<int>(k);
    }
    std::string frames, others;
    for (const std::string& h : header) {
      if (h.size() > 2 && h.compare(h.size() - 2, 2, ".x") == 0) {
        frames += (frames.empty() ? "" : ", ") + h.substr(0, h.size() - 2);
      } else if (h.find('.') == std::string::npos && h != "sample" && h != "time") {
        others += (others.empty() ? "" : ", ") + h;
      }
    }
    throw CalibrationLogError(path + ": line " + std::to_string(line_no) + ": no column '" + name +
                              "' (frames: " + (frames.empty() ? "none" : frames) +
                              "; joint columns: " + (others.empty() ? "none" : others) + ")");
  };
  std::vector<int> joint_col;
  for (const std::string& j : joints) joint_col.push_back(column(j));
  std::vector<int> pose_col;
  for (const char* s : {".x", ".y", ".z", ".qx", ".qy", ".qz", ".qw"}) {
    pose_col.push_back(column(frame + s));
  }
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = Cells(line);
    auto number = [&](int c) {
      const std::string where = path + ": line " + std::to_string(line_no) + ", column " +
                                std::to_string(c + 1) + " (" + header[c] + "): ";
      if (c >= static_cast<int>(cells.size()) || cells[c].empty()) {
        throw CalibrationLogError(where + "empty (every pose of a calibration must be seen)");
      }
      double v = 0.0;
      const char* b = cells[c].data();
      const auto [p, ec] = std::from_chars(b, b + cells[c].size(), v);
      if (ec != std::errc() || p != b + cells[c].size() || !std::isfinite(v)) {
        throw CalibrationLogError(where + "'" + cells[c] + "' is not a finite number");
      }
      return v;
    };
    if (cells.size() != header.size()) {
      throw CalibrationLogError(path + ": line " + std::to_string(line_no) + ": " +
                                std::to_string(cells.size()) + " cells, the header has " +
                                std::to_string(header.size()));
    }
    std::vector<double> a;
    for (int c : joint_col) a.push_back(number(c));
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = number(pose_col[k]);
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw CalibrationLogError(path + ": line " + std::to_string(line_no) + ": " + frame +
                                ": quaternion norm " + std::to_string(q.norm()) +
                                ", expected 1 within 1e-3");
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    log.angles.push_back(a);
    log.T_art_target.push_back(T);
    log.lines.push_back(line_no);
  }
  if (log.T_art_target.empty()) throw CalibrationLogError(path + ": no rows");
  return log;
}

void WriteCalibrationLog(const std::string& path, const std::string& frame,
                         const CalibrationLog& log) {
  std::ostringstream out;
  out.precision(17);
  out << "sample";
  for (const std::string& j : log.joints) out << ',' << j;
  for (const char* s : {".x", ".y", ".z", ".qx", ".qy", ".qz", ".qw"}) out << ',' << frame << s;
  out << '\n';
  for (std::size_t i = 0; i < log.T_art_target.size(); ++i) {
    out << i;
    for (double a : log.angles[i]) out << ',' << a;
    const Eigen::Isometry3d& T = log.T_art_target[i];
    const Eigen::Quaterniond q(T.linear());
    out << ',' << T.translation().x() << ',' << T.translation().y() << ',' << T.translation().z()
        << ',' << q.x() << ',' << q.y() << ',' << q.z() << ',' << q.w() << '\n';
  }
  WriteFileAtomically(path, out.str());
}

}  // namespace twinbench
