#include "shared/io/rgb_png.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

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
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  std::vector<uchar> png;
  try {
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (!cv::imencode(".png", bgr, png)) return InternalError("PNG encoding failed");
  } catch (const cv::Exception& e) {
    return InternalError(std::string("PNG encoding failed: ") + e.what());
  }
  return std::string(reinterpret_cast<const char*>(png.data()), png.size());
}

}  // namespace cartomatic::io
