#pragma once
// The bench's record files, in one place: every typed record to JSON and back. A record
// read back checks every key and type, and says which file, line and key it rejects
// (RecordError). Each file (each line of poses.jsonl) carries kSchemaVersion; units are in
// the key names (mm, deg), the records themselves hold SI units.
//   poses.jsonl   PoseRecord per line        summary.json  CampaignResult
//   recover.json  RecoverResult              campaign.json the campaign's fingerprint

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/engine/campaign_result.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/engine/pose_record.hpp"
#include "tools/engine/recover_result.hpp"

namespace twinbench {

/// Version 1 was the unversioned JSON of the campaign and recover verbs before they were
/// typed records; version 2 has the same keys and a schema_version in every record.
inline constexpr int kSchemaVersion = 2;

nlohmann::json ToJson(const PoseRecord& r);
/// A record's JSON without its times (the keys `ms` and `*_ms`): what a live campaign and
/// its replay must agree on.
nlohmann::json WithoutTimes(const nlohmann::json& record);
/// `where`: the file and line the record is read from, for messages.
PoseRecord PoseRecordFromJson(const nlohmann::json& j, const std::string& where);

nlohmann::json ToJson(const CampaignResult& r);
CampaignResult CampaignResultFromJson(const nlohmann::json& j, const std::string& where);

nlohmann::json ToJson(const RecoverResult& r);
RecoverResult RecoverResultFromJson(const nlohmann::json& j, const std::string& where);

/// summary.json / recover.json read whole; RecordError naming the file on any problem.
CampaignResult ReadCampaignResult(const std::filesystem::path& file);
RecoverResult ReadRecoverResult(const std::filesystem::path& file);

/// `j` written (2-space indent) to `file`; throws std::runtime_error naming it.
void WriteJsonFile(const std::filesystem::path& file, const nlohmann::json& j);

}  // namespace twinbench
