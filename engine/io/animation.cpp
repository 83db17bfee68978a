#include "engine/io/animation.h"

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/io/output_file.h"
#include "engine/model/errors.h"

namespace mpstopo {
namespace {

constexpr char signature[] = "\x89PNG\r\n\x1a\n";

struct Chunk {
  std::string type, data;
};

std::uint32_t big_endian(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += char((v >> shift) & 0xFF);
}
void put_u16(std::string& out, std::uint16_t v) {
  out += char(v >> 8);
  out += char(v & 0xFF);
}

void put_chunk(std::string& out, const std::string& type, const std::string& data) {
  put_u32(out, std::uint32_t(data.size()));
  const std::string body = type + data;
  out += body;
  put_u32(out, std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
}

std::vector<Chunk> read_chunks(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw EnvironmentError(file.string() + ": cannot read the frame");
  std::ostringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  if (bytes.compare(0, 8, signature, 8) != 0) throw InputError(file.string() + ": not a PNG");
  std::vector<Chunk> chunks;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {
    const std::uint32_t length = big_endian(bytes, at);
    if (at + 12 + std::size_t(length) > bytes.size()) throw InputError(file.string() + ": a truncated PNG");
    chunks.push_back({bytes.substr(at + 4, 4), bytes.substr(at + 8, length)});
    at += 12 + std::size_t(length);
  }
  if (chunks.empty() || chunks.front().type != "IHDR")
    throw InputError(file.string() + ": a PNG without IHDR");
  return chunks;
}

}  // namespace

std::size_t write_animation(const std::filesystem::path& file,
                            const std::vector<std::filesystem::path>& frames, int delay_ms,
                            int last_delay_ms) {
  std::vector<std::vector<Chunk>> kept;
  for (const auto& frame : frames) {
    std::vector<Chunk> chunks = read_chunks(frame);
    if (kept.empty() || chunks.front().data == kept.front().front().data) kept.push_back(std::move(chunks));
  }
  if (kept.empty()) return 0;
  const std::string& ihdr = kept.front().front().data;
  std::string out(signature, 8);
  put_chunk(out, "IHDR", ihdr);
  std::string actl;
  put_u32(actl, std::uint32_t(kept.size()));
  put_u32(actl, 0);  // loop for ever
  put_chunk(out, "acTL", actl);
  std::uint32_t sequence = 0;
  for (std::size_t f = 0; f < kept.size(); ++f) {
    std::string fctl;
    put_u32(fctl, sequence++);
    fctl += ihdr.substr(0, 8);  // width and height
    put_u32(fctl, 0), put_u32(fctl, 0);
    put_u16(fctl, std::uint16_t(f + 1 == kept.size() ? last_delay_ms : delay_ms));
    put_u16(fctl, 1000);
    fctl += '\0';  // dispose: none
    fctl += '\0';  // blend: source
    put_chunk(out, "fcTL", fctl);
    for (const Chunk& c : kept[f]) {
      if (c.type != "IDAT") continue;
      if (f == 0) {
        put_chunk(out, "IDAT", c.data);
      } else {
        std::string fdat;
        put_u32(fdat, sequence++);
        put_chunk(out, "fdAT", fdat + c.data);
      }
    }
  }
  put_chunk(out, "IEND", "");
  write_file(file, out);
  return kept.size();
}

}  // namespace mpstopo
