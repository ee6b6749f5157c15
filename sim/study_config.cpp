#include "sim/study_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <random>

#include "sim/scenario.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

constexpr StudyJob kStudyJobs[] = {StudyJob::kCampaign, StudyJob::kRecover, StudyJob::kIdentify};
// The stream of a twin's draws (its scenario seed first, then each varied key in turn).
constexpr unsigned kTwinStream = 0x57d7u;

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

// The node at `key` in `root` (a resolved scenario), or an invalid node when absent.
YAML::Node Lookup(const YAML::Node& root, const std::string& key) {
  YAML::Node n = YAML::Clone(root);
  for (const std::string& part : SplitKey(key)) {
    if (!n.IsMap() || !n[part]) return YAML::Node(YAML::NodeType::Undefined);
    n = n[part];
  }
  return n;
}

// The base scenario resolved, its file keys made absolute (the twin's scenario is written
// elsewhere).
YAML::Node ResolvedBase(const std::string& base) {
  YAML::Node doc = YAML::Load(ResolvedScenarioYaml(base));
  const fs::path dir = fs::path(base).parent_path();
  auto absolute = [&](const std::string& s) { return (dir / s).lexically_normal().string(); };
  if (doc["model"] && doc["model"].IsMap()) {
    for (const char* key : {"mjcf", "urdf"}) {
      if (doc["model"][key]) doc["model"][key] = absolute(doc["model"][key].as<std::string>());
    }
  }
  if (doc["verification"] && doc["verification"]["model_from"]) {
    doc["verification"]["model_from"] =
        absolute(doc["verification"]["model_from"].as<std::string>());
  }
  return doc;
}

std::string Format(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

// Uniform in (0, 1) from 53 bits: the same on every platform (std's distributions are not).
double Uniform01(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

std::string Draw(const StudyDistribution& d, std::mt19937_64& rng, double factor) {
  using Kind = StudyDistribution::Kind;
  switch (d.kind) {
    case Kind::kNormal: {
      // Box-Muller, two uniforms per draw.
      const double u1 = Uniform01(rng), u2 = Uniform01(rng);
      return Format(factor *
                    (d.a + d.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * M_PI * u2)));
    }
    case Kind::kUniform:
      return Format(factor * (d.a + (d.b - d.a) * Uniform01(rng)));
    case Kind::kLogUniform:
      return Format(factor *
                    std::exp(std::log(d.a) + (std::log(d.b) - std::log(d.a)) * Uniform01(rng)));
    case Kind::kChoice: {
      const std::size_t i = std::min(d.choices.size() - 1,
                                     static_cast<std::size_t>(Uniform01(rng) * d.choices.size()));
      return d.choices[i];
    }
  }
  return "";
}

// The number of elements a key of the base holds: 0 for a scalar, n for a list of n scalars.
int ElementsOf(const YAML::Node& n, const Field& where, const std::string& what) {
  if (n.IsScalar()) return 0;
  if (n.IsSequence()) {
    for (const auto& e : n) {
      if (!e.IsScalar()) where.Fail(what + " is a list of lists or maps: vary its elements' keys");
    }
    return static_cast<int>(n.size());
  }
  where.Fail(what + " is a map: vary the keys inside it (e.g. errors.docking.xyz_mm)");
}

StudyDistribution ReadDistribution(const Field& f, const YAML::Node& base, const std::string& key) {
  StudyDistribution d;
  using Kind = StudyDistribution::Kind;
  f.ReadMap([&](MapReader& m) {
    const std::pair<const char*, Kind> kinds[] = {{"normal", Kind::kNormal},
                                                  {"uniform", Kind::kUniform},
                                                  {"log_uniform", Kind::kLogUniform},
                                                  {"choice", Kind::kChoice}};
    int given = 0;
    for (const auto& [name, kind] : kinds) {
      const std::optional<Field> k = m.Optional(name);
      if (!k) continue;
      ++given;
      d.kind = kind;
      if (kind == Kind::kChoice) {
        for (const Field& c : k->List()) d.choices.push_back(c.String());
        if (d.choices.empty()) k->Fail("expected at least one value, got an empty list");
      } else {
        const Eigen::Vector2d ab = k->Numbers<2>(AnyFinite());
        d.a = ab[0];
        d.b = ab[1];
        if (kind == Kind::kNormal && d.b < 0) k->Fail("expected [mean, sigma] with sigma >= 0");
        if (kind != Kind::kNormal && !(d.a < d.b)) k->Fail("expected [lo, hi] with lo < hi");
        if (kind == Kind::kLogUniform && d.a <= 0) k->Fail("expected [lo, hi] with 0 < lo");
      }
    }
    if (given != 1) {
      f.Fail(
          "expected exactly one of normal: [mean, sigma], uniform: [lo, hi], log_uniform: [lo, "
          "hi], choice: [values]");
    }
    const YAML::Node at = Lookup(base, key);
    if (const std::optional<Field> size = m.Optional("size")) {
      d.size = size->Int(0, 1000);
    } else if (at.IsDefined()) {
      d.size = ElementsOf(at, f, "the base's " + key);
    } else {
      f.Fail("the base scenario has no " + key +
             ": give size: (0 for a number, n for a list of n)");
    }
    if (const std::optional<Field> times = m.Optional("times")) {
      if (d.kind == Kind::kChoice) times->Fail("a choice cannot be scaled");
      d.times = times->String();
      const YAML::Node t = Lookup(base, d.times);
      if (!t.IsDefined()) times->Fail("the base scenario has no " + d.times);
      const int n = ElementsOf(t, *times, "the base's " + d.times);
      if (n != d.size) {
        times->Fail("the base's " + d.times + " has " + std::to_string(n) + " elements, " + key +
                    " " + std::to_string(d.size));
      }
    }
  });
  return d;
}

}  // namespace

const char* StudyJobName(StudyJob job) {
  switch (job) {
    case StudyJob::kCampaign:
      return "campaign";
    case StudyJob::kRecover:
      return "recover";
    case StudyJob::kIdentify:
      return "identify";
  }
  return "unknown";
}

bool StudyConfig::Has(StudyJob job) const {
  return std::find(jobs.begin(), jobs.end(), job) != jobs.end();
}

StudyConfig LoadStudyConfig(const std::string& path) {
  StudyConfig c;
  c.path = path;
  const Field root(c.path, LoadYamlDocument(path), "");
  root.ReadMap([&](MapReader& m) {
    const Field base = m.Required("base");
    c.base = fs::absolute(ExistingFile(base)).lexically_normal().string();
    YAML::Node resolved;
    try {
      resolved = ResolvedBase(c.base);
    } catch (const YamlError& e) {
      base.Fail(std::string("the base scenario does not read: ") + e.what());
    }
    YAML::Emitter emitted;
    emitted << resolved;
    c.base_yaml = emitted.c_str();
    YamlFields f(root, m);
    if (!f.Int("twins", c.twins, 1, 1000000)) m.Required("twins");
    if (const std::optional<Field> seed = m.Optional("seed")) c.seed = seed->Unsigned();
    f.Bool("vary_seed", c.vary_seed);
    if (f.Names("jobs", c.jobs, kStudyJobs, &StudyJobName, "job")) {
      if (!c.Has(StudyJob::kCampaign) && c.Has(StudyJob::kRecover)) {
        m.Required("jobs").Fail("recover needs the campaign's poses: list campaign too");
      }
    }
    f.Int("poses", c.poses, 1, 100000);
    f.Names("methods", c.methods, AllMethods(), &MethodName, "method");
    f.Map("identify", [&](auto& g) {
      g.Int("samples", c.identify_samples, 20, 100000);
      g.Int("frames", c.identify_frames, 1, 100);
      g.Number("payload_kg", c.identify_payload_kg, Closed(0, 50));
    });
    if (const std::optional<Field> vary = m.Optional("vary")) {
      if (!vary->node().IsMap())
        vary->Fail("expected a map of scenario keys, got " + vary->Describe());
      for (const auto& kv : vary->node()) {
        if (!kv.first.IsScalar()) {
          vary->Fail("expected scenario keys, got a key that is " +
                     Field(vary->file(), kv.first, "").Describe());
        }
        const std::string key = kv.first.Scalar();
        const Field d = vary->Child(key, kv.second);
        if (key == "seed")
          d.Fail("the scenario seed is drawn per twin (vary_seed), not varied here");
        if (key.rfind("model.", 0) == 0 || key == "model" || key.rfind("poses", 0) == 0) {
          d.Fail("the model files and the scenario's poses cannot vary");
        }
        for (const StudyVariation& v : c.vary) {
          if (v.key == key) d.Fail("varied twice");
        }
        c.vary.push_back({key, ReadDistribution(d, resolved, key)});
      }
    }
  });
  return c;
}

TwinDraw DrawTwin(const StudyConfig& config, int twin) {
  TwinDraw out;
  out.twin = twin;
  YAML::Node doc = YAML::Load(config.base_yaml);
  std::seed_seq seq{config.seed, kTwinStream, static_cast<unsigned>(twin)};
  std::mt19937_64 rng(seq);
  // The seed is drawn even when it is not used, so that the other draws do not depend on it.
  const unsigned drawn_seed = static_cast<unsigned>(rng() % 2147483646u) + 1u;
  out.scenario_seed =
      config.vary_seed ? drawn_seed : (doc["seed"] ? doc["seed"].as<unsigned>() : 1u);
  doc["seed"] = out.scenario_seed;
  for (const StudyVariation& v : config.vary) {
    const StudyDistribution& d = v.distribution;
    const YAML::Node times = d.times.empty() ? YAML::Node() : Lookup(doc, d.times);
    auto factor = [&](int i) {
      if (d.times.empty()) return 1.0;
      return (d.size == 0 ? times : times[i]).as<double>();
    };
    std::vector<std::string> values;
    for (int i = 0; i < std::max(1, d.size); ++i) values.push_back(Draw(d, rng, factor(i)));
    // Set the key, making the maps on its way.
    const std::vector<std::string> parts = SplitKey(v.key);
    std::vector<YAML::Node> chain{doc};
    for (std::size_t p = 0; p + 1 < parts.size(); ++p) {
      YAML::Node next = chain.back()[parts[p]];
      if (next.IsDefined() && !next.IsNull() && !next.IsMap()) {
        throw YamlError(config.path + ": vary." + v.key + ": the base's " + parts[p] +
                        " is not a map");
      }
      if (!next.IsDefined() || next.IsNull())
        chain.back()[parts[p]] = YAML::Node(YAML::NodeType::Map);
      chain.push_back(chain.back()[parts[p]]);
    }
    if (d.size == 0) {
      chain.back()[parts.back()] = values[0];
    } else {
      YAML::Node list(YAML::NodeType::Sequence);
      for (const std::string& s : values) list.push_back(s);
      list.SetStyle(YAML::EmitterStyle::Flow);
      chain.back()[parts.back()] = list;
    }
    out.values.emplace_back(v.key, values);
  }
  YAML::Emitter e;
  e << doc;
  out.yaml = std::string("# twin ") + std::to_string(twin) + " of study " + config.path +
             " (study seed " + std::to_string(config.seed) + ")\n" + e.c_str() + "\n";
  return out;
}

}  // namespace twinbench
