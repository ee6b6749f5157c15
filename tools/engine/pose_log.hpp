#pragma once
// A campaign's poses.jsonl: an append-only log of PoseRecords, one JSON line each, that a
// crash at any byte cannot corrupt. Each record is written with one write() ending in a
// newline and fsync'ed before the pose counts as done; on opening for a resume, a torn
// last line (no newline: the crash hit the write) is cut off, so that the pose is redone
// and its new line does not land on the torn one.

#include <filesystem>
#include <map>
#include <string>

#include "tools/engine/pose_record.hpp"

namespace twinbench {

/// Every record of a log, by pose index. Throws RecordError naming the file and line for a
/// line that does not read or a pose index that appears twice, and for a torn last line
/// unless `allow_torn_tail` (then it is left out). A missing file reads as no records.
std::map<int, PoseRecord> ReadPoseLog(const std::filesystem::path& file,
                                      bool allow_torn_tail = false);

class PoseLog {
 public:
  /// Opens `file` for appending: anew (emptied) or, with `resume`, after cutting off a torn
  /// last line. Throws std::runtime_error naming the file when it cannot be opened.
  PoseLog(std::filesystem::path file, bool resume);
  ~PoseLog();
  PoseLog(const PoseLog&) = delete;
  PoseLog& operator=(const PoseLog&) = delete;

  /// Bytes cut off a torn last line when opening (0: none).
  std::size_t torn_bytes() const { return torn_bytes_; }

  /// Appends the record as one line and fsyncs it.
  void Append(const PoseRecord& record);

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::size_t torn_bytes_ = 0;
};

}  // namespace twinbench
