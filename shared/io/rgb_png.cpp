#include "shared/io/rgb_png.h"

#include "shared/io/image_codec.h"

namespace cartomatic::io {

Result<std::string> EncodeRgbPng(const RgbThumbnail& image) {
  if (image.width <= 0 || image.height <= 0) {
    return InvalidArgumentError("RGB PNG: empty image (" + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + ")");
  }
  const size_t expected = static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3;
  if (image.rgb.size() != expected) {
    return InvalidArgumentError("RGB PNG: " + std::to_string(image.rgb.size()) + " bytes for a " +
                                std::to_string(image.width) + " x " + std::to_string(image.height) +
                                " RGB image, expected " + std::to_string(expected));
  }
  return EncodePng8(image.width, image.height, 3, image.rgb.data(),
                    static_cast<size_t>(image.width) * 3);
}

}  // namespace cartomatic::io
