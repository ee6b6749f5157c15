#pragma once
// The measurement log (README "Measurement logs"): a CSV file with a header, one row per
// sample. Columns:
//   <joint>            position of an actuated joint of the URDF (rad or m); every one
//                      of the tree's variables must have a column, mimic and fixed
//                      joints none
//   <joint>.effort     optional: its measured effort (Nm or N)
//   <frame>.x .y .z    a measured frame's position in the tracker frame (m)
//   <frame>.qx .qy .qz .qw   optional: its orientation (a 6-D target)
//   sample, time       optional: the sample's name and time (s)
// An empty cell of a frame means that the tracker did not see it in that sample (all of
// its cells empty together); a joint cell must not be empty. Lines starting with '#' and
// blank lines are skipped.

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/identification/tree_model.hpp"
#include "core/kinematics/kinematic_tree.hpp"

namespace twinbench {

/// A log that cannot be read: "<file>: line L, column C (<name>): <problem>".
class MeasurementLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A frame the log is read for: its name in the columns and whether it is a 6-D target.
struct LogFrame {
  std::string name;
  bool pose = false;
};

struct MeasurementLog {
  std::string path;
  std::vector<LogFrame> frames;
  /// Samples: q (every variable), effort (NaN where not logged; empty when no effort
  /// column), measured per frame. Samples in which no frame is seen are left out
  /// (`unseen` counts them).
  std::vector<TreeSample> samples;
  std::vector<std::string> names;   ///< the sample column, else "line N"
  std::vector<double> times;        ///< s; NaN without a time column
  std::vector<int> lines;           ///< each sample's line in the file
  std::vector<bool> effort_logged;  ///< per variable
  int unseen = 0;
};

/// Reads a log for `tree`'s variables and the given frames. Throws MeasurementLogError
/// naming the file, line, column and problem: unreadable file; no header; a column that
/// names no joint of the tree, a fixed or mimic joint, or no frame of `frames`; a
/// duplicate column; an actuated joint or a frame's x/y/z without a column; a point frame
/// with orientation columns or a target without all four; a cell that is not a finite
/// number, a row with the wrong number of cells, an empty joint cell, a frame partly empty,
/// a quaternion whose norm is off 1 by more than 1e-3.
MeasurementLog ReadMeasurementLog(const std::string& path, const KinematicTree& tree,
                                  const std::vector<LogFrame>& frames);

/// A log in the same format (17 significant digits; a frame not seen in a sample as empty
/// cells; efforts for the variables with `effort_logged`). `names` and `times` may be
/// empty.
std::string MeasurementLogText(const KinematicTree& tree, const std::vector<LogFrame>& frames,
                               const std::vector<TreeSample>& samples,
                               const std::vector<bool>& effort_logged,
                               const std::vector<std::string>& names = {},
                               const std::vector<double>& times = {});

/// Writes MeasurementLogText to `path`. Throws MeasurementLogError naming the file and the
/// system's reason when it cannot be written whole (checked when the file is closed).
void WriteMeasurementLog(const std::string& path, const KinematicTree& tree,
                         const std::vector<LogFrame>& frames,
                         const std::vector<TreeSample>& samples,
                         const std::vector<bool>& effort_logged,
                         const std::vector<std::string>& names = {},
                         const std::vector<double>& times = {});

}  // namespace twinbench
