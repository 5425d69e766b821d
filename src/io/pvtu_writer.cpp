#include "vrf/io/pvtu_writer.h"

#include <string>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/output_plan.h"
#include "vrf/mesh/submesh.h"

namespace vrf::io {
namespace {

std::filesystem::path piecePath(const std::filesystem::path& pvtu, std::size_t index) {
  std::filesystem::path piece = pvtu;
  piece.replace_filename(pvtu.stem().string() + "_" + std::to_string(index) + ".vtu");
  return piece;
}

}  // namespace

std::vector<std::filesystem::path> writePvtu(const mesh::HexMesh& mesh, const std::filesystem::path& path,
                                             const PvtuWriteOptions& options) {
  OutputPlan plan;
  return writePvtu(mesh, path, options, plan);
}

std::vector<std::filesystem::path> writePvtu(const mesh::HexMesh& mesh, const std::filesystem::path& path,
                                             const PvtuWriteOptions& options, OutputPlan& plan) {
  const std::size_t cells = mesh.cellCount();
  if (options.pieces < 1 || static_cast<std::size_t>(options.pieces) > cells)
    throwInputError(path.string(), "--pieces",
                    "must be between 1 and the number of cells (" + std::to_string(cells) + "), got " +
                        std::to_string(options.pieces));
  const auto pieces = static_cast<std::size_t>(options.pieces);
  // Every path checked before the first byte is written; the plan commits in this order, so the
  // .pvtu, added last, appears only after every piece it names.
  std::vector<std::size_t> pieceIndices;
  for (std::size_t i = 0; i < pieces; ++i) pieceIndices.push_back(plan.addOutput(piecePath(path, i), "piece"));
  const std::size_t pvtuIndex = plan.addOutput(path, "output");
  std::vector<std::filesystem::path> written;
  std::string pieceList;
  for (std::size_t i = 0; i < pieces; ++i) {
    mesh::HexMesh piece = mesh::extractCells(mesh, cells * i / pieces, cells * (i + 1) / pieces);
    if (!options.globalIds) piece.globalNodeIds.clear();
    const std::filesystem::path& target = plan.outputPath(pieceIndices[i]);
    writeVtu(piece, plan.open(pieceIndices[i]), options.vtu);
    pieceList += "    <Piece Source=\"" + target.filename().string() + "\"/>\n";
    written.push_back(target);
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
  plan.open(pvtuIndex).write(xml);
  plan.commit();
  return written;
}

}  // namespace vrf::io
