// A small file read whole, with the one-line errors the tools print: "PATH: is a directory,
// not a KIND", "PATH: cannot open: strerror", "PATH: cannot read: strerror". Used for model
// files and the daemon's configuration (std::ifstream throws on a directory, toml++ blames a
// missing file on "line 0").
#pragma once

#include <cstddef>
#include <string>

namespace lidarwx::host {

/// Appends at most max_bytes bytes of `path` to *out (a longer file is cut there: the caller
/// sees that it is too long). kind names what the file should be ("model file").
bool read_small_file(const std::string& path, std::size_t max_bytes, const char* kind,
                     std::string* out, std::string* error);

}  // namespace lidarwx::host
