#include "sim/mujoco_handles.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

namespace twinbench {

namespace {

// LoadMjcf's state: one model load at a time in the process (twins of a study are made on
// several threads), and the models compiled while a scope lives.
struct MjcfCache {
  std::mutex mu;
  int scopes = 0;
  std::map<std::string, MjModelPtr> models;
};

MjcfCache& Cache() {
  static MjcfCache cache;
  return cache;
}

MjModelPtr Compile(const std::string& path) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!m) throw std::runtime_error(path + ": MuJoCo could not load the model: " + error);
  if (error[0] != '\0') {
    mj_deleteModel(m);
    throw std::runtime_error(path + ": MuJoCo warning while loading the model: " + error);
  }
  return MjModelPtr(m);
}

}  // namespace

MjModelPtr LoadMjcf(const std::string& path) {
  MjcfCache& cache = Cache();
  std::lock_guard<std::mutex> lock(cache.mu);
  if (cache.scopes == 0) return Compile(path);
  auto it = cache.models.find(path);
  if (it == cache.models.end()) it = cache.models.emplace(path, Compile(path)).first;
  return CopyModel(it->second.get());
}

MjcfCacheScope::MjcfCacheScope() {
  MjcfCache& cache = Cache();
  std::lock_guard<std::mutex> lock(cache.mu);
  ++cache.scopes;
}

MjcfCacheScope::~MjcfCacheScope() {
  MjcfCache& cache = Cache();
  std::lock_guard<std::mutex> lock(cache.mu);
  if (--cache.scopes == 0) cache.models.clear();
}

MjDataPtr MakeData(const mjModel* model) {
  mjData* d = mj_makeData(model);
  if (!d) throw std::runtime_error("MuJoCo could not allocate mjData");
  return MjDataPtr(d);
}

MjModelPtr CopyModel(const mjModel* model) {
  mjModel* m = mj_copyModel(nullptr, model);
  if (!m) throw std::runtime_error("MuJoCo could not copy the model");
  return MjModelPtr(m);
}

int RequireId(const mjModel* model, mjtObj type, const std::string& name) {
  const int id = mj_name2id(model, type, name.c_str());
  if (id < 0) {
    throw std::runtime_error("the MuJoCo model has no " + std::string(mju_type2Str(type)) +
                             " named '" + name + "'");
  }
  return id;
}

Eigen::Isometry3d PoseFromMj(const mjtNum* pos, const mjtNum* xmat) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
  T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  return T;
}

}  // namespace twinbench
