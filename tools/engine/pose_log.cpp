#include "tools/engine/pose_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/engine/output_file.hpp"
#include "tools/engine/schema.hpp"

namespace twinbench {
namespace {

std::string ReadAll(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

[[noreturn]] void Fail(const std::filesystem::path& file, const std::string& what) {
  throw OutputError(file.string() + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

void ForEachJsonLine(const std::filesystem::path& file, bool allow_torn_tail,
                     const std::function<void(const nlohmann::json&, const std::string&)>& line) {
  if (!std::filesystem::exists(file)) return;
  const std::string text = ReadAll(file);
  std::size_t start = 0;
  for (int n = 1; start < text.size(); ++n) {
    const std::size_t end = text.find('\n', start);
    const std::string where = file.string() + ": line " + std::to_string(n);
    if (end == std::string::npos) {
      if (allow_torn_tail) break;
      throw RecordError(where +
                        ": cut short (no newline: a crash while it was written); "
                        "resume the run to redo it");
    }
    const std::string body = text.substr(start, end - start);
    start = end + 1;
    if (body.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(body);
    } catch (const nlohmann::json::parse_error& e) {
      throw RecordError(where + ": not JSON (byte " + std::to_string(e.byte) + " of the line)");
    } catch (const nlohmann::json::exception& e) {  // a number too large for a double
      throw RecordError(where + ": not JSON we can read: " + e.what());
    }
    line(j, where);
  }
}

std::map<int, PoseRecord> ReadPoseLog(const std::filesystem::path& file, bool allow_torn_tail) {
  std::map<int, PoseRecord> records;
  std::map<int, std::string> line_of;
  ForEachJsonLine(file, allow_torn_tail, [&](const nlohmann::json& j, const std::string& where) {
    PoseRecord r = PoseRecordFromJson(j, where);
    const auto [it, fresh] = line_of.emplace(r.pose, where);
    if (!fresh) {
      throw RecordError(where + ": pose " + std::to_string(r.pose) + " again (first on " +
                        it->second.substr(file.string().size() + 2) + ")");
    }
    records.emplace(r.pose, std::move(r));
  });
  return records;
}

JsonLineLog::JsonLineLog(std::filesystem::path file, bool resume) : file_(std::move(file)) {
  if (resume && std::filesystem::exists(file_)) {
    // Cut a torn last line off: everything after the last newline.
    const std::string text = ReadAll(file_);
    const std::size_t last = text.rfind('\n');
    const std::size_t keep = last == std::string::npos ? 0 : last + 1;
    torn_bytes_ = text.size() - keep;
    if (torn_bytes_ > 0) std::filesystem::resize_file(file_, keep);
  }
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (resume ? 0 : O_TRUNC);
  fd_ = ::open(file_.c_str(), flags, 0644);
  if (fd_ < 0) Fail(file_, "cannot open for writing");
}

JsonLineLog::~JsonLineLog() {
  if (fd_ >= 0) ::close(fd_);
}

void JsonLineLog::Append(const nlohmann::json& j) {
  const std::string line = j.dump() + '\n';
  // One write for the whole line (a regular file takes it whole unless the disk is full;
  // the loop only finishes a short write). A line that cannot be written whole (a full disk,
  // a file size limit) is taken back off the file, so that the log ends with a whole line.
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  const auto fail = [&](const char* what) {
    const int err = errno;
    if (before >= 0 && ::ftruncate(fd_, before) != 0) {
      // The torn tail stays; a resume cuts it off.
    }
    errno = err;
    Fail(file_, what);
  };
  if (!WriteAll(fd_, line)) fail("cannot write");
  if (::fsync(fd_) != 0) fail("cannot sync");
}

void PoseLog::Append(const PoseRecord& record) { log_.Append(ToJson(record)); }

}  // namespace twinbench
