// A plain UDP sender for the platform tests.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

namespace lidarwx::test {

class UdpSender {
 public:
  /// Binds to from_address (port chosen by the kernel); IPv4 or IPv6 literal.
  explicit UdpSender(const std::string& from_address = "127.0.0.1") {
    in_addr v4{};
    in6_addr v6{};
    if (::inet_pton(AF_INET, from_address.c_str(), &v4) == 1) {
      family_ = AF_INET;
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_addr = v4;
      fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
      ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    } else if (::inet_pton(AF_INET6, from_address.c_str(), &v6) == 1) {
      family_ = AF_INET6;
      sockaddr_in6 a{};
      a.sin6_family = AF_INET6;
      a.sin6_addr = v6;
      fd_ = ::socket(AF_INET6, SOCK_DGRAM, 0);
      ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    }
  }
  ~UdpSender() {
    if (fd_ >= 0) {
      ::close(fd_);
    }
  }
  bool ok() const { return ok_; }

  bool send(const std::string& to_address, std::uint16_t port,
            const std::vector<std::uint8_t>& bytes) const {
    if (family_ == AF_INET) {
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(port);
      ::inet_pton(AF_INET, to_address.c_str(), &a.sin_addr);
      return ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a),
                      sizeof a) == static_cast<ssize_t>(bytes.size());
    }
    sockaddr_in6 a{};
    a.sin6_family = AF_INET6;
    a.sin6_port = htons(port);
    ::inet_pton(AF_INET6, to_address.c_str(), &a.sin6_addr);
    return ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a),
                    sizeof a) == static_cast<ssize_t>(bytes.size());
  }

 private:
  int fd_ = -1;
  int family_ = AF_UNSPEC;
  bool ok_ = false;
};

inline std::vector<std::uint8_t> pattern(std::size_t size, std::uint8_t seed) {
  std::vector<std::uint8_t> v(size);
  for (std::size_t i = 0; i < size; ++i) {
    v[i] = static_cast<std::uint8_t>(seed + i * 7U);
  }
  return v;
}

}  // namespace lidarwx::test
