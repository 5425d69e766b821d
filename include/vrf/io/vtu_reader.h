#pragma once
/// \file VTK XML ".vtu" UnstructuredGrid reader: ascii, inline base64 binary, appended raw and
/// appended base64 data; zlib-compressed blocks; header_type UInt32 and UInt64; Int8..UInt64,
/// Float32, Float64 arrays; little- and big-endian byte order.

#include <string>
#include <string_view>

#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// Parses the bytes of a .vtu file. `source` names it in errors.
mesh::HexMesh parseVtu(std::string_view bytes, const std::string& source);

}  // namespace vrf::io
