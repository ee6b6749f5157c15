#pragma once
// Writing a result file so that it is whole or not there: what a crash, a full disk or a file
// size limit leaves behind is never read as a result.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace twinbench {

/// A result could not be written (a full disk, a file size limit, no permission): the
/// machine's failure, not the input's, so a study does not count it as a twin's.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes all of `text` to the open file `fd` (a short write finished, EINTR retried); false
/// with errno set (ENOSPC when the file took nothing) when it cannot.
bool WriteAll(int fd, const std::string& text);

/// Writes `text` to `path` through `path`.tmp, fsync and a rename, so that a file under its
/// name is always whole (after a crash or a full disk: the old file or none). Throws
/// OutputError naming the file and the system's reason.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace twinbench
