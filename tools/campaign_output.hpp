#pragma once
// What the campaign verb prints and writes besides the records: the preparation (target,
// tracker calibration, pose design), each pose's progress, the evaluation's tables and
// verdict, errors.csv. Reports: tools/campaign_report.hpp.

#include <filesystem>
#include <vector>

#include "tools/engine/campaign_engine.hpp"

namespace twinbench {

/// The target, the tracker calibration (one line per target; every calibration when
/// `verbose`) and the pose design's predictions.
void PrintPreparation(const CampaignContext& context, bool verbose);
/// The tracker's target calibration (PrintPreparation's part, printed after the poses when it
/// ran alongside them).
void PrintTrackerCalibration(const CampaignContext& context, bool verbose);

/// One line per finished pose: the first method's |e_t| beside the truth, rate and ETA.
void PrintPoseProgress(const PoseRecord& record, const PoseProgress& progress,
                       RegistrationMethod first_method);

/// The per-method table (success, bounds against the true ones, rejection mistakes, model
/// bounds, reasons), the tracker's line and the verdict.
void PrintCampaignResult(const CampaignResult& result, const std::vector<RegistrationMethod>& order,
                         const PoseRunStats& stats, const std::filesystem::path& out);

/// errors.csv: per method and pose the estimated, true and registration errors, fitness,
/// kept. Throws std::runtime_error naming the file.
void WriteErrorsCsv(const std::filesystem::path& file, const CampaignResult& result,
                    const std::vector<PoseRecord>& records);

/// The tracker calibration of a context as the campaign reports it.
std::optional<TrackerCalibrationReport> CalibrationReport(const CampaignContext& context);

}  // namespace twinbench
