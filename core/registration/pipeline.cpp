#include "core/registration/pipeline.hpp"

#include <cmath>

namespace twinbench {

RegistrationResult RegisterWithMethod(RegistrationMethod method, const PointCloud& source,
                                      const FineRegistrationTarget& target,
                                      const Eigen::Isometry3d& pre_guess,
                                      const RegistrationPipelineSettings& settings,
                                      const CloudNeighbors* source_neighbors) {
  // Coarse stage from the pre-guess (none for fk-ICP).
  RegistrationResult coarse;
  coarse.T_target_source = pre_guess;
  coarse.converged = true;
  switch (method) {
    case RegistrationMethod::kFkIcp:
      break;
    case RegistrationMethod::kSift:
      coarse = RegisterSift(source, target.cloud(), pre_guess, settings.sift);
      break;
    case RegistrationMethod::kFpfh:
      coarse = RegisterCoarse(source, target.cloud(), pre_guess, settings.fpfh);
      break;
    case RegistrationMethod::kShot:
      coarse = RegisterCoarse(source, target.cloud(), pre_guess, settings.shot);
      break;
    case RegistrationMethod::kCshot:
      coarse = RegisterCoarse(source, target.cloud(), pre_guess, settings.cshot);
      break;
  }
  // A coarse stage that failed leaves the fine stage the pre-guess, and says so.
  const Eigen::Isometry3d start = coarse.converged ? coarse.T_target_source : pre_guess;
  RegistrationResult fine =
      RegisterFineAndRefine(source, target, start, settings.fine, source_neighbors);
  std::vector<StageTime> times = coarse.times;
  times.insert(times.end(), fine.times.begin(), fine.times.end());
  fine.times = std::move(times);
  if (!coarse.converged) {
    fine.message = std::string(MethodName(method)) + " coarse stage did not converge (" +
                   coarse.message + "); fine stage started from H_fk" +
                   (fine.message.empty() ? "" : "; " + fine.message);
  }
  return fine;
}

}  // namespace twinbench
