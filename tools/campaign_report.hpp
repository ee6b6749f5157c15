#pragma once
// The campaign's self-contained HTML report (report.html): the scenario and its injected
// errors, the error per pose per method beside the tracker's and the true error
// (Fig. 6.20-6.29), fitness with the rejection threshold, rejected poses, the tables of
// Tables 6.3-6.8 and the verdict. Plots are gnuplot SVGs, embedded; their data and scripts
// stay beside the report in plots/.

#include <filesystem>
#include <vector>

#include "sim/scenario.hpp"
#include "tools/campaign_pictures.hpp"
#include "tools/engine/campaign_result.hpp"
#include "tools/engine/pose_record.hpp"

namespace twinbench {

/// The campaign's evaluation and its records by pose index, with `pictures`
/// (tools/campaign_pictures.hpp, of the first method) inline. Throws std::runtime_error
/// naming the file that cannot be written or plotted.
void WriteCampaignReport(const std::filesystem::path& out, const CampaignResult& result,
                         const std::vector<PoseRecord>& records, const Scenario& scenario,
                         const std::vector<PosePicture>& pictures = {});

}  // namespace twinbench
