// The fuzz targets (fuzz_targets.hpp): each writes the bytes where its reader looks and
// catches only what the reader documents it throws.
#include "tests/fuzz/fuzz_targets.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "sim/identify_config.hpp"
#include "sim/measurement_log.hpp"
#include "sim/model_views.hpp"
#include "sim/scenario.hpp"
#include "sim/urdf_tree.hpp"
#include "tools/cloud_io.hpp"
#include "tools/commands.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/engine/pose_log.hpp"

namespace twinbench::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path& Source() {
  static const fs::path source = TWINBENCH_SOURCE_DIR;
  return source;
}

void Write(const fs::path& file, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::logic_error("fuzz: cannot write " + file.string());
}

// A folder beside the repository's scenarios: the fuzzed file sits in scratch/scenarios/
// (and scratch/scenarios/identify/), where every repository scenario and the models are
// linked, so that its extends: and relative model paths resolve as the real ones do.
const fs::path& ScenarioDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::path(ScratchDir()) / "scenarios";
    fs::create_directories(d / "identify");
    for (const fs::path& sub : {fs::path("models")}) {
      if (!fs::exists(fs::path(ScratchDir()) / sub)) {
        fs::create_directory_symlink(Source() / sub, fs::path(ScratchDir()) / sub);
      }
    }
    for (const fs::path& folder : {fs::path(""), fs::path("identify")}) {
      for (const auto& e : fs::directory_iterator(Source() / "scenarios" / folder)) {
        const fs::path link = d / folder / e.path().filename();
        if (e.is_regular_file() && !fs::exists(link)) fs::create_symlink(e.path(), link);
      }
    }
    return d;
  }();
  return dir;
}

int Scenario(const std::uint8_t* data, std::size_t size) {
  const fs::path file = ScenarioDir() / "fuzzed.yaml";
  Write(file, data, size);
  try {
    LoadScenario(file.string());
  } catch (const ScenarioError&) {
  }
  return 0;
}

int Identify(const std::uint8_t* data, std::size_t size) {
  const fs::path file = ScenarioDir() / "identify" / "fuzzed.yaml";
  Write(file, data, size);
  try {
    LoadIdentifyConfig(file.string());
  } catch (const YamlError&) {
  }
  return 0;
}

int Urdf(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    ParseUrdfTree(xml, "fuzzed.urdf");
  } catch (const UrdfError&) {
  }
  try {
    UrdfRobotName(xml, "fuzzed.urdf");
  } catch (const UrdfError&) {  // not XML
  }
  return 0;
}

// The Panda's tree and the frames of scenarios/identify/panda_markers.yaml.
int MeasurementLog(const std::uint8_t* data, std::size_t size) {
  static const KinematicTree tree =
      LoadUrdfTree((Source() / "models" / "robots" / "panda.urdf").string());
  static const std::vector<LogFrame> frames = {{"flange_target", true}, {"elbow_marker", false}};
  const fs::path file = fs::path(ScratchDir()) / "log.csv";
  Write(file, data, size);
  try {
    ReadMeasurementLog(file.string(), tree, frames);
  } catch (const MeasurementLogError&) {
  }
  return 0;
}

int PosesJsonl(const std::uint8_t* data, std::size_t size) {
  const fs::path file = fs::path(ScratchDir()) / "poses.jsonl";
  Write(file, data, size);
  for (bool torn : {false, true}) {
    try {
      ReadPoseLog(file, torn);
    } catch (const RecordError&) {
    }
  }
  return 0;
}

// views.json beside two small valid views (view_00.pcd, view_00_exact.pcd).
int ViewsJson(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = [] {
    const fs::path d = fs::path(ScratchDir()) / "views";
    fs::create_directories(d);
    PointCloud c;
    for (int i = 0; i < 8; ++i) c.points.emplace_back(0.01f * i, 0.02f * (i % 3), 0.5f);
    WritePcd((d / "view_00.pcd").string(), c);
    WritePcd((d / "view_00_exact.pcd").string(), c);
    return d;
  }();
  Write(dir / "views.json", data, size);
  try {
    LoadViews(dir);
  } catch (const std::runtime_error&) {  // LoadViews's own errors and CloudFileError
  }
  return 0;
}

// A recorded dataset (tests/fuzz/corpus/dataset/seed: a twin recording's dataset.yaml and
// one sample's JSON files, its images empty) with one file replaced by the bytes after the
// first: 0 dataset.yaml, 1 joints.json, 2 tracker.json, 3 truth.json.
int Dataset(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const fs::path seed = Source() / "tests" / "fuzz" / "seed_dataset";
  // The seed copied once; each input replaces one file, which is put back after it.
  static const fs::path dir = [&] {
    const fs::path d = fs::path(ScratchDir()) / "dataset";
    fs::remove_all(d);
    fs::copy(seed, d, fs::copy_options::recursive);
    // dataset.yaml names the URDF relative to the folder: the repository's.
    fs::create_directory_symlink(Source() / "models", d / "models");
    return d;
  }();
  const fs::path files[] = {"dataset.yaml", "samples/pose_00000/joints.json",
                            "samples/pose_00000/tracker.json", "samples/pose_00000/truth.json"};
  const fs::path& file = files[data[0] % 4];
  Write(dir / file, data + 1, size - 1);
  try {
    DatasetInfo info = ReadDatasetInfo(dir);
    CheckDatasetSamples(info, DatasetNominal(info));
  } catch (const DatasetError&) {
  } catch (const UrdfError&) {  // the URDF dataset.yaml names
  }
  fs::copy_file(seed / file, dir / file, fs::copy_options::overwrite_existing);
  return 0;
}

int Cloud(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const char* ext[] = {".pcd", ".ply", ".xyz"};
  const fs::path file = fs::path(ScratchDir()) / (std::string("cloud") + ext[data[0] % 3]);
  Write(file, data + 1, size - 1);
  try {
    ReadCloud(file.string());
  } catch (const CloudFileError&) {
  }
  return 0;
}

}  // namespace

const std::string& ScratchDir() {
  static const std::string dir = [] {
    const fs::path d = fs::temp_directory_path() / ("twinbench_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  return dir;
}

const std::vector<NamedTarget>& Targets() {
  static const std::vector<NamedTarget> targets = {{"scenario", &Scenario},
                                                   {"identify", &Identify},
                                                   {"urdf", &Urdf},
                                                   {"measurement_log", &MeasurementLog},
                                                   {"poses_jsonl", &PosesJsonl},
                                                   {"views_json", &ViewsJson},
                                                   {"dataset", &Dataset},
                                                   {"cloud", &Cloud}};
  return targets;
}

}  // namespace twinbench::fuzz
