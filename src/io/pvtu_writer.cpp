#include "vrf/io/pvtu_writer.h"

#include <string>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/mesh/submesh.h"

namespace vrf::io {

std::vector<std::filesystem::path> writePvtu(const mesh::HexMesh& mesh, const std::filesystem::path& path,
                                             const PvtuWriteOptions& options) {
  const std::size_t cells = mesh.cellCount();
  if (options.pieces < 1 || static_cast<std::size_t>(options.pieces) > cells)
    throwInputError(path.string(), "--pieces",
                    "must be between 1 and the number of cells (" + std::to_string(cells) + "), got " +
                        std::to_string(options.pieces));
  const auto pieces = static_cast<std::size_t>(options.pieces);
  std::vector<std::filesystem::path> written;
  std::string pieceList;
  for (std::size_t i = 0; i < pieces; ++i) {
    mesh::HexMesh piece = mesh::extractCells(mesh, cells * i / pieces, cells * (i + 1) / pieces);
    if (!options.globalIds) piece.globalNodeIds.clear();
    std::filesystem::path piecePath = path;
    piecePath.replace_filename(path.stem().string() + "_" + std::to_string(i) + ".vtu");
    writeVtu(piece, piecePath, options.vtu);
    pieceList += "    <Piece Source=\"" + piecePath.filename().string() + "\"/>\n";
    written.push_back(piecePath);
  }
  std::string arrays;
  for (const mesh::DataArray& a : mesh.pointData.arrays())
    arrays += "      <PDataArray type=\"" + std::string(a.sourceType == ScalarType::Float64 ? "Float64" : "Float32") +
              "\" Name=\"" + a.name + "\" NumberOfComponents=\"" + std::to_string(a.components) + "\"/>\n";
  if (options.globalIds) arrays += "      <PDataArray type=\"Int64\" Name=\"GlobalNodeIds\" NumberOfComponents=\"1\"/>\n";
  const std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      "  <PUnstructuredGrid GhostLevel=\"0\">\n"
      "    <PPointData>\n" +
      arrays +
      "    </PPointData>\n"
      "    <PPoints>\n"
      "      <PDataArray type=\"Float32\" NumberOfComponents=\"3\"/>\n"
      "    </PPoints>\n" +
      pieceList +
      "  </PUnstructuredGrid>\n"
      "</VTKFile>\n";
  AtomicOutputFile file(path);
  file.write(xml);
  file.commit();
  return written;
}

}  // namespace vrf::io
