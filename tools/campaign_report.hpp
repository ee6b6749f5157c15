#pragma once
// The campaign's self-contained HTML report (report.html): the scenario and its injected
// errors, the error per pose per method beside the tracker's and the true error
// (Fig. 6.20-6.29), fitness with the rejection threshold, rejected poses, the tables of
// Tables 6.3-6.8 and the verdict. Plots are gnuplot SVGs, embedded; their data and scripts
// stay beside the report in plots/.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "sim/scenario.hpp"

namespace twinbench {

/// `summary` and `poses` as the campaign writes them to summary.json and poses.jsonl.
/// Throws std::runtime_error naming the file that cannot be written or plotted.
void WriteCampaignReport(const std::filesystem::path& out, const nlohmann::json& summary,
                         const std::vector<nlohmann::json>& poses, const Scenario& scenario);

}  // namespace twinbench
