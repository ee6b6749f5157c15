// One libFuzzer program per target (TWINBENCH_FUZZ_TARGET names it): tools/fuzz.sh runs
// them on the corpus it gathers from the repository's own files.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "tests/fuzz/fuzz_targets.hpp"

namespace {

twinbench::fuzz::Target Find() {
  for (const auto& t : twinbench::fuzz::Targets()) {
    if (std::strcmp(t.name, TWINBENCH_FUZZ_TARGET) == 0) return t.run;
  }
  std::fprintf(stderr, "no fuzz target %s\n", TWINBENCH_FUZZ_TARGET);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const twinbench::fuzz::Target target = Find();
  return target(data, size);
}
