#pragma once
// What the recover verb prints (per source the fit and every parameter against the truth,
// the pose design's predictions, the adequacy, the attribution) and attribution.csv / plot.

#include <filesystem>

#include "tools/engine/campaign_result.hpp"
#include "tools/engine/recover_result.hpp"

namespace twinbench {

void PrintRecoverResult(const RecoverResult& result, const CampaignResult& campaign,
                        const Scenario& scenario);

/// attribution.csv (per source and joint: the shares explained by an offset and by a
/// compliance, the offset) and attribution.png / .svg in `out`.
void WriteAttribution(const std::filesystem::path& out, const RecoverResult& result);

}  // namespace twinbench
