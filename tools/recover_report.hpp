#pragma once
// The recovery check's self-contained HTML report (report.html beside recover.json): the
// verdict with its reasons, the model's adequacy, per source the fit (rank, condition,
// residuals, estimated noise) and every parameter against the injected truth, the held-out
// TCP errors before and after the correction per pose, and Ch. 8's attribution plot.

#include <filesystem>

#include "sim/scenario.hpp"
#include "tools/engine/recover_result.hpp"

namespace twinbench {

/// The recovery's result, whose attribution plot (attribution.svg) is already in `out`.
/// Throws std::runtime_error naming a file that cannot be written.
void WriteRecoverReport(const std::filesystem::path& out, const RecoverResult& result,
                        const Scenario& scenario);

}  // namespace twinbench
