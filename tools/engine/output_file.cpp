#include "tools/engine/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace twinbench {

bool WriteAll(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) errno = ENOSPC;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void WriteFileAtomically(const std::filesystem::path& path, const std::string& text) {
  // Written whole to <path>.tmp, synced, then renamed over <path>: a crash or a full disk
  // leaves the old file or the new one, never a part. A failure removes the .tmp and names
  // the cause (ENOSPC "No space left on device", EFBIG "File too large", ...).
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw OutputError(path.string() + ": could not open for writing: " + std::strerror(errno));
  }
  const auto fail = [&](const char* what) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw OutputError(path.string() + ": " + what + ": " + std::strerror(err));
  };
  if (!WriteAll(fd, text)) fail("could not write");
  if (::fsync(fd) != 0) fail("could not sync");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(path.string() + ": could not write: " + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(path.string() + ": could not rename into place: " + std::strerror(err));
  }
}

}  // namespace twinbench
