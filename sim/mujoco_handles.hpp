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
/// While an MjcfCacheScope lives, each path is compiled once and later calls get copies.
MjModelPtr LoadMjcf(const std::string& path);

/// While one lives (anywhere in the process), LoadMjcf compiles each path once and hands out
/// copies of that model (mj_copyModel: the same model bit for bit, without parsing and
/// generating textures and meshes again: 90 ms -> ~5 ms for the twin). For runs that make
/// many twins of files that do not change meanwhile: a campaign's workers and its tracker
/// twin, a study's twins. The cache empties when the last scope ends.
class MjcfCacheScope {
 public:
  MjcfCacheScope();
  ~MjcfCacheScope();
  MjcfCacheScope(const MjcfCacheScope&) = delete;
  MjcfCacheScope& operator=(const MjcfCacheScope&) = delete;
};
MjDataPtr MakeData(const mjModel* model);
MjModelPtr CopyModel(const mjModel* model);

/// Id of a named MuJoCo object; throws std::runtime_error naming the object when absent.
int RequireId(const mjModel* model, mjtObj type, const std::string& name);

/// A world pose from MuJoCo's position (3) and row-major rotation matrix (9) arrays.
Eigen::Isometry3d PoseFromMj(const mjtNum* pos, const mjtNum* xmat);

}  // namespace twinbench
