#include "vrf/accel/face_topology.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel.h"

namespace vrf::accel {
namespace {

/// The four node ids of a face, sorted (a five-exchange sorting network, branch-free): the
/// identity of the face whichever cell looks at it.
std::array<mesh::NodeId, 4> sortedFaceNodes(const mesh::Hex& hex, unsigned face) {
  const auto& q = kHexFaces[face];
  mesh::NodeId a = hex[q[0]], b = hex[q[1]], c = hex[q[2]], d = hex[q[3]];
  const auto order = [](mesh::NodeId& x, mesh::NodeId& y) {
    const mesh::NodeId low = std::min(x, y);
    y = std::max(x, y);
    x = low;
  };
  order(a, b);
  order(c, d);
  order(a, c);
  order(b, d);
  order(b, c);
  return {a, b, c, d};
}

mesh::NodeId lowestFaceNode(const mesh::Hex& hex, unsigned face) {
  const auto& q = kHexFaces[face];
  return std::min(std::min(hex[q[0]], hex[q[1]]), std::min(hex[q[2]], hex[q[3]]));
}

/// Nodes per coarse bin: at least 2^12 (a bin's faces, about six per node, then fit a core's
/// cache while they are sorted by node), and at most 2^14 bins (the histogram stays small).
constexpr unsigned kMinBinShift = 12;
constexpr std::size_t kMaxBins = std::size_t{1} << 14;
/// At most this many cell chunks in the coarse pass (the histogram has one row per chunk), each
/// of at least 2^14 cells.
constexpr std::size_t kMaxCellChunks = 256;
constexpr std::size_t kMinCellChunk = std::size_t{1} << 14;
/// Tasks of the fine pass (fixed runs of bins; enough to balance any thread count seen here).
constexpr std::size_t kBinTasks = 256;
/// Faces of one node up to this many are sorted by insertion (the usual case: six).
constexpr std::size_t kInsertionSortLimit = 16;

/// What matching found, merged over the tasks (sums and minimums: the same in any order).
struct MatchTotals {
  std::atomic<std::size_t> interior{0};
  std::atomic<std::uint64_t> firstOverShared{std::numeric_limits<std::uint64_t>::max()};

  void noteOverShared(std::uint64_t face) {
    std::uint64_t seen = firstOverShared.load();
    while (face < seen && !firstOverShared.compare_exchange_weak(seen, face)) {
    }
  }
};

/// Scratch buffers handed from task to task, so that a build touches about as many fresh pages
/// as there are threads' worth of scratch (fresh pages are what large builds pay most for).
template <typename Scratch>
class ScratchPool {
 public:
  std::unique_ptr<Scratch> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return std::make_unique<Scratch>();
    std::unique_ptr<Scratch> scratch = std::move(free_.back());
    free_.pop_back();
    return scratch;
  }
  void give(std::unique_ptr<Scratch> scratch) {
    const std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(scratch));
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Scratch>> free_;
};

/// The matching. The coarse pass lists each cell once per bin that holds the lowest node of
/// some of its faces, as an Entry (cell << 6 | mask of those faces): a cell's faces mostly share
/// two or three bins, so this is about a third of the memory of one reference per face. Entry is
/// 32 bits while cell ids fit in 26 bits, else 64.
template <typename Entry>
class FaceMatcher {
 public:
  FaceMatcher(const mesh::HexMesh& mesh, mesh::CellId* neighbourCell, std::uint8_t* neighbourFace)
      : mesh_(mesh), neighbourCell_(neighbourCell), neighbourFace_(neighbourFace) {
    const std::size_t nodes = mesh.points.size();
    while ((nodes >> binShift_) >= kMaxBins) ++binShift_;
    bins_ = std::max<std::size_t>(1, (nodes + (std::size_t{1} << binShift_) - 1) >> binShift_);
    const std::size_t cells = mesh.cells.size();
    cellChunk_ = std::max(kMinCellChunk, (cells + kMaxCellChunks - 1) / kMaxCellChunks);
    cellChunks_ = (cells + cellChunk_ - 1) / cellChunk_;
  }

  void run(MatchTotals& totals) {
    const std::size_t cells = mesh_.cells.size();
    if (cells == 0) return;
    // Coarse pass: per cell chunk, how many entries fall in each bin; then each chunk's first
    // slot per bin, chunks in order within a bin, so a bin lists its entries in cell order.
    std::vector<std::size_t> slots(cellChunks_ * bins_, 0);
    parallelForChunks(cells, cellChunk_, [&](std::size_t begin, std::size_t end) {
      std::size_t* row = &slots[begin / cellChunk_ * bins_];
      for (std::size_t c = begin; c < end; ++c) {
        forEachBin(mesh_.cells[c], [&](std::size_t bin, unsigned /*mask*/) { ++row[bin]; });
      }
    });
    binStart_.assign(bins_ + 1, 0);
    for (std::size_t chunk = 0; chunk < cellChunks_; ++chunk)
      for (std::size_t bin = 0; bin < bins_; ++bin) binStart_[bin + 1] += slots[chunk * bins_ + bin];
    for (std::size_t bin = 0; bin < bins_; ++bin) binStart_[bin + 1] += binStart_[bin];
    {
      std::vector<std::size_t> cursor(binStart_.begin(), binStart_.end() - 1);
      for (std::size_t chunk = 0; chunk < cellChunks_; ++chunk) {
        for (std::size_t bin = 0; bin < bins_; ++bin) {
          const std::size_t count = slots[chunk * bins_ + bin];
          slots[chunk * bins_ + bin] = cursor[bin];
          cursor[bin] += count;
        }
      }
    }
    binned_ = std::make_unique_for_overwrite<Entry[]>(binStart_.back());
    adviseHugePages(binned_.get(), binStart_.back() * sizeof(Entry));
    parallelForChunks(cells, cellChunk_, [&](std::size_t begin, std::size_t end) {
      std::size_t* row = &slots[begin / cellChunk_ * bins_];
      for (std::size_t c = begin; c < end; ++c) {
        forEachBin(mesh_.cells[c], [&](std::size_t bin, unsigned mask) {
          binned_[row[bin]++] = static_cast<Entry>((static_cast<Entry>(c) << 6) | mask);
        });
      }
    });
    slots = std::vector<std::size_t>();

    // Fine pass and matching, per bin, in fixed runs of bins.
    const std::size_t binGrain = (bins_ + kBinTasks - 1) / kBinTasks;
    ScratchPool<Scratch> pool;
    parallelForChunks(bins_, binGrain, [&](std::size_t begin, std::size_t end) {
      std::unique_ptr<Scratch> scratch = pool.take();
      std::size_t interior = 0;
      std::uint64_t overShared = std::numeric_limits<std::uint64_t>::max();
      for (std::size_t bin = begin; bin < end; ++bin) matchBin(bin, *scratch, interior, overShared);
      pool.give(std::move(scratch));
      totals.interior += interior;
      if (overShared != std::numeric_limits<std::uint64_t>::max()) totals.noteOverShared(overShared);
    });
    binned_.reset();
  }

 private:
  /// A face of the bin with its sorted nodes: the lowest (as an offset in the bin) and the rest.
  struct Pending {
    mesh::NodeId lowest;
    std::array<mesh::NodeId, 3> rest;
    std::uint64_t face;
  };
  /// A face of one node: the other three nodes and the face.
  struct Keyed {
    std::array<mesh::NodeId, 3> rest;
    std::uint64_t face;
  };
  struct Scratch {
    std::vector<Pending> pending;
    std::vector<Keyed> keyed;
    std::vector<std::size_t> nodeEnd;
  };

  static bool sameNodes(const Keyed& a, const Keyed& b) {
    return a.rest[0] == b.rest[0] && a.rest[1] == b.rest[1] && a.rest[2] == b.rest[2];
  }
  static bool nodesBefore(const Keyed& a, const Keyed& b) {
    if (a.rest[0] != b.rest[0]) return a.rest[0] < b.rest[0];
    if (a.rest[1] != b.rest[1]) return a.rest[1] < b.rest[1];
    return a.rest[2] < b.rest[2];
  }

  /// Calls visit(bin, mask) once per distinct bin of the lowest nodes of the cell's faces, with
  /// the mask of the faces whose lowest node lies in it, bins in order of their first face.
  template <typename Visit>
  void forEachBin(const mesh::Hex& hex, Visit&& visit) const {
    std::size_t bins[6];
    for (unsigned f = 0; f < 6; ++f) bins[f] = lowestFaceNode(hex, f) >> binShift_;
    unsigned done = 0;
    for (unsigned f = 0; f < 6; ++f) {
      if ((done >> f) & 1u) continue;
      unsigned mask = 0;
      for (unsigned g = f; g < 6; ++g) mask |= bins[g] == bins[f] ? 1u << g : 0u;
      done |= mask;
      visit(bins[f], mask);
    }
  }

  void matchBin(std::size_t bin, Scratch& s, std::size_t& interior, std::uint64_t& overShared) {
    const std::size_t begin = binStart_[bin], end = binStart_[bin + 1];
    if (begin == end) return;
    const std::size_t firstNode = bin << binShift_;
    const std::size_t width = std::min(std::size_t{1} << binShift_, mesh_.points.size() - firstNode);
    s.pending.clear();
    s.nodeEnd.assign(width + 1, 0);
    for (std::size_t i = begin; i < end; ++i) {
      const Entry entry = binned_[i];
      const std::uint64_t cell = entry >> 6;
      const mesh::Hex& hex = mesh_.cells[cell];
      for (unsigned mask = static_cast<unsigned>(entry & 63u); mask != 0; mask &= mask - 1) {
        const auto f = static_cast<unsigned>(std::countr_zero(mask));
        const std::array<mesh::NodeId, 4> n = sortedFaceNodes(hex, f);
        const auto lowest = static_cast<mesh::NodeId>(n[0] - firstNode);
        s.pending.push_back({lowest, {n[1], n[2], n[3]}, cell * 6 + f});
        ++s.nodeEnd[lowest + 1];
      }
    }
    for (std::size_t k = 0; k < width; ++k) s.nodeEnd[k + 1] += s.nodeEnd[k];
    // Stable scatter by lowest node: within a node the faces stay in face-index order.
    s.keyed.resize(s.pending.size());
    for (const Pending& p : s.pending) s.keyed[s.nodeEnd[p.lowest]++] = {p.rest, p.face};
    // nodeEnd[k] is now the end of node k's faces (and the start of node k + 1's).
    std::size_t first = 0;
    for (std::size_t k = 0; k < width; ++k) {
      const std::size_t last = s.nodeEnd[k];
      if (last - first == 1) {
        markBoundary(s.keyed[first].face);
      } else if (last > first) {
        matchNode(s.keyed.data() + first, s.keyed.data() + last, interior, overShared);
      }
      first = last;
    }
  }

  /// Sorts the faces of one node by (other nodes, face) and pairs equal ones.
  void matchNode(Keyed* first, Keyed* last, std::size_t& interior, std::uint64_t& overShared) {
    if (static_cast<std::size_t>(last - first) <= kInsertionSortLimit) {
      // Insertion sort on the nodes alone: stable, and the faces arrive in face-index order.
      for (Keyed* i = first + 1; i < last; ++i) {
        const Keyed item = *i;
        Keyed* j = i;
        for (; j > first && nodesBefore(item, *(j - 1)); --j) *j = *(j - 1);
        *j = item;
      }
    } else {
      std::stable_sort(first, last, nodesBefore);
    }
    // Runs of equal nodes: one face is on the boundary, two are neighbours; a third on the same
    // nodes (the run's third in face-index order) is an error, reported for the smallest such.
    for (Keyed* i = first; i < last;) {
      Keyed* j = i + 1;
      while (j < last && sameNodes(*j, *i)) ++j;
      if (j - i == 2) {
        pair(i[0].face, i[1].face);
        ++interior;
      } else {
        for (Keyed* k = i; k < j; ++k) markBoundary(k->face);
        if (j - i > 2) overShared = std::min(overShared, i[2].face);
      }
      i = j;
    }
  }

  void pair(std::uint64_t a, std::uint64_t b) {
    neighbourCell_[a] = static_cast<mesh::CellId>(b / 6);
    neighbourFace_[a] = static_cast<std::uint8_t>(b % 6);
    neighbourCell_[b] = static_cast<mesh::CellId>(a / 6);
    neighbourFace_[b] = static_cast<std::uint8_t>(a % 6);
  }

  void markBoundary(std::uint64_t face) {
    neighbourCell_[face] = kNoCell;
    neighbourFace_[face] = 0;
  }

  const mesh::HexMesh& mesh_;
  mesh::CellId* neighbourCell_;
  std::uint8_t* neighbourFace_;
  unsigned binShift_ = kMinBinShift;
  std::size_t bins_ = 1;
  std::size_t cellChunk_ = kMinCellChunk;
  std::size_t cellChunks_ = 0;
  std::vector<std::size_t> binStart_;
  std::unique_ptr<Entry[]> binned_;  ///< Entries by bin, in cell order within a bin.
};

}  // namespace

FaceTopology::FaceTopology(const mesh::HexMesh& mesh, const FaceTopologyOptions& options) {
  const std::size_t cells = mesh.cells.size();
  faceCount_ = cells * 6;
  builtCells_ = std::make_unique_for_overwrite<mesh::CellId[]>(faceCount_);
  builtFaces_ = std::make_unique_for_overwrite<std::uint8_t[]>(faceCount_);
  // 30 bytes per cell written once: fault them in as huge pages (core/huge_pages.h).
  adviseHugePages(builtCells_.get(), faceCount_ * sizeof(mesh::CellId));
  adviseHugePages(builtFaces_.get(), faceCount_);
  neighbourCell_ = builtCells_.get();
  neighbourFace_ = builtFaces_.get();

  // Every face is in exactly one node's run, so matching writes every entry of both arrays.
  MatchTotals totals;
  if (cells < (std::size_t{1} << 26) && !options.wideEntries) {
    FaceMatcher<std::uint32_t>(mesh, builtCells_.get(), builtFaces_.get()).run(totals);
  } else {
    FaceMatcher<std::uint64_t>(mesh, builtCells_.get(), builtFaces_.get()).run(totals);
  }
  if (totals.firstOverShared.load() != std::numeric_limits<std::uint64_t>::max()) {
    const std::uint64_t f = totals.firstOverShared.load();
    throwInputError("mesh", "cell " + std::to_string(f / 6) + " face " + std::to_string(f % 6),
                    "face shared by more than two cells (non-conforming mesh)");
  }
  interiorFaces_ = totals.interior.load();
  collectBoundaryFaces();
}

namespace {

void checkStoredSizes(std::size_t cells, std::size_t neighbourCells, std::size_t neighbourFaces,
                      const std::string& source) {
  if (neighbourCells != cells * 6 || neighbourFaces != cells * 6)
    throwInputError(source, "face table", "has " + std::to_string(neighbourCells) + " and " +
                                          std::to_string(neighbourFaces) + " entries for " +
                                          std::to_string(cells) + " cells (6 per cell)");
}

}  // namespace

FaceTopology FaceTopology::fromStored(std::size_t cells, std::span<const mesh::CellId> neighbourCells,
                                      std::span<const std::uint8_t> neighbourFaces, const std::string& source) {
  checkStoredSizes(cells, neighbourCells.size(), neighbourFaces.size(), source);
  FaceTopology topology;
  topology.faceCount_ = cells * 6;
  topology.builtCells_ = std::make_unique_for_overwrite<mesh::CellId[]>(topology.faceCount_);
  topology.builtFaces_ = std::make_unique_for_overwrite<std::uint8_t[]>(topology.faceCount_);
  adviseHugePages(topology.builtCells_.get(), topology.faceCount_ * sizeof(mesh::CellId));
  adviseHugePages(topology.builtFaces_.get(), topology.faceCount_);
  parallelForChunks(topology.faceCount_, std::size_t{1} << 18, [&](std::size_t begin, std::size_t end) {
    std::copy(neighbourCells.begin() + static_cast<std::ptrdiff_t>(begin),
              neighbourCells.begin() + static_cast<std::ptrdiff_t>(end), topology.builtCells_.get() + begin);
    std::copy(neighbourFaces.begin() + static_cast<std::ptrdiff_t>(begin),
              neighbourFaces.begin() + static_cast<std::ptrdiff_t>(end), topology.builtFaces_.get() + begin);
  });
  topology.neighbourCell_ = topology.builtCells_.get();
  topology.neighbourFace_ = topology.builtFaces_.get();
  topology.checkStored(source);
  return topology;
}

FaceTopology FaceTopology::fromStored(std::size_t cells, std::vector<mesh::CellId>&& neighbourCells,
                                      std::vector<std::uint8_t>&& neighbourFaces, const std::string& source) {
  checkStoredSizes(cells, neighbourCells.size(), neighbourFaces.size(), source);
  FaceTopology topology;
  topology.faceCount_ = cells * 6;
  topology.storedCells_ = std::move(neighbourCells);
  topology.storedFaces_ = std::move(neighbourFaces);
  topology.neighbourCell_ = topology.storedCells_.data();
  topology.neighbourFace_ = topology.storedFaces_.data();
  topology.checkStored(source);
  return topology;
}

void FaceTopology::checkStored(const std::string& source) {
  const std::size_t cells = faceCount_ / 6;
  const mesh::CellId* neighbourCells = neighbourCell_;
  const std::uint8_t* neighbourFaces = neighbourFace_;
  // A table the walk can trust: every neighbour a cell of the mesh, every face number 0..5, and
  // every pairing mutual (the walk steps back across the face it came in by). The first face
  // that breaks it, in (cell, face) order, is reported.
  std::atomic<std::uint64_t> firstBad{std::numeric_limits<std::uint64_t>::max()};
  std::atomic<std::size_t> boundaryFaces{0};
  parallelForChunks(faceCount_, std::size_t{1} << 18, [&](std::size_t begin, std::size_t end) {
    std::size_t boundary = 0;
    for (std::size_t f = begin; f < end; ++f) {
      const mesh::CellId other = neighbourCells[f];
      if (other == kNoCell) {
        ++boundary;
        continue;
      }
      const std::uint8_t otherFace = neighbourFaces[f];
      const std::size_t back = std::size_t{other} * 6 + otherFace;
      if (other >= cells || otherFace >= 6 || neighbourCells[back] != f / 6 || neighbourFaces[back] != f % 6) {
        std::uint64_t seen = firstBad.load();
        while (f < seen && !firstBad.compare_exchange_weak(seen, f)) {
        }
        break;
      }
    }
    boundaryFaces += boundary;
  });
  if (const std::uint64_t f = firstBad.load(); f != std::numeric_limits<std::uint64_t>::max())
    throwInputError(source, "face table: cell " + std::to_string(f / 6) + " face " + std::to_string(f % 6),
                    "names a neighbour that is not a cell of the mesh or does not name it back");
  interiorFaces_ = (faceCount_ - boundaryFaces.load()) / 2;
  collectBoundaryFaces();
}

void FaceTopology::collectBoundaryFaces() {
  const std::size_t cells = faceCount_ / 6;
  // Boundary faces in (cell, face) order: counted per fixed chunk of cells, then each chunk
  // writes from its own offset.
  constexpr std::size_t kBoundaryChunk = std::size_t{1} << 16;
  std::vector<std::size_t> chunkStart((cells + kBoundaryChunk - 1) / kBoundaryChunk + 1, 0);
  parallelForChunks(cells, kBoundaryChunk, [&](std::size_t begin, std::size_t end) {
    std::size_t count = 0;
    for (std::size_t f = begin * 6; f < end * 6; ++f) count += neighbourCell_[f] == kNoCell ? 1 : 0;
    chunkStart[begin / kBoundaryChunk + 1] = count;
  });
  for (std::size_t i = 1; i < chunkStart.size(); ++i) chunkStart[i] += chunkStart[i - 1];
  boundary_.resize(chunkStart.back());
  parallelForChunks(cells, kBoundaryChunk, [&](std::size_t begin, std::size_t end) {
    CellFace* out = boundary_.data() + chunkStart[begin / kBoundaryChunk];
    for (std::size_t f = begin * 6; f < end * 6; ++f) {
      if (neighbourCell_[f] == kNoCell) {
        *out++ = {static_cast<mesh::CellId>(f / 6), static_cast<std::uint8_t>(f % 6)};
      }
    }
  });
}

std::size_t FaceTopology::memoryBytes() const {
  return faceCount_ * (sizeof(mesh::CellId) + sizeof(std::uint8_t)) + boundary_.size() * sizeof(CellFace);
}

}  // namespace vrf::accel
