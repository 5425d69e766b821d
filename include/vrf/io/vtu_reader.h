#pragma once
/// \file VTK XML ".vtu" UnstructuredGrid reader: ascii, inline base64 binary, appended raw and
/// appended base64 data; zlib-compressed blocks (vtkZLibDataCompressor); header_type UInt32 and
/// UInt64; Int8..UInt64, Float32, Float64 arrays; little- and big-endian byte order; file
/// versions 0.1 to 2.2 (ParaView, VTK, foamToVTK and meshio output).

#include <string>
#include <string_view>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

class MappedFile;

/// Parses the bytes of a .vtu file; `source` names it in errors.
///
/// Points and every PointData/CellData array are stored as float arrays that remember their
/// file type; an integer point array named "GlobalNodeIds" becomes HexMesh::globalNodeIds
/// instead. FieldData (e.g. TimeValue) is ignored. Several <Piece>s are merged as mergePieces
/// (pvtu_reader.h) does. Any defect throws InputError "<source>: <place>: <what>", where place
/// names the element and its line (`DataArray "offsets" (line 12)`); sizes in the file are
/// checked against the bytes present (and zlib's maximum ratio) before anything is allocated.
/// Then each array's decoded size is charged to a memory estimate (with the file's own bytes)
/// before it is allocated or inflated: past `memoryBudgetBytes` the read stops with an
/// InputError giving the estimate. Two arrays of one name in PointData (or CellData) are an
/// InputError naming both.
/// `mapping`, when the bytes are a mapped file's, gets the pages of appended raw data back as
/// they are decoded (MappedFile::release), so that the load does not keep the file resident.
mesh::HexMesh parseVtu(std::string_view bytes, const std::string& source,
                       std::uint64_t memoryBudgetBytes = defaultReadLimits().memoryBudgetBytes,
                       const MappedFile* mapping = nullptr);

}  // namespace vrf::io
