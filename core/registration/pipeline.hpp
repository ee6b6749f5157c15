#pragma once
// The five pose-estimation methods of Ch. 6 as one call: an optional coarse stage from the
// FK pre-guess H_fk (SIFT keypoints + ICP, or SAC-IA with FPFH / SHOT / CSHOT), then the
// fine stage on all points. fk-ICP is the fine stage straight from H_fk (Eq. 6.5-6.6).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/math/field_range.hpp"
#include "core/registration/coarse_registration.hpp"
#include "core/registration/fine_registration.hpp"

namespace twinbench {

enum class RegistrationMethod { kFkIcp, kSift, kFpfh, kShot, kCshot };

/// "fk-icp", "sift", "fpfh", "shot", "cshot".
const char* MethodName(RegistrationMethod method);
/// Inverse of MethodName; std::nullopt for an unknown name.
std::optional<RegistrationMethod> ParseMethod(const std::string& name);
std::vector<RegistrationMethod> AllMethods();

/// Every parameter of every stage; the defaults are the thesis's (Ch. 3, Ch. 6).
struct RegistrationPipelineSettings {
  FineRegistrationSettings fine;  ///< the final stage on all points (point-to-point ICP)
  SiftSettings sift;
  CoarseRegistrationSettings fpfh = DefaultCoarse(Descriptor::kFpfh);
  CoarseRegistrationSettings shot = DefaultCoarse(Descriptor::kShot);
  CoarseRegistrationSettings cshot = DefaultCoarse(Descriptor::kCshot);

  /// Sec. 3.1.2-3.1.3: FPFH r = 2 cm, SHOT / CSHOT r = 3 cm, normals at half the radius.
  static CoarseRegistrationSettings DefaultCoarse(Descriptor d);

  /// The scenario keys (registration.*).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Map("fine", fine);
    f.Map("sift", sift);
    f.Map("fpfh", fpfh);
    f.Map("shot", shot);
    f.Map("cshot", cshot);
  }
};

/// Registers `source` (a cloud in the sensor frame) to the model (`target`, prepared once)
/// by `method`, starting from `pre_guess` (H_fk, model <- source). The result's times hold
/// the coarse stage's stages and the fine stage's; `iterations` counts the fine stage.
/// `source_neighbors`: as for RegisterFineAndRefine (the same result, searched less).
RegistrationResult RegisterWithMethod(RegistrationMethod method, const PointCloud& source,
                                      const FineRegistrationTarget& target,
                                      const Eigen::Isometry3d& pre_guess,
                                      const RegistrationPipelineSettings& settings,
                                      const CloudNeighbors* source_neighbors = nullptr);

}  // namespace twinbench
