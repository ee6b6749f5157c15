#pragma once
// A campaign's poses.jsonl: an append-only log of PoseRecords, one JSON line each, that a
// crash at any byte cannot corrupt. Each record is written with one write() ending in a
// newline and fsync'ed before the pose counts as done; on opening for a resume, a torn
// last line (no newline: the crash hit the write) is cut off, so that the pose is redone
// and its new line does not land on the torn one.

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/engine/pose_record.hpp"

namespace twinbench {

/// Calls `line` with every JSON line of an append-only log and where it is ("<file>: line
/// <n>"); empty lines are skipped. Throws RecordError naming the file and line for a line
/// that is not JSON, and for a torn last line unless `allow_torn_tail` (then it is left out).
/// A missing file has no lines.
void ForEachJsonLine(const std::filesystem::path& file, bool allow_torn_tail,
                     const std::function<void(const nlohmann::json&, const std::string&)>& line);

/// An append-only log of JSON lines (poses.jsonl, a study's twins.jsonl).
class JsonLineLog {
 public:
  /// Opens `file` for appending: anew (emptied) or, with `resume`, after cutting off a torn
  /// last line. Throws std::runtime_error naming the file when it cannot be opened.
  JsonLineLog(std::filesystem::path file, bool resume);
  ~JsonLineLog();
  JsonLineLog(const JsonLineLog&) = delete;
  JsonLineLog& operator=(const JsonLineLog&) = delete;

  /// Bytes cut off a torn last line when opening (0: none).
  std::size_t torn_bytes() const { return torn_bytes_; }
  /// Appends `j` as one line with one write() and fsyncs it.
  void Append(const nlohmann::json& j);
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::size_t torn_bytes_ = 0;
};

/// Every record of a log, by pose index. Throws RecordError naming the file and line for a
/// line that does not read or a pose index that appears twice, and for a torn last line
/// unless `allow_torn_tail` (then it is left out). A missing file reads as no records.
std::map<int, PoseRecord> ReadPoseLog(const std::filesystem::path& file,
                                      bool allow_torn_tail = false);

class PoseLog {
 public:
  /// As JsonLineLog.
  PoseLog(std::filesystem::path file, bool resume) : log_(std::move(file), resume) {}

  std::size_t torn_bytes() const { return log_.torn_bytes(); }
  /// Appends the record as one line and fsyncs it.
  void Append(const PoseRecord& record);
  const std::filesystem::path& file() const { return log_.file(); }

 private:
  JsonLineLog log_;
};

}  // namespace twinbench
