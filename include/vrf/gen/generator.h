#pragma once
/// \file Analytic datasets: a flow of gen/flow.h sampled on the mesh of its domain
/// (gen/mesh_shapes.h). Built whole as a HexMesh (tests, the renderer's built-in input) or
/// streamed chunk by chunk into io::writeVtu, so meshes of tens of millions of cells are written
/// in bounded memory. Fields are evaluated at the node coordinates as stored (rounded to the
/// output precision), so they are exact for the mesh the file holds.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "vrf/core/scalar_type.h"
#include "vrf/gen/flow.h"
#include "vrf/gen/mesh_shapes.h"
#include "vrf/io/vtu_writer.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::gen {

/// Name of the velocity point array (3 components).
inline constexpr std::string_view kVelocityArray = "velocity";
/// Name of the optional exact gradient point array (9 components, row-major J_ij = du_i/dx_j).
inline constexpr std::string_view kGradientArray = "velocity_gradient_exact";

/// What to generate.
struct GenerateOptions {
  std::string flow = "taylor-vortex";                 ///< A name of flowNames().
  FlowParameters parameters;                          ///< Flow parameters (makeFlow).
  std::optional<std::array<int, 3>> resolution;       ///< Cells per logical axis; default: the flow's.
  double jitter = 0.0;                                ///< Interior node jitter, fraction of local size, 0..kMaxJitter.
  std::uint64_t seed = 1;                             ///< Jitter seed.
  ScalarType precision = ScalarType::Float32;         ///< Float32 or Float64, for points and fields.
  bool gradient = false;                              ///< Add the exact gradient array.
};

/// A flow on its mesh; nodes, cells and fields are computed on demand from their indices.
class Dataset {
 public:
  /// Validates the options (InputError for a bad flow, parameter, resolution or jitter).
  explicit Dataset(const GenerateOptions& options);

  const Flow& flow() const { return *flow_; }
  const MeshShape& shape() const { return *shape_; }
  const GenerateOptions& options() const { return options_; }

  /// Node position as stored: jittered, rounded to the output precision.
  Vec3d position(std::uint64_t node) const;

  /// The whole dataset in memory (float32 storage; sourceType records the precision).
  mesh::HexMesh toMesh() const;
  /// Cells [cellBegin, cellEnd) and only the nodes they use (ascending global id), with the
  /// global node ids in `globalNodeIds`: the part one MPI rank generates, in memory
  /// proportional to the part. Point values equal those of toMesh() bit for bit.
  mesh::HexMesh toMeshPart(std::uint64_t cellBegin, std::uint64_t cellEnd) const;

  /// Streaming description for io::writeVtu; the callbacks reference *this.
  io::VtuGrid describe() const;

 private:
  /// Positions and fields of the nodes `nodeIds`, in that order.
  void fillNodes(std::span<const std::uint64_t> nodeIds, mesh::HexMesh& mesh) const;
  GenerateOptions options_;
  std::unique_ptr<Flow> flow_;
  std::unique_ptr<MeshShape> shape_;
};

/// Builds the dataset in memory.
mesh::HexMesh generateMesh(const GenerateOptions& options);

/// Streams the dataset into a .vtu file (atomic; bounded memory).
void generateVtu(const GenerateOptions& options, const std::filesystem::path& path,
                 const io::VtuWriteOptions& writeOptions = {});

/// Parses "N" (scales the flow's default resolution so that its first axis has N cells) or
/// "NX,NY,NZ" against `defaults`. Throws InputError (source "--resolution") on bad text.
std::array<int, 3> parseResolution(std::string_view text, const std::array<int, 3>& defaults);

/// Parses "float32" or "float64". Throws InputError (source "--precision") otherwise.
ScalarType parsePrecision(std::string_view text);

}  // namespace vrf::gen
