#include "lidarwx/linux/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lidarwx::host {

bool read_small_file(const std::string& path, std::size_t max_bytes, const char* kind,
                     std::string* out, std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    *error = path + ": is a directory, not a " + kind;
    return false;
  }
  char chunk[4096];
  std::size_t total = 0;
  while (total < max_bytes) {
    const std::size_t want = max_bytes - total < sizeof chunk ? max_bytes - total : sizeof chunk;
    const ssize_t n = ::read(fd, chunk, want);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n < 0) {
      *error = path + ": cannot read: " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) {
      break;
    }
    out->append(chunk, static_cast<std::size_t>(n));
    total += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return true;
}

}  // namespace lidarwx::host
