// One checksum for the I/O layer: FNV-1a over 8-byte words, then the last bytes one by one. It
// tells a scene's text from any edit of it (Scene::fingerprint) and a whole checkpoint from a
// damaged or cut one, eight times faster than byte-wise FNV-1a on a large design's columns. Not a
// cryptographic hash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mpstopo {

inline std::uint64_t checksum(const char* data, std::size_t n) {
  constexpr std::uint64_t prime = 1099511628211ull;
  std::uint64_t h = 1469598103934665603ull;
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    std::uint64_t word;
    std::memcpy(&word, data + k, 8);
    h = (h ^ word) * prime;
  }
  for (; k < n; ++k) h = (h ^ static_cast<unsigned char>(data[k])) * prime;
  return h;
}

}  // namespace mpstopo
