#include "core/registration/pipeline.hpp"

// Method names and default settings, apart from RegisterWithMethod so that code that only
// parses settings does not link the registration methods.

namespace twinbench {

namespace {
struct Named {
  RegistrationMethod method;
  const char* name;
};
constexpr Named kMethods[] = {{RegistrationMethod::kFkIcp, "fk-icp"},
                              {RegistrationMethod::kSift, "sift"},
                              {RegistrationMethod::kFpfh, "fpfh"},
                              {RegistrationMethod::kShot, "shot"},
                              {RegistrationMethod::kCshot, "cshot"}};
}  // namespace

const char* MethodName(RegistrationMethod method) {
  for (const auto& m : kMethods) {
    if (m.method == method) return m.name;
  }
  return "unknown";
}

std::optional<RegistrationMethod> ParseMethod(const std::string& name) {
  for (const auto& m : kMethods) {
    if (name == m.name) return m.method;
  }
  return std::nullopt;
}

std::vector<RegistrationMethod> AllMethods() {
  std::vector<RegistrationMethod> all;
  for (const auto& m : kMethods) all.push_back(m.method);
  return all;
}

CoarseRegistrationSettings RegistrationPipelineSettings::DefaultCoarse(Descriptor d) {
  CoarseRegistrationSettings s;
  s.descriptor = d;
  s.feature_radius = d == Descriptor::kFpfh ? 0.02 : 0.03;
  s.normal_radius = 0.5 * s.feature_radius;
  return s;
}

}  // namespace twinbench
