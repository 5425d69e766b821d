#pragma once
/// \file PNG previews (8 or 16 bit, sRGB-encoded) and a PNG reader for tests and `vrf compare`.
/// This module is the only code that includes libpng; its errors become InputErrors here.

#include <filesystem>
#include <string>
#include <string_view>

#include "vrf/image/image.h"
#include "vrf/image/preview.h"

namespace vrf::image {

/// Encodes `image` with encodePreview(image, options) and writes it to `path` atomically, tagged
/// sRGB. InputError naming `path` on any failure.
void writePngPreview(const Image& image, const std::filesystem::path& path, const PreviewOptions& options = {});

/// The bytes of a PNG file holding `preview`; `name` is used in error messages.
std::string encodePng(const EncodedPreview& preview, std::string_view name);

/// Reads a PNG (any bit depth, gray / gray+alpha / RGB / RGBA / palette) into channels R, G, B
/// (gray is replicated) and A when the file has alpha or a transparency chunk. Samples are the
/// stored codes divided by the largest code (255 or 65535): display-encoded values in [0, 1], not
/// linearised, and alpha is straight, as PNG stores it. A missing, truncated or malformed file
/// throws a one-line InputError naming `path`.
Image readPng(const std::filesystem::path& path);

/// As readPng, from the bytes of a file; `source` names it in error messages.
Image decodePng(std::string_view bytes, std::string_view source);

}  // namespace vrf::image
