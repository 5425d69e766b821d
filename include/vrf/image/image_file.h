#pragma once
/// \file Reading an image whatever its format, for `vrf compare`.

#include <filesystem>
#include <string>
#include <string_view>

#include "vrf/image/exr.h"
#include "vrf/image/image.h"

namespace vrf::image {

/// Reads an EXR, PNG, TIFF or P6 PPM file, recognised by its first bytes (not its extension), with
/// readExr / readPng / readTiff / readPpm semantics. `attributes` (if not null) receives the EXR string
/// attributes and is cleared for other formats. InputError for any other content.
Image readImageFile(const std::filesystem::path& path, ExrAttributes* attributes = nullptr);

/// The format of the image file at `path` by its first bytes: "exr", "png", "tiff", "ppm", or ""
/// for anything else. InputError when the file cannot be opened.
std::string imageFileFormat(const std::filesystem::path& path);

}  // namespace vrf::image
