#pragma once
// RAII owners for MuJoCo's model and data; the model is immutable once compiled except
// where sim/twin.cpp writes the twin's true geometry into it.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>

namespace twinbench {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Compiles an MJCF file; throws std::runtime_error with the file name and MuJoCo's message.
MjModelPtr LoadMjcf(const std::string& path);
MjDataPtr MakeData(const mjModel* model);
MjModelPtr CopyModel(const mjModel* model);

/// Id of a named MuJoCo object; throws std::runtime_error naming the object when absent.
int RequireId(const mjModel* model, mjtObj type, const std::string& name);

/// A world pose from MuJoCo's position (3) and row-major rotation matrix (9) arrays.
Eigen::Isometry3d PoseFromMj(const mjtNum* pos, const mjtNum* xmat);

}  // namespace twinbench
