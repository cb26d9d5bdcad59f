#ifndef PDM_DENSITY_IMAGE_IO_HPP
#define PDM_DENSITY_IMAGE_IO_HPP
// Loading an ImageDensity from PNG, JPEG, binary PGM/PPM (P5/P6), BMP, TGA...
// through stb_image (Debian libstb-dev; pdm::pdm links libstb, so no
// STB_IMAGE_IMPLEMENTATION is needed). Grey images are taken as they are,
// colour ones converted to luma Y = 0.299 R + 0.587 G + 0.114 B (Rec. 601, on
// the stored gamma-encoded values); alpha is ignored. Values are scaled to
// [0, 1] (8- and 16-bit files alike); `invert` maps v to 1 - v so that dark
// means dense, as for stippling a photograph.
#include <stb/stb_image.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/density/image.hpp"

namespace pdm {

struct ImageLoadOptions {
  bool invert = false;  ///< ρ = 1 - luminance: dark is dense
};

/// Luminance in [0, 1] of an image file, row 0 at the top, on [0, width] x [0, height].
inline ImageDensity load_image_density(const std::string& path, const ImageLoadOptions& options = {}) {
  int width = 0, height = 0, channels = 0;
  const bool sixteen = stbi_is_16_bit(path.c_str()) != 0;
  std::unique_ptr<void, void (*)(void*)> data(
      sixteen ? static_cast<void*>(stbi_load_16(path.c_str(), &width, &height, &channels, 0))
              : static_cast<void*>(stbi_load(path.c_str(), &width, &height, &channels, 0)),
      stbi_image_free);
  if (!data) {
    const char* why = stbi_failure_reason();
    throw io_error("cannot read image '" + path + "': " + (why ? why : "unknown error"));
  }
  if (width <= 0 || height <= 0 || channels < 1 || channels > 4)
    throw io_error("cannot read image '" + path + "': unsupported layout (" + std::to_string(width) + " x " +
                   std::to_string(height) + ", " + std::to_string(channels) + " channels)");
  const double scale = sixteen ? 65535.0 : 255.0;
  const auto* p8 = static_cast<const unsigned char*>(data.get());
  const auto* p16 = static_cast<const unsigned short*>(data.get());
  auto sample = [&](std::size_t k) { return (sixteen ? double(p16[k]) : double(p8[k])) / scale; };
  std::vector<double> values(std::size_t(width) * std::size_t(height));
  for (std::size_t px = 0; px < values.size(); ++px) {
    const std::size_t base = px * std::size_t(channels);
    double y;
    if (channels <= 2)
      y = sample(base);  // grey (+ alpha)
    else
      y = 0.299 * sample(base) + 0.587 * sample(base + 1) + 0.114 * sample(base + 2);
    y = std::min(1.0, std::max(0.0, y));
    values[px] = options.invert ? 1.0 - y : y;
  }
  return ImageDensity(width, height, std::move(values));
}

}  // namespace pdm

#endif  // PDM_DENSITY_IMAGE_IO_HPP
