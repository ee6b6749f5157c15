#include "tools/engine/identify_engine.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/identification/tree_simulation.hpp"
#include "core/math/pose.hpp"
#include "sim/urdf_tree.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/engine/output_file.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

nlohmann::json PoseOut(const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return {{"xyz_m", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

Eigen::Isometry3d PoseIn(const JsonIn& j) {
  j.OnlyKeys({"xyz_m", "quaternion_xyzw"});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = j.At("xyz_m").Numbers<3>();
  if (const std::optional<JsonIn> q = j.Find("quaternion_xyzw")) {
    const Eigen::Vector4d v = q->Numbers<4>();
    if (std::abs(v.norm() - 1.0) > 1e-6) q->Fail("expected a unit quaternion");
    T.linear() = Eigen::Quaterniond(v[3], v[0], v[1], v[2]).normalized().toRotationMatrix();
  }
  return T;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UrdfError(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::vector<LadderRung> ResolveIdentifyLadder(const IdentifyConfig& c, const TreeProblem& problem) {
  const KinematicTree& tree = *problem.tree;
  std::vector<LadderRung> out;
  if (c.ladder.empty()) {
    // Geometry: dh where the origin is a modified DH row, origins on every other joint.
    const std::vector<int> dh = GroupJoints(problem, TreeGroup::kDh);
    std::vector<int> others;
    for (int j : GroupJoints(problem, TreeGroup::kOrigins)) {
      if (std::find(dh.begin(), dh.end(), j) == dh.end()) others.push_back(j);
    }
    std::vector<GroupSelection> geometry;
    if (!dh.empty()) geometry.push_back({TreeGroup::kDh, dh});
    if (!others.empty()) geometry.push_back({TreeGroup::kOrigins, others});
    out.push_back({"base and frames", {{TreeGroup::kBase, {}}, {TreeGroup::kFrames, {}}}});
    out.push_back({"+ joint offsets", {{TreeGroup::kJointOffsets, {}}}});
    out.push_back({"+ geometry", geometry});
    out.push_back({"+ compliance", {{TreeGroup::kCompliance, {}}}});
  } else {
    for (const RungConfig& r : c.ladder) {
      LadderRung rung;
      rung.name = r.name;
      for (const GroupConfig& g : r.add) {
        GroupSelection sel;
        sel.group = g.group;
        for (const std::string& name : g.joints) {
          const std::optional<int> j = tree.FindJoint(name);
          if (!j) {
            throw IdentifyInputError(c.path + ": " + g.key + ".joints: no joint '" + name +
                                     "' in " + c.urdf_path);
          }
          sel.joints.push_back(*j);
        }
        rung.add.push_back(std::move(sel));
      }
      out.push_back(std::move(rung));
    }
  }
  return out;
}

std::vector<MeasuredFrame> ConfigFrames(const IdentifyConfig& c, const KinematicTree& tree) {
  std::vector<MeasuredFrame> out;
  for (std::size_t f = 0; f < c.frames.size(); ++f) {
    const IdentifyFrameConfig& fc = c.frames[f];
    const std::optional<int> link = tree.FindLink(fc.link);
    if (!link) {
      throw IdentifyInputError(c.path + ": frames[" + std::to_string(f) + "].link: no link '" +
                               fc.link + "' in " + c.urdf_path);
    }
    out.push_back({fc.name, *link, fc.pose, fc.offset});
  }
  return out;
}

TreeLoad ConfigLoad(const IdentifyConfig& c, const KinematicTree& tree) {
  TreeLoad load;
  load.source = c.torques;
  load.gravity = c.gravity;
  if (!c.payload_link.empty()) {
    const std::optional<int> l = tree.FindLink(c.payload_link);
    if (!l) {
      throw IdentifyInputError(c.path + ": loads.payload.link: no link '" + c.payload_link +
                               "' in " + c.urdf_path);
    }
    load.payload_link = *l;
    load.payload_mass = c.payload_mass;
    load.payload_com = c.payload_com;
  }
  return load;
}

TruthSidecar ReadTruthSidecar(const std::string& path) {
  const nlohmann::json doc = ParseJsonFile(path);
  const JsonIn root(doc, path);
  root.OnlyKeys({"schema", "source", "base", "frames", "parameters", "geometry"});
  if (root.At("schema").String() != "twinbench.identify_truth/1") {
    root.At("schema").Fail("expected twinbench.identify_truth/1");
  }
  TruthSidecar t;
  t.path = path;
  if (const std::optional<JsonIn> s = root.Find("source")) t.source = s->String();
  t.base = PoseIn(root.At("base"));
  for (const auto& [name, f] : root.At("frames").Members()) t.frames[name] = PoseIn(f);
  for (const auto& [name, v] : root.At("parameters").Members()) t.parameters[name] = v.Number();
  if (const std::optional<JsonIn> g = root.Find("geometry")) {
    for (const auto& [joint, group] : g->Members()) {
      const std::string s = group.String();
      if (s != "dh" && s != "origins") group.Fail("expected dh or origins");
      t.geometry[joint] = s;
    }
  }
  return t;
}

void WriteTruthSidecar(const std::string& path, const TruthSidecar& t) {
  nlohmann::json j;
  j["schema"] = "twinbench.identify_truth/1";
  j["source"] = t.source;
  j["base"] = PoseOut(t.base);
  j["frames"] = nlohmann::json::object();
  for (const auto& [name, T] : t.frames) j["frames"][name] = PoseOut(T);
  j["parameters"] = nlohmann::json::object();
  for (const auto& [name, v] : t.parameters) j["parameters"][name] = v;
  j["geometry"] = nlohmann::json::object();
  for (const auto& [joint, g] : t.geometry) j["geometry"][joint] = g;
  WriteFileAtomically(path, j.dump(2) + "\n");
}

IdentifyInputs LoadIdentifyInputs(const std::string& config_path, const std::string& log_path,
                                  const std::string& truth_path) {
  IdentifyInputs in;
  in.config = LoadIdentifyConfig(config_path);
  const IdentifyConfig& c = in.config;
  in.urdf_xml = ReadText(c.urdf_path);
  in.tree = std::make_shared<const KinematicTree>(ParseUrdfTree(in.urdf_xml, c.urdf_path));
  in.robot_name = UrdfRobotName(in.urdf_xml, c.urdf_path);
  const KinematicTree& tree = *in.tree;
  const std::string log = log_path.empty() ? c.log_path : log_path;
  if (log.empty()) {
    throw IdentifyInputError(c.path + ": no measurement log: name one (key log) or give --log");
  }
  in.problem.tree = in.tree.get();
  in.problem.frames = ConfigFrames(c, tree);
  std::vector<LogFrame> frames;
  for (const MeasuredFrame& f : in.problem.frames) frames.push_back({f.name, f.pose});
  in.log = ReadMeasurementLog(log, tree, frames);
  in.problem.samples = in.log.samples;
  if (in.problem.samples.empty()) {
    throw IdentifyInputError(log + ": no sample in which any measured frame is seen");
  }
  in.problem.load = ConfigLoad(c, tree);
  if (c.base_guess) {
    in.problem.base = *c.base_guess;
  } else {
    try {
      in.problem.base = EstimateBase(in.problem);
    } catch (const std::invalid_argument& e) {
      throw IdentifyInputError(log + ": " + e.what());
    }
    in.base_estimated = true;
  }
  in.ladder = ResolveIdentifyLadder(c, in.problem);
  // Compliance on measured efforts needs them logged for its joints.
  if (c.torques == TorqueSource::kMeasured) {
    for (LadderRung& rung : in.ladder) {
      for (GroupSelection& sel : rung.add) {
        if (sel.group != TreeGroup::kCompliance) continue;
        const bool named = !sel.joints.empty();
        std::vector<int> joints = named ? sel.joints : GroupJoints(in.problem, sel.group);
        std::vector<int> kept;
        for (int j : joints) {
          const std::optional<int> v = tree.VariableOf(j);
          const bool logged =
              v && *v < static_cast<int>(in.log.effort_logged.size()) && in.log.effort_logged[*v];
          if (logged) {
            kept.push_back(j);
          } else if (named) {
            throw IdentifyInputError(log + ": no column '" + tree.joints()[j].name +
                                     ".effort': the compliance of '" + tree.joints()[j].name +
                                     "' on measured torques needs it (" + c.path +
                                     ": loads.torques)");
          }
        }
        if (kept.empty()) {
          throw IdentifyInputError(log +
                                   ": no effort column, but the compliance is to be fitted "
                                   "on measured torques (" +
                                   c.path + ": loads.torques)");
        }
        sel.joints = kept;
      }
    }
  }
  const std::string truth = truth_path.empty() ? c.truth_path : truth_path;
  if (!truth.empty()) in.truth = ReadTruthSidecar(truth);
  return in;
}

namespace {

// The injected truth as a model of the log's robot: the true base and frames, and every
// joint parameter the sidecar gives (offsets, dh or origins as its geometry says, compliance
// where it is not zero). nullopt when a measured frame has no truth.
struct TrueModel {
  TreeProblem problem;
  std::vector<TreeParameter> parameters;
  Eigen::VectorXd x;
};

std::optional<TrueModel> TrueModelOf(const IdentifyInputs& in) {
  const TruthSidecar& t = *in.truth;
  const KinematicTree& tree = *in.tree;
  TrueModel m;
  m.problem = in.problem;
  m.problem.base = t.base;
  for (MeasuredFrame& f : m.problem.frames) {
    const auto it = t.frames.find(f.name);
    if (it == t.frames.end()) return std::nullopt;
    f.offset = it->second;
    if (!f.pose) f.offset.linear().setIdentity();
  }
  auto given = [&](const std::string& name) { return t.parameters.count(name) > 0; };
  std::vector<GroupSelection> selections;
  for (const TreeGroup g :
       {TreeGroup::kJointOffsets, TreeGroup::kDh, TreeGroup::kOrigins, TreeGroup::kCompliance}) {
    GroupSelection sel{g, {}};
    for (const int j : GroupJoints(m.problem, g)) {
      const std::string& name = tree.joints()[j].name;
      if (g == TreeGroup::kDh || g == TreeGroup::kOrigins) {
        const auto geo = t.geometry.find(name);
        if (geo == t.geometry.end() || geo->second != TreeGroupName(g)) continue;
      }
      if (g == TreeGroup::kCompliance) {
        const auto c = t.parameters.find("compliance." + name);
        if (c == t.parameters.end() || c->second == 0.0) continue;
      }
      sel.joints.push_back(j);
    }
    if (!sel.joints.empty()) selections.push_back(sel);
  }
  try {
    m.parameters = TreeParameters(m.problem, selections, {});
  } catch (const std::invalid_argument& e) {
    throw IdentifyInputError(t.path + ": " + e.what());
  }
  m.x = Eigen::VectorXd::Zero(m.parameters.size());
  for (std::size_t k = 0; k < m.parameters.size(); ++k) {
    if (given(m.parameters[k].name)) m.x[k] = t.parameters.at(m.parameters[k].name);
  }
  return m;
}

// The truth in each rung's own terms: the rung fitted without noise to what the true model
// predicts at the log's samples (the blocks the log has). A parameter that absorbs a
// dropped one, or that stands in for an error the rung does not model, takes its share;
// an estimate is judged against this, and its distance from the raw truth shows the share.
std::optional<TreeIdentification> ProjectTruth(const IdentifyInputs& in,
                                               const TreeIdentificationSettings& settings) {
  const std::optional<TrueModel> m = TrueModelOf(in);
  if (!m) return std::nullopt;
  TreeProblem projected = in.problem;
  const TreeMeasurementModel model(m->problem, m->parameters);
  for (int s = 0; s < model.NumSamples(); ++s) {
    for (std::size_t f = 0; f < projected.frames.size(); ++f) {
      std::optional<Eigen::Isometry3d>& meas = projected.samples[s].measured[f];
      if (!meas) continue;
      meas = model.Predict(s, static_cast<int>(f), m->x);
      if (!projected.frames[f].pose) meas->linear().setIdentity();
    }
  }
  TreeIdentificationSettings exact = settings;
  exact.folds = 0;
  exact.huber_sigmas = 0.0;
  exact.outlier_sigmas = 0.0;
  exact.estimate_noise = false;
  return IdentifyTree(projected, exact);
}

std::vector<EstimateTruth> TruthOf(const IdentifyInputs& in, const RungResult& rung,
                                   const RungResult* projected) {
  const TruthSidecar& t = *in.truth;
  const KinematicTree& tree = *in.tree;
  std::vector<EstimateTruth> out;
  for (std::size_t i = 0; i < rung.parameters.size(); ++i) {
    const TreeEstimate& e = rung.parameters[i];
    const TreeParameter& p = e.parameter;
    EstimateTruth et;
    if (p.group == TreeGroup::kBase) {
      et.known = true;
      et.value = CorrectionOf(in.problem.base.inverse() * t.base)[p.component];
    } else if (p.group == TreeGroup::kFrames) {
      const MeasuredFrame& f = in.problem.frames[p.frame];
      const auto it = t.frames.find(f.name);
      if (it != t.frames.end()) {
        et.known = true;
        et.value = f.pose ? CorrectionOf(f.offset.inverse() * it->second)[p.component]
                          : (it->second.translation() - f.offset.translation())[p.component];
      }
    } else {
      bool in_its_terms = true;
      if (p.group == TreeGroup::kDh || p.group == TreeGroup::kOrigins) {
        const auto g = t.geometry.find(tree.joints()[p.joint].name);
        const std::string given = g == t.geometry.end() ? "" : g->second;
        in_its_terms = given == TreeGroupName(p.group);
      }
      if (in_its_terms) {
        const auto it = t.parameters.find(p.name);
        et.known = true;
        et.value = it == t.parameters.end() ? 0.0 : it->second;
      }
    }
    // The same rung on the same samples: the same parameters in the same order.
    if (projected && i < projected->parameters.size() &&
        projected->parameters[i].parameter.name == p.name) {
      const TreeEstimate& pe = projected->parameters[i];
      et.projected_known = true;
      et.projected = pe.value;
      et.judged = e.identifiable && pe.identifiable;
    }
    out.push_back(et);
  }
  return out;
}

}  // namespace

namespace {

std::vector<std::string> FrameLinks(const IdentifyInputs& in) {
  std::vector<std::string> out;
  for (const MeasuredFrame& f : in.problem.frames) {
    std::string name = f.name;
    while (in.tree->FindLink(name)) name += "_tracked";
    out.push_back(name);
  }
  return out;
}

std::string CalibrationComment(const IdentifyInputs& in, const RungResult& rung) {
  std::ostringstream c;
  c.precision(6);
  c << "Calibrated by twinbench identify from " << in.log.path << " (" << in.problem.samples.size()
    << " samples), rung '" << rung.name
    << "': joint origins corrected, joint offsets folded into them, the measured frames added as "
       "fixed links. Tracker frame to "
    << in.tree->links()[in.tree->root()].name << ": xyz_m " << rung.base.translation().transpose()
    << ", rpy_deg " << (RpyFromRotation(rung.base.linear()) / kDeg).transpose() << ".";
  bool any = false;
  for (const TreeEstimate& e : rung.parameters) {
    if (e.parameter.group != TreeGroup::kCompliance || !e.identifiable || !(e.value > 0.0))
      continue;
    c << (any ? "; " : " Joint stiffness (URDF cannot hold it): ")
      << in.tree->joints()[e.parameter.joint].name << " " << 1.0 / e.value << " "
      << (e.parameter.unit == "rad/Nm" ? "Nm/rad" : "N/m");
    any = true;
  }
  if (any) c << ".";
  return c.str();
}

}  // namespace

IdentifyResult RunIdentify(const IdentifyInputs& in, const LadderProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  IdentifyResult out;
  TreeIdentificationSettings settings = in.config.settings;
  settings.ladder = in.ladder;
  settings.priors = in.config.priors;
  try {
    out.identification = IdentifyTree(in.problem, settings, progress);
  } catch (const std::invalid_argument& e) {
    throw IdentifyInputError(in.log.path + ": " + e.what());
  }
  if (in.truth) {
    std::optional<TreeIdentification> projected;
    try {
      projected = ProjectTruth(in, settings);
    } catch (const std::invalid_argument& e) {
      throw IdentifyInputError(in.truth->path + ": " + e.what());
    }
    const auto& rungs = out.identification.rungs;
    for (std::size_t k = 0; k < rungs.size(); ++k) {
      out.truth.push_back(TruthOf(in, rungs[k], projected ? &projected->rungs[k] : nullptr));
    }
  }
  const RungResult& last = out.identification.rungs.back();
  out.frame_links = FrameLinks(in);
  out.calibrated =
      std::make_shared<const KinematicTree>(CalibratedTree(in.problem, last, out.frame_links));
  out.calibrated_urdf =
      RewriteUrdf(in.urdf_xml, in.config.urdf_path, *out.calibrated, CalibrationComment(in, last));
  // Read it back: its FK of the frame links with the compliance applied is the fit.
  const KinematicTree back = ParseUrdfTree(out.calibrated_urdf, "the calibrated URDF");
  std::vector<TreeParameter> params;
  for (const TreeEstimate& e : last.parameters) params.push_back(e.parameter);
  const TreeMeasurementModel model(in.problem, params);
  const Eigen::VectorXd c = RungCompliance(in.problem, last);
  for (int s = 0; s < model.NumSamples(); ++s) {
    // theta = q + c tau on the joints with a compliance (the others may have no load logged).
    Eigen::VectorXd q = in.problem.samples[s].q;
    for (int v = 0; v < q.size(); ++v) {
      if (c[v] != 0.0) q[v] += c[v] * model.Load(s)[v];
    }
    for (std::size_t f = 0; f < in.problem.frames.size(); ++f) {
      const Eigen::Isometry3d fk = last.base * back.LinkPose(back.LinkIndex(out.frame_links[f]), q);
      const Eigen::Isometry3d pred = model.Predict(s, static_cast<int>(f), last.x);
      // NaN-propagating maxima: a broken read-back must not pass as 0.
      const double dt = (fk.translation() - pred.translation()).norm();
      if (!(dt <= out.urdf_check_t)) out.urdf_check_t = dt;
      if (in.problem.frames[f].pose) {
        const double dr = RotationAngle(fk.linear().transpose() * pred.linear());
        if (!(dr <= out.urdf_check_r)) out.urdf_check_r = dr;
      }
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace twinbench
