#include "vrf/io/vtm_reader.h"

#include <algorithm>
#include <pugixml.hpp>
#include <system_error>
#include <unordered_map>

#include "vtk_xml_root.h"
#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/listed_file.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/time_series.h"
#include "vrf/mesh/node_merge.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

/// Walks the Block/Piece tree of a .vtm, collecting its file leaves.
class LeafCollector {
 public:
  LeafCollector(std::string_view bytes, const fs::path& path, bool allowOutsideFiles)
      : bytes_(bytes), path_(path), source_(path.string()), allowOutside_(allowOutsideFiles) {}

  void collect(pugi::xml_node parent, const std::string& prefix, int depth) {
    std::size_t index = 0;
    for (pugi::xml_node child : parent.children()) {
      const std::string_view kind = child.name();
      if (kind != "Block" && kind != "Piece" && kind != "DataSet") continue;
      std::string place = prefix + std::string(kind) + " " + std::to_string(index++);
      if (const std::string_view name = child.attribute("name").value(); !name.empty())
        place += " '" + std::string(name) + "'";
      if (kind != "DataSet") {
        if (depth >= kMaxMultiBlockDepth)
          throwInputError(source_, place + " (" + xml::lineOf(bytes_, child.offset_debug()) + ")",
                          "blocks nested deeper than " + std::to_string(kMaxMultiBlockDepth));
        collect(child, place + " > ", depth + 1);
        continue;
      }
      place += " (" + xml::lineOf(bytes_, child.offset_debug()) + ")";
      const std::string_view name = child.attribute("file").value();
      if (name.empty()) continue;  // an empty block: ParaView writes it without a file
      if (name.find('\0') != std::string_view::npos) throwInputError(source_, place, "the file name holds a NUL character");
      const ListedFile listed = resolveListedFile(path_, name);
      if (listed.outside && !allowOutside_)
        throwInputError(source_, place,
                        "file '" + std::string(name) +
                            "' leaves the folder of the .vtm; its blocks must lie in it or below it "
                            "(--allow-outside-pieces follows such paths)");
      const auto [earlier, inserted] = seen_.emplace(listed.path.string(), leaves_.size());
      if (!inserted)
        throwInputError(source_, place,
                        "file '" + std::string(name) + "' is also " + leaves_[earlier->second].place +
                            "; every block file must be listed once");
      leaves_.push_back({listed.path, std::string(name), place});
    }
  }

  std::vector<MultiBlockLeaf> take() { return std::move(leaves_); }

 private:
  std::string_view bytes_;
  const fs::path& path_;
  std::string source_;
  bool allowOutside_;
  std::vector<MultiBlockLeaf> leaves_;
  std::unordered_map<std::string, std::size_t> seen_;  ///< Normal path -> leaf index.
};

}  // namespace

std::vector<MultiBlockLeaf> parseVtmBlockList(std::string_view bytes, const fs::path& path, bool allowOutsideFiles) {
  const std::string source = path.string();
  pugi::xml_document document;
  const pugi::xml_node blocks = xml::loadVtkXmlRoot(document, bytes, source, "vtkMultiBlockDataSet");
  LeafCollector collector(bytes, path, allowOutsideFiles);
  collector.collect(blocks, "", 0);
  return collector.take();
}

bool isSurfaceBlock(const fs::path& file) { return lowerExtension(file) == ".vtp"; }

mesh::HexMesh readVtm(const fs::path& path, const ReadLimits& limits, std::vector<std::string>* notes) {
  const std::string source = path.string();
  const std::string text = readInputFile(path);
  const std::vector<MultiBlockLeaf> leaves = parseVtmBlockList(text, path, limits.allowOutsidePieces);
  std::vector<mesh::HexMesh> volumes;
  std::uint64_t held = text.size();
  for (const MultiBlockLeaf& leaf : leaves) {
    const std::string file = "file '" + leaf.name + "': ";
    std::error_code statusError;
    const fs::file_status status = fs::status(leaf.file, statusError);
    if (status.type() == fs::file_type::not_found) throwInputError(source, leaf.place, file + "not found");
    if (status.type() != fs::file_type::regular)
      throwInputError(source, leaf.place, file + "not a regular file; inputs must be regular files");
    const std::string ext = lowerExtension(leaf.file);
    if (ext == ".vtm" || isTimeSeriesPath(leaf.file))
      throwInputError(source, leaf.place, file + "a block must be a mesh file, not another " + ext);
    if (isSurfaceBlock(leaf.file)) {
      if (notes) notes->push_back("note: " + source + ": " + leaf.place + ": skipped (polygonal data: a boundary surface, no 3-D cells)");
      continue;
    }
    if (held >= limits.memoryBudgetBytes)
      throwInputError(source, leaf.place,
                      "the blocks before it already hold an estimated " + describeBytes(held) +
                          ", the memory budget of " + describeBytes(limits.memoryBudgetBytes) +
                          " (raise it with --max-memory)");
    ReadLimits remaining = limits;
    remaining.memoryBudgetBytes = limits.memoryBudgetBytes - held;
    try {
      volumes.push_back(readMeshUnvalidated(leaf.file, nullptr, remaining));
    } catch (const InputError& error) {
      // One line naming the .vtm, the leaf, then the leaf's own "<file>: <place>: <what>".
      throwInputError(source, leaf.place, error.what());
    }
    held += volumes.back().memoryBytes();
  }
  if (volumes.empty())
    throwInputError(source, "vtkMultiBlockDataSet",
                    leaves.empty() ? "names no block files" : "holds no volume block (every block is a boundary surface)");
  return mesh::mergeSharedNodes(std::move(volumes), source);
}

}  // namespace vrf::io
