#pragma once
// Target calibration recordings (README "Target calibration logs"): a CSV file with a header
// line and one row per pose, the turning joints' commanded angles (rad) and each target's
// pose in the tracker's frame as in a measurement log (`<frame>.x .y .z` m, `.qx .qy .qz
// .qw`); optional `sample` and `time` columns, other columns ignored. What
// `calibrate-target` reads and `target-log` writes.

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

namespace twinbench {

/// A calibration log that cannot be read: the file, line, column and problem. Exit code 2.
class CalibrationLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One frame's poses with the joints' angles, row by row.
struct CalibrationLog {
  std::vector<std::string> joints;          ///< as asked for
  std::vector<std::vector<double>> angles;  ///< per row, one per joint (rad)
  std::vector<Eigen::Isometry3d> T_art_target;
  std::vector<int> lines;  ///< the file's line of each row
};

/// The rows of `frame` and the `joints`' columns. Throws CalibrationLogError: a column
/// missing (listing the frames and columns the log has), a cell that is not a finite
/// number, a quaternion off unit norm by more than 1e-3, an empty cell (the grid needs
/// every pose seen).
CalibrationLog ReadCalibrationLog(const std::string& path, const std::string& frame,
                                  const std::vector<std::string>& joints);

/// Writes a log of one frame (17 significant digits).
void WriteCalibrationLog(const std::string& path, const std::string& frame,
                         const CalibrationLog& log);

}  // namespace twinbench
