#include "sim/measurement_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace twinbench {
namespace {

constexpr const char* kPositionAxes[3] = {"x", "y", "z"};
constexpr const char* kQuaternionAxes[4] = {"qx", "qy", "qz", "qw"};

std::string Trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

// What a column holds.
struct Column {
  enum Kind { kSample, kTime, kJoint, kEffort, kPosition, kQuaternion } kind = kJoint;
  int index = 0;  ///< variable, or frame
  int axis = 0;   ///< 0-2 position, 0-3 quaternion (x y z w)
  std::string name;
};

class Reader {
 public:
  Reader(const std::string& path, const KinematicTree& tree, const std::vector<LogFrame>& frames)
      : path_(path), tree_(tree), frames_(frames) {}

  [[noreturn]] void Fail(int line, int column, const std::string& problem) const {
    std::string where = path_;
    if (line > 0) where += ": line " + std::to_string(line);
    if (column >= 0) {
      where += ", column " + std::to_string(column + 1);
      if (column < static_cast<int>(header_.size())) where += " (" + header_[column] + ")";
    }
    throw MeasurementLogError(where + ": " + problem);
  }

  void Header(const std::string& text, int line) {
    const std::vector<std::string> names = SplitCells(text);
    header_ = names;
    std::map<std::string, int> seen;
    for (std::size_t c = 0; c < names.size(); ++c) {
      const std::string& name = names[c];
      if (name.empty()) Fail(line, static_cast<int>(c), "an empty column name");
      if (!seen.emplace(name, static_cast<int>(c)).second) {
        Fail(line, static_cast<int>(c),
             "column '" + name + "' twice (also column " + std::to_string(seen[name] + 1) + ")");
      }
      columns_.push_back(Classify(name, line, static_cast<int>(c)));
    }
    // Every variable and every frame's position must be there; a target's orientation too.
    for (int v = 0; v < tree_.NumVariables(); ++v) {
      const std::string& joint = tree_.joints()[tree_.variables()[v]].name;
      if (!seen.count(joint)) Fail(line, -1, "no column for the actuated joint '" + joint + "'");
    }
    for (const LogFrame& f : frames_) {
      for (const char* a : kPositionAxes) {
        if (!seen.count(f.name + "." + a)) {
          Fail(line, -1,
               "no column '" + f.name + "." + a + "' for the measured frame '" + f.name + "'");
        }
      }
      for (const char* q : kQuaternionAxes) {
        if (f.pose && !seen.count(f.name + "." + q)) {
          Fail(line, -1,
               "no column '" + f.name + "." + q + "': the frame '" + f.name +
                   "' is a 6-D target (its orientation qx, qy, qz, qw must be logged)");
        }
      }
    }
  }

  // One data row into a sample; false when no frame is seen in it.
  bool Row(const std::string& text, int line, MeasurementLog& log) {
    const std::vector<std::string> cells = SplitCells(text);
    if (cells.size() != columns_.size()) {
      Fail(line, -1,
           std::to_string(cells.size()) + " cells for " + std::to_string(columns_.size()) +
               " columns");
    }
    TreeSample s;
    s.q = Eigen::VectorXd::Constant(tree_.NumVariables(), NAN);
    if (has_effort_) s.effort = Eigen::VectorXd::Constant(tree_.NumVariables(), NAN);
    std::vector<Eigen::Matrix<double, 7, 1>> frame(frames_.size());
    std::vector<int> filled(frames_.size(), 0), cells_of(frames_.size(), 0);
    std::string name = "line " + std::to_string(line);
    double time = NAN;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const Column& col = columns_[c];
      const int ci = static_cast<int>(c);
      if (col.kind == Column::kSample) {
        if (!cells[c].empty()) name = cells[c];
        continue;
      }
      const bool frame_cell = col.kind == Column::kPosition || col.kind == Column::kQuaternion;
      if (frame_cell) ++cells_of[col.index];
      if (cells[c].empty()) {
        if (col.kind == Column::kJoint) Fail(line, ci, "empty: every actuated joint needs a value");
        continue;  // an unseen frame, an effort or time not logged
      }
      const double v = Number(cells[c], line, ci);
      switch (col.kind) {
        case Column::kTime:
          time = v;
          break;
        case Column::kJoint:
          s.q[col.index] = v;
          break;
        case Column::kEffort:
          s.effort[col.index] = v;
          break;
        case Column::kPosition:
          frame[col.index][col.axis] = v;
          ++filled[col.index];
          break;
        case Column::kQuaternion:
          frame[col.index][3 + col.axis] = v;
          ++filled[col.index];
          break;
        default:
          break;
      }
    }
    bool any = false;
    s.measured.assign(frames_.size(), std::nullopt);
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      if (filled[f] == 0) continue;
      if (filled[f] != cells_of[f]) {
        Fail(line, -1,
             "frame '" + frames_[f].name + "' has " + std::to_string(filled[f]) + " of its " +
                 std::to_string(cells_of[f]) + " cells: a frame not seen leaves all of them empty");
      }
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = frame[f].head<3>();
      if (frames_[f].pose) {
        const Eigen::Quaterniond q(frame[f][6], frame[f][3], frame[f][4], frame[f][5]);
        if (std::abs(q.norm() - 1.0) > 1e-3) {
          Fail(line, -1,
               "frame '" + frames_[f].name + "': quaternion of norm " + std::to_string(q.norm()) +
                   " (expected 1 within 1e-3)");
        }
        T.linear() = q.normalized().toRotationMatrix();
      }
      s.measured[f] = T;
      any = true;
    }
    if (!any) return false;
    log.samples.push_back(std::move(s));
    log.names.push_back(name);
    log.times.push_back(time);
    log.lines.push_back(line);
    return true;
  }

  std::vector<bool> EffortLogged() const {
    std::vector<bool> out(tree_.NumVariables(), false);
    for (const Column& c : columns_) {
      if (c.kind == Column::kEffort) out[c.index] = true;
    }
    return out;
  }

 private:
  double Number(const std::string& cell, int line, int column) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    if (end == cell.c_str() || *end != '\0' || errno == ERANGE) {
      Fail(line, column, "'" + cell + "' is not a number");
    }
    if (!std::isfinite(v)) Fail(line, column, "'" + cell + "' is not a finite number");
    return v;
  }

  Column Classify(const std::string& name, int line, int c) {
    Column col;
    col.name = name;
    if (name == "sample") return col.kind = Column::kSample, col;
    if (name == "time") return col.kind = Column::kTime, col;
    if (const std::optional<int> j = tree_.FindJoint(name)) {
      const std::optional<int> v = tree_.VariableOf(*j);
      if (!v) {
        const TreeJoint& joint = tree_.joints()[*j];
        Fail(line, c,
             "joint '" + name + "' is " +
                 (joint.mimic ? "a mimic of '" + joint.mimic->joint + "': its position follows"
                              : std::string("fixed")) +
                 "; only actuated joints have a column");
      }
      col.kind = Column::kJoint;
      col.index = *v;
      return col;
    }
    const std::size_t dot = name.rfind('.');
    const std::string stem = dot == std::string::npos ? name : name.substr(0, dot);
    const std::string suffix = dot == std::string::npos ? "" : name.substr(dot + 1);
    if (suffix == "effort") {
      const std::optional<int> j = tree_.FindJoint(stem);
      const std::optional<int> v = j ? tree_.VariableOf(*j) : std::nullopt;
      if (!v) Fail(line, c, "'" + stem + "' is no actuated joint of the URDF");
      col.kind = Column::kEffort;
      col.index = *v;
      has_effort_ = true;
      return col;
    }
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      if (frames_[f].name != stem) continue;
      col.index = static_cast<int>(f);
      for (int a = 0; a < 3; ++a) {
        if (suffix == kPositionAxes[a]) return col.kind = Column::kPosition, col.axis = a, col;
      }
      for (int a = 0; a < 4; ++a) {
        if (suffix != kQuaternionAxes[a]) continue;
        if (!frames_[f].pose) {
          Fail(line, c,
               "the frame '" + stem +
                   "' is a point: it has no orientation (make it a pose "
                   "target in the configuration, or drop the column)");
        }
        return col.kind = Column::kQuaternion, col.axis = a, col;
      }
      Fail(line, c, "'" + suffix + "' is no field of a measured frame (x y z qx qy qz qw)");
    }
    std::string known;
    for (const LogFrame& f : frames_) known += (known.empty() ? "" : ", ") + f.name;
    Fail(line, c,
         "'" + name +
             "' names no actuated joint of the URDF and no measured frame (frames: " + known + ")");
  }

  std::string path_;
  const KinematicTree& tree_;
  const std::vector<LogFrame>& frames_;
  std::vector<std::string> header_;
  std::vector<Column> columns_;
  bool has_effort_ = false;
};

std::string Cell(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

MeasurementLog ReadMeasurementLog(const std::string& path, const KinematicTree& tree,
                                  const std::vector<LogFrame>& frames) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw MeasurementLogError(path + ": cannot open: no such file");
  }
  std::ifstream in(path);
  if (!in) throw MeasurementLogError(path + ": cannot open");
  Reader reader(path, tree, frames);
  MeasurementLog log;
  log.path = path;
  log.frames = frames;
  std::string text;
  int line = 0;
  bool header = false;
  while (std::getline(in, text)) {
    ++line;
    const std::string t = Trim(text);
    if (t.empty() || t[0] == '#') continue;
    if (!header) {
      reader.Header(t, line);
      header = true;
      continue;
    }
    if (!reader.Row(t, line, log)) ++log.unseen;
  }
  if (!header) throw MeasurementLogError(path + ": no header line (the file is empty)");
  log.effort_logged = reader.EffortLogged();
  bool any_effort = false;
  for (const bool b : log.effort_logged) any_effort = any_effort || b;
  if (!any_effort) {
    for (TreeSample& s : log.samples) s.effort.resize(0);
  }
  return log;
}

std::string MeasurementLogText(const KinematicTree& tree, const std::vector<LogFrame>& frames,
                               const std::vector<TreeSample>& samples,
                               const std::vector<bool>& effort_logged,
                               const std::vector<std::string>& names,
                               const std::vector<double>& times) {
  std::ostringstream out;
  out << "sample";
  if (!times.empty()) out << ",time";
  const int V = tree.NumVariables();
  for (int v = 0; v < V; ++v) out << "," << tree.joints()[tree.variables()[v]].name;
  for (int v = 0; v < V; ++v) {
    if (v < static_cast<int>(effort_logged.size()) && effort_logged[v]) {
      out << "," << tree.joints()[tree.variables()[v]].name << ".effort";
    }
  }
  for (const LogFrame& f : frames) {
    for (const char* a : kPositionAxes) out << "," << f.name << "." << a;
    if (f.pose) {
      for (const char* q : kQuaternionAxes) out << "," << f.name << "." << q;
    }
  }
  out << "\n";
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const TreeSample& sample = samples[s];
    out << (s < names.size() ? names[s] : std::to_string(s));
    if (!times.empty()) out << "," << Cell(times.at(s));
    for (int v = 0; v < V; ++v) out << "," << Cell(sample.q[v]);
    for (int v = 0; v < V; ++v) {
      if (v < static_cast<int>(effort_logged.size()) && effort_logged[v]) {
        // Not logged in this sample: an empty cell.
        const bool known = v < sample.effort.size() && std::isfinite(sample.effort[v]);
        out << "," << (known ? Cell(sample.effort[v]) : std::string());
      }
    }
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::optional<Eigen::Isometry3d>& m = sample.measured.at(f);
      const int n = frames[f].pose ? 7 : 3;
      if (!m) {
        for (int k = 0; k < n; ++k) out << ",";
        continue;
      }
      for (int a = 0; a < 3; ++a) out << "," << Cell(m->translation()[a]);
      if (frames[f].pose) {
        Eigen::Quaterniond q(m->linear());
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        out << "," << Cell(q.x()) << "," << Cell(q.y()) << "," << Cell(q.z()) << "," << Cell(q.w());
      }
    }
    out << "\n";
  }
  return out.str();
}

void WriteMeasurementLog(const std::string& path, const KinematicTree& tree,
                         const std::vector<LogFrame>& frames,
                         const std::vector<TreeSample>& samples,
                         const std::vector<bool>& effort_logged,
                         const std::vector<std::string>& names, const std::vector<double>& times) {
  const std::string text = MeasurementLogText(tree, frames, samples, effort_logged, names, times);
  errno = 0;
  std::ofstream file(path);
  file << text;
  file.close();  // the buffer's last write happens here: checked after it
  if (!file) {
    throw MeasurementLogError(path + ": cannot write" +
                              (errno != 0 ? std::string(": ") + std::strerror(errno) : ""));
  }
}

}  // namespace twinbench
