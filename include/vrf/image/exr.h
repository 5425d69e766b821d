#pragma once
/// \file OpenEXR output and input: the renderer's primary product. RGBA is premultiplied (the EXR
/// convention); extra channels ("depth", "samples", ...) are always 32-bit float. This module is
/// the only code that includes OpenEXR; every library exception becomes an InputError here.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "vrf/image/image.h"

namespace vrf::image {

/// Header attributes stored as EXR string attributes, e.g. "vrf/version", "vrf/scene" (JSON text),
/// "vrf/camera", or the standard string attributes "owner", "comments", "capDate".
using ExrAttributes = std::map<std::string, std::string>;

/// Sample type of the R, G, B, A channels in the file.
enum class ExrPixelType { Float, Half };

/// Compression of the file.
enum class ExrCompression { None, Zip, Piz };

/// How writeExr writes a file.
struct ExrOptions {
  ExrPixelType rgbaType = ExrPixelType::Float;  ///< Half rounds RGBA to half precision (~1e-3 relative).
  ExrCompression compression = ExrCompression::Zip;
  ExrAttributes attributes;       ///< Written as string attributes (names must not be empty).
  bool chromaticities = true;     ///< Tag the standard "chromaticities" attribute: linear Rec.709/sRGB primaries, D65.
};

/// Writes every channel of `image` (at least 1 x 1) to `path` atomically: the file appears
/// complete or not at all. InputError naming `path` on any failure.
void writeExr(const Image& image, const std::filesystem::path& path, const ExrOptions& options = {});

/// Encodes `image` as the bytes of an EXR file; `name` is used in error messages.
std::string encodeExr(const Image& image, std::string_view name, const ExrOptions& options = {});

/// Reads all channels of the first part of `path` as float, R, G, B, A first (those present), then
/// the others in file order. If `attributes` is not null it receives every string attribute of
/// the header. A missing, truncated or malformed file throws a one-line InputError naming `path`.
Image readExr(const std::filesystem::path& path, ExrAttributes* attributes = nullptr);

/// As readExr, from the bytes of a file; `source` names it in error messages.
Image decodeExr(std::string_view bytes, std::string_view source, ExrAttributes* attributes = nullptr);

}  // namespace vrf::image
