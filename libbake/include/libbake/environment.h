// Environment images for the preview's reflective and translucent modes and their reference.
#pragma once

#include <memory>
#include <string>

#include "libtrace/reference_render.h"

namespace libbake {

// Reads an equirectangular image (any format OpenImageIO reads; row 0 looks straight up, the image's
// centre column looks towards -z) as linear RGB: 8- and 16-bit integer images are taken as sRGB unless
// the file says it is linear, float images as linear. One channel is grey; alpha is ignored. Errors:
// InputMissing (no such file), InputCorrupt (unreadable or not an image), TooLarge (over 8192 x 4096: 400 MB
// as linear floats).
std::shared_ptr<const libtrace::EnvironmentMap> loadEnvironment(const std::string& path);

}  // namespace libbake
