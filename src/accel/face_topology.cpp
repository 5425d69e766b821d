#include "vrf/accel/face_topology.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <string>

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"

namespace vrf::accel {
namespace {

/// The four node ids of a face, sorted: the identity of the face whichever cell looks at it.
std::array<mesh::NodeId, 4> sortedFaceNodes(const mesh::Hex& hex, unsigned face) {
  std::array<mesh::NodeId, 4> nodes{};
  for (unsigned i = 0; i < 4; ++i) nodes[i] = hex[kHexFaces[face][i]];
  std::sort(nodes.begin(), nodes.end());
  return nodes;
}

}  // namespace

FaceTopology::FaceTopology(const mesh::HexMesh& mesh) {
  const std::size_t cells = mesh.cells.size();
  const std::size_t faces = cells * 6;
  neighbourCell_.assign(faces, kNoCell);
  neighbourFace_.assign(faces, 0);

  // Bucket every face by its lowest node (a counting sort: two linear passes). Faces that match
  // share their lowest node, so only faces within one bucket need comparing.
  std::vector<std::uint64_t> bucketStart(mesh.points.size() + 1, 0);
  auto lowestNode = [&](std::size_t f) {
    const mesh::Hex& hex = mesh.cells[f / 6];
    const auto& q = kHexFaces[f % 6];
    return std::min(std::min(hex[q[0]], hex[q[1]]), std::min(hex[q[2]], hex[q[3]]));
  };
  for (std::size_t f = 0; f < faces; ++f) ++bucketStart[lowestNode(f) + 1];
  for (std::size_t n = 0; n < mesh.points.size(); ++n) bucketStart[n + 1] += bucketStart[n];
  // 64-bit face references: cells * 6 may pass 2^32.
  std::vector<std::uint64_t> bucketed(faces);
  {
    std::vector<std::uint64_t> fill(bucketStart.begin(), bucketStart.end() - 1);
    for (std::size_t f = 0; f < faces; ++f) bucketed[fill[lowestNode(f)]++] = f;
  }

  std::atomic<std::uint64_t> firstOverShared{~std::uint64_t{0}};
  std::atomic<std::size_t> interior{0};
  parallelForChunks(mesh.points.size(), 1u << 12, [&](std::size_t begin, std::size_t end) {
    std::size_t localInterior = 0;
    for (std::size_t n = begin; n < end; ++n) {
      const std::uint64_t b0 = bucketStart[n];
      const std::uint64_t b1 = bucketStart[n + 1];
      for (std::uint64_t i = b0; i < b1; ++i) {
        const std::uint64_t fi = bucketed[i];
        const auto key = sortedFaceNodes(mesh.cells[fi / 6], static_cast<unsigned>(fi % 6));
        for (std::uint64_t j = i + 1; j < b1; ++j) {
          const std::uint64_t fj = bucketed[j];
          if (sortedFaceNodes(mesh.cells[fj / 6], static_cast<unsigned>(fj % 6)) != key) continue;
          if (neighbourCell_[fi] != kNoCell || neighbourCell_[fj] != kNoCell) {
            // A third face with the same nodes: remember the smallest offender for the message.
            std::uint64_t seen = firstOverShared.load();
            const std::uint64_t offender = std::max(fi, fj);
            while (offender < seen && !firstOverShared.compare_exchange_weak(seen, offender)) {
            }
            continue;
          }
          neighbourCell_[fi] = static_cast<mesh::CellId>(fj / 6);
          neighbourFace_[fi] = static_cast<std::uint8_t>(fj % 6);
          neighbourCell_[fj] = static_cast<mesh::CellId>(fi / 6);
          neighbourFace_[fj] = static_cast<std::uint8_t>(fi % 6);
          ++localInterior;
        }
      }
    }
    interior += localInterior;
  });
  if (firstOverShared.load() != ~std::uint64_t{0}) {
    const std::uint64_t f = firstOverShared.load();
    throwInputError("mesh", "cell " + std::to_string(f / 6) + " face " + std::to_string(f % 6),
                    "face shared by more than two cells (non-conforming mesh)");
  }
  interiorFaces_ = interior.load();
  for (std::size_t f = 0; f < faces; ++f) {
    if (neighbourCell_[f] == kNoCell) {
      boundary_.push_back({static_cast<mesh::CellId>(f / 6), static_cast<std::uint8_t>(f % 6)});
    }
  }
}

std::size_t FaceTopology::memoryBytes() const {
  return neighbourCell_.size() * sizeof(mesh::CellId) + neighbourFace_.size() +
         boundary_.size() * sizeof(CellFace);
}

}  // namespace vrf::accel
