#include "lidarwx/linux/model_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace lidarwx::host {

bool read_model_bytes(const std::string& path, std::vector<std::uint8_t>* bytes,
                      std::string* error) {
  auto fail = [&](const std::string& why) {
    *error = path + ": " + why;
    return false;
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return fail(std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    const int e = S_ISDIR(st.st_mode) ? EISDIR : errno;
    ::close(fd);
    return fail(e == EISDIR ? "is a directory, not a model file" : std::strerror(e));
  }
  // A model has kModelFileSize bytes: read a little more so a longer file is "too long",
  // never the whole of a mistaken multi-gigabyte path.
  bytes->assign(kModelFileSize + 1, 0);
  std::size_t got = 0;
  while (got < bytes->size()) {
    const ssize_t n = ::read(fd, bytes->data() + got, bytes->size() - got);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      return fail(std::string("cannot read: ") + std::strerror(e));
    }
    if (n == 0) {
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  bytes->resize(got);
  if (got == 0) {
    return fail("empty file, not a model");
  }
  return true;
}

std::string model_check_error(const std::string& path, ModelCheck check, std::size_t size) {
  std::string text = path + ": " + to_string(check);
  if (check == ModelCheck::too_short || check == ModelCheck::too_long) {
    text += ": " + std::to_string(size) + (check == ModelCheck::too_long ? "+" : "") +
            " bytes, a model file has " + std::to_string(kModelFileSize);
  }
  return text;
}

bool load_model_file(const std::string& path, const ModelIdentity& expected,
                     LinearWeatherModel* model, std::string* error) {
  std::vector<std::uint8_t> bytes;
  if (!read_model_bytes(path, &bytes, error)) {
    return false;
  }
  const ModelCheck check = parse_model(bytes.data(), bytes.size(), expected, model);
  if (check != ModelCheck::ok) {
    *error = model_check_error(path, check, bytes.size());
    return false;
  }
  return true;
}

}  // namespace lidarwx::host
