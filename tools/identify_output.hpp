#pragma once
// What the identify verb prints and writes (README "identify"): per rung of the ladder the
// parameters used and dropped, the residuals over all samples and under cross-validation,
// the estimates with standard errors (beside the truth when a sidecar gives it);
// identify.json, residuals.csv, report.html with its plots, <robot>_calibrated.urdf.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/engine/identify_engine.hpp"

namespace twinbench {

void PrintIdentifyResult(const IdentifyInputs& inputs, const IdentifyResult& result);

/// identify.json (schema "twinbench.identify/1"; every number SI unless its key says mm
/// or deg).
nlohmann::json IdentifyJson(const IdentifyInputs& inputs, const IdentifyResult& result);

/// The calibrated URDF's file name: <robot>_calibrated.urdf.
std::string CalibratedUrdfName(const IdentifyInputs& inputs);

/// Writes identify.json, residuals.csv, <robot>_calibrated.urdf, report.html and plots/ in
/// `out` (created). Each file is written beside its name and renamed into place, so that a
/// file there is always whole.
void WriteIdentifyOutputs(const std::filesystem::path& out, const IdentifyInputs& inputs,
                          const IdentifyResult& result);

}  // namespace twinbench
