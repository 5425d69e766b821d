#pragma once
/// \file Reading an image whatever its format, for `vrf compare`.

#include <filesystem>

#include "vrf/image/exr.h"
#include "vrf/image/image.h"

namespace vrf::image {

/// Reads an EXR, PNG or P6 PPM file, recognised by its first bytes (not its extension), with
/// readExr / readPng / readPpm semantics. `attributes` (if not null) receives the EXR string
/// attributes and is cleared for other formats. InputError for any other content.
Image readImageFile(const std::filesystem::path& path, ExrAttributes* attributes = nullptr);

}  // namespace vrf::image
