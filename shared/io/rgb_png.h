// A small RGB8 image (shared/core/objects.h RgbThumbnail: an object's crop)
// as a PNG file in memory (libpng, shared/io/image_codec.h), for objects/<id>.png in the
// mission's downloads (issue 16 §4).
#ifndef CARTOMATIC_SHARED_IO_RGB_PNG_H_
#define CARTOMATIC_SHARED_IO_RGB_PNG_H_

#include <string>

#include "shared/core/objects.h"
#include "shared/core/status.h"

namespace cartomatic::io {

// kInvalidArgument for an empty image or one whose bytes are not width *
// height * 3; kInternal if the encoder fails.
Result<std::string> EncodeRgbPng(const RgbThumbnail& image);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_RGB_PNG_H_
