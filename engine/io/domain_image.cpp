#include "engine/io/domain_image.h"

#include <png.h>

#include <cstring>
#include <vector>

#include "engine/io/scene.h"

namespace mpstopo {

DomainImage read_domain_image(const std::filesystem::path& file, std::int32_t i0, std::int32_t j0) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  const auto failed = [&](const std::string& why) {
    const std::string message = file.string() + ": " + why;
    png_image_free(&image);
    return InputError(message);
  };
  if (!png_image_begin_read_from_file(&image, file.c_str()))
    throw failed(std::string("expected a PNG picture of the domain (") + image.message + ")");
  // A domain picture is a cell a pixel: 2^26 cells is far beyond what the solver takes (and keeps
  // a damaged header from asking for gigabytes).
  if (std::uint64_t(image.width) * image.height > (std::uint64_t(1) << 26))
    throw failed("expected at most 2^26 pixels (a pixel is a cell)");
  image.format = PNG_FORMAT_RGBA;
  std::vector<png_byte> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr))
    throw failed(std::string("cannot decode the PNG (") + image.message + ")");
  DomainImage out;
  out.width = int(image.width), out.height = int(image.height);
  for (int r = 0; r < out.height; ++r)
    for (int c = 0; c < out.width; ++c) {
      const png_byte* p = &pixels[(std::size_t(r) * out.width + c) * 4];
      // Composited over white: a transparent pixel is void.
      const auto over_white = [&](int v) { return (v * p[3] + 255 * (255 - p[3])) / 255; };
      const int red = over_white(p[0]), green = over_white(p[1]), blue = over_white(p[2]);
      const CellIndex cell{i0 + c, j0 + out.height - 1 - r};
      if (red > 127 && green < 128 && blue < 128) {
        out.solid.cells.push_back(cell);
        out.frozen.cells.push_back(cell);
      } else if (0.299 * red + 0.587 * green + 0.114 * blue < 127.5) {
        out.solid.cells.push_back(cell);
      }
    }
  out.solid.normalise();
  out.frozen.normalise();
  png_image_free(&image);
  return out;
}

}  // namespace mpstopo
