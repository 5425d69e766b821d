#pragma once
/// \file Binary PPM (P6, 8 or 16 bit): the simplest interchange format for `vrf compare` and for
/// tools without PNG support. No alpha, no colour tagging: codes are the same sRGB-encoded preview
/// codes a PNG would hold.

#include <filesystem>
#include <string>
#include <string_view>

#include "vrf/image/image.h"
#include "vrf/image/preview.h"

namespace vrf::image {

/// Encodes `image` with encodePreview (writeAlpha is ignored: PPM has no alpha) and writes a P6
/// file with maxval 255 or 65535 to `path` atomically. InputError naming `path` on failure.
void writePpm(const Image& image, const std::filesystem::path& path, const PreviewOptions& options = {});

/// The bytes of a P6 file holding the R, G, B codes of `preview` (alpha dropped).
std::string encodePpm(const EncodedPreview& preview);

/// Reads a P6 file into channels R, G, B holding code / maxval (display-encoded, not linearised).
/// A missing, truncated or malformed file throws a one-line InputError naming `path`.
Image readPpm(const std::filesystem::path& path);

/// As readPpm, from the bytes of a file; `source` names it in error messages.
Image decodePpm(std::string_view bytes, std::string_view source);

}  // namespace vrf::image
