#include "sim/identify_config.hpp"

#include <cmath>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

const FieldRange kOffsetMm = AbsAtMost(10000);

std::string FrameName(const Field& f) {
  const std::string name = f.String();
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
      f.Fail("expected a name of letters, digits, '_' and '-' (it names log columns " + name +
             ".x ...), got " + f.Describe());
    }
  }
  return name;
}

IdentifyFrameConfig ReadFrame(const Field& f) {
  IdentifyFrameConfig frame;
  f.ReadMap([&](MapReader& m) {
    frame.name = FrameName(m.Required("name"));
    frame.link = m.Required("link").String();
    const Field type = m.Required("type");
    const std::string t = type.String();
    if (t != "pose" && t != "point") type.Fail("expected pose or point, got " + type.Describe());
    frame.pose = t == "pose";
    if (const std::optional<Field> offset = m.Optional("offset")) {
      frame.offset = ReadPose(*offset, "xyz_mm", kFieldMetrePerMm,
                              {kOffsetMm, kOffsetMm, kOffsetMm}, Closed(-180, 180), false);
      if (!frame.pose && !frame.offset.linear().isIdentity(0.0)) {
        offset->Fail("a point has no orientation: give xyz_mm only");
      }
    }
  });
  return frame;
}

TreeGroup GroupName(const Field& f) {
  const std::string name = f.String();
  if (const std::optional<TreeGroup> g = TreeGroupFromName(name)) return *g;
  std::string allowed;
  for (const TreeGroup g : kTreeGroups)
    allowed += (allowed.empty() ? "" : ", ") + std::string(TreeGroupName(g));
  f.Fail("expected a parameter group (" + allowed + "), got " + f.Describe());
}

GroupConfig ReadGroup(const Field& f, const std::string& key) {
  GroupConfig g;
  g.key = key;
  if (f.node().IsScalar()) {
    g.group = GroupName(f);
    return g;
  }
  f.ReadMap([&](MapReader& m) {
    const Field group = m.Required("group");
    g.group = GroupName(group);
    if (const std::optional<Field> joints = m.Optional("joints")) {
      if (!IsJointGroup(g.group))
        joints->Fail(std::string(TreeGroupName(g.group)) + " takes no joints");
      for (const Field& j : joints->List()) g.joints.push_back(j.String());
      if (g.joints.empty()) joints->Fail("expected at least one joint, got an empty list");
    }
  });
  return g;
}

std::vector<RungConfig> ReadLadder(const Field& f) {
  std::vector<RungConfig> ladder;
  const std::vector<Field> rungs = f.List();
  if (rungs.empty()) f.Fail("expected at least one rung, got an empty list");
  std::vector<bool> used(std::size(kTreeGroups), false);
  for (std::size_t i = 0; i < rungs.size(); ++i) {
    RungConfig rung;
    rung.key = "ladder[" + std::to_string(i) + "]";
    rungs[i].ReadMap([&](MapReader& m) {
      rung.name = m.Required("name").String();
      const Field add = m.Required("add");
      const std::vector<Field> groups = add.List();
      if (groups.empty()) add.Fail("expected at least one parameter group, got an empty list");
      for (std::size_t k = 0; k < groups.size(); ++k) {
        GroupConfig g = ReadGroup(groups[k], rung.key + ".add[" + std::to_string(k) + "]");
        const int gi = static_cast<int>(g.group);
        if (used[gi]) {
          groups[k].Fail(std::string("group ") + TreeGroupName(g.group) +
                         " is in an earlier rung already (rungs are cumulative)");
        }
        used[gi] = true;
        rung.add.push_back(std::move(g));
      }
    });
    ladder.push_back(std::move(rung));
  }
  return ladder;
}

void ReadPriors(const Field& f, IdentifyConfig& c) {
  f.ReadMap([&](MapReader& m) {
    for (const TreeGroup g : kTreeGroups) {
      const std::optional<Field> p = m.Optional(TreeGroupName(g));
      if (!p) continue;
      GroupPrior prior;
      YamlFields::Read(*p, [&](YamlFields& pf) {
        pf.Number("length_mm", prior.length, OpenClosed(0, 1e4), kFieldMetrePerMm);
        pf.Number("angle_deg", prior.angle, OpenClosed(0, 180), kFieldRadPerDeg);
        pf.Number("compliance_rad_per_nm", prior.compliance, OpenClosed(0, 1));
      });
      c.priors.emplace_back(g, prior);
    }
  });
}

void ReadLoads(const Field& f, IdentifyConfig& c) {
  YamlFields::Read(f, [&](YamlFields& lf) {
    bool measured = false;
    lf.Flag("torques", measured, "measured", "gravity");
    c.torques = measured ? TorqueSource::kMeasured : TorqueSource::kGravity;
    lf.Numbers<3>("gravity_mps2", c.gravity, AbsAtMost(100));
    lf.Map("payload", [&](YamlFields& pf) {
      const std::optional<Field> link = pf.Raw("link");
      if (!link) pf.map().Fail("missing required key link");
      c.payload_link = link->String();
      pf.Number("mass_kg", c.payload_mass, Closed(0, 1000));
      pf.Numbers<3>("com_mm", c.payload_com, kOffsetMm, kFieldMetrePerMm);
    });
  });
}

}  // namespace

IdentifyConfig LoadIdentifyConfig(const std::string& path) {
  IdentifyConfig c;
  c.path = path;
  const Field root(c.path, LoadYamlDocument(path), "");
  root.ReadMap([&](MapReader& m) {
    c.urdf_path = ExistingFile(m.Required("urdf"));
    if (const std::optional<Field> log = m.Optional("log")) c.log_path = ExistingFile(*log);
    if (const std::optional<Field> truth = m.Optional("truth")) c.truth_path = ExistingFile(*truth);
    const Field frames = m.Required("frames");
    for (const Field& f : frames.List()) {
      IdentifyFrameConfig frame = ReadFrame(f);
      for (const IdentifyFrameConfig& other : c.frames) {
        if (other.name == frame.name) f.Fail("frame '" + frame.name + "' twice");
      }
      c.frames.push_back(std::move(frame));
    }
    if (c.frames.empty()) frames.Fail("expected at least one measured frame, got an empty list");
    if (const std::optional<Field> base = m.Optional("base_guess")) {
      if (!(base->node().IsScalar() && base->node().Scalar() == "auto")) {
        c.base_guess = ReadPose(*base, "xyz_mm", kFieldMetrePerMm,
                                {kOffsetMm, kOffsetMm, kOffsetMm}, Closed(-180, 180), true);
      }
    }
    TreeIdentificationSettings& s = c.settings;
    if (const std::optional<Field> noise = m.Optional("noise")) {
      YamlFields::Read(*noise, [&](YamlFields& nf) {
        nf.Number("sigma_mm", s.sigma_t, OpenClosed(0, 100), kFieldMetrePerMm);
        nf.Number("sigma_deg", s.sigma_rot, OpenClosed(0, 90), kFieldRadPerDeg);
        nf.Flag("estimate", s.estimate_noise, "estimated", "fixed");
      });
    }
    if (const std::optional<Field> loads = m.Optional("loads")) ReadLoads(*loads, c);
    if (const std::optional<Field> ladder = m.Optional("ladder")) c.ladder = ReadLadder(*ladder);
    if (const std::optional<Field> priors = m.Optional("priors")) ReadPriors(*priors, c);
    if (const std::optional<Field> cv = m.Optional("cross_validation")) {
      YamlFields::Read(*cv, [&](YamlFields& cf) {
        cf.Int("folds", s.folds, 0, 100);
        cf.CheckKey("folds", s.folds != 1, "expected 0 (none) or at least 2 folds");
        int seed = static_cast<int>(s.seed);
        cf.Int("seed", seed, 0, 1 << 30);
        s.seed = static_cast<unsigned>(seed);
      });
    }
    if (const std::optional<Field> fit = m.Optional("fit")) {
      YamlFields::Read(*fit, [&](YamlFields& ff) {
        ff.Number("huber_sigmas", s.huber_sigmas, Closed(0, 100));
        if (ff.Number("outlier_sigmas", s.outlier_sigmas, Closed(0, 1000))) {
          ff.CheckKey("outlier_sigmas", s.outlier_sigmas == 0.0 || s.outlier_sigmas >= 4.0,
                      "expected 0 (off) or at least 4");
        }
        ff.Int("max_iterations", s.max_iterations, 1, 10000);
        ff.Number("identifiability_tolerance", s.identifiability_tolerance, OpenClosed(0, 1));
        ff.Number("min_sensitivity", s.min_sensitivity, Closed(0, 100));
        ff.Int("threads", s.threads, 1, 256);
      });
    }
  });
  return c;
}

}  // namespace twinbench
