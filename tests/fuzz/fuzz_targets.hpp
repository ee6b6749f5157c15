#pragma once
// The readers of everything a user feeds the bench, as fuzz targets: each takes arbitrary
// bytes as the file's content, reads it with the bench's own reader and accepts only the
// reader's documented error (its message naming the file). Anything else — a crash, an
// undocumented exception, a sanitizer report, a hang — is a finding. The libFuzzer
// programs (fuzz_main.cpp, a clang build with TWINBENCH_FUZZ) and the regression suite
// (fuzz_regression_test.cpp: every corpus and regression file, in every build) call them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace twinbench::fuzz {

using Target = int (*)(const std::uint8_t* data, std::size_t size);

struct NamedTarget {
  const char* name;  ///< as the corpus folder: tests/fuzz/corpus/<name>/
  Target run;
};

/// scenario (YAML, extends: and model paths resolved beside the repository's scenarios),
/// identify (an identify config), urdf, measurement_log (the Panda's columns), poses_jsonl
/// (a campaign's poses.jsonl), views_json (build-model's views.json), dataset (dataset.yaml,
/// or a sample's joints.json / tracker.json / truth.json, by the first byte), cloud (PCD,
/// PLY or XYZ, by the first byte).
const std::vector<NamedTarget>& Targets();

/// Where the scratch files go (made once per process); the repository (for the scenarios'
/// and configs' references) is TWINBENCH_SOURCE_DIR.
const std::string& ScratchDir();

}  // namespace twinbench::fuzz
