#pragma once
/// \file The prepared-data cache at the render's level: `vrf prepare` computes what a render of
/// its input would compute before the first sample (the mesh, the face-neighbour table, the
/// velocity and its nodal gradient, the transfer function's array) and writes it in one file
/// (io/prepared_cache.h); a render whose input is such a file takes them from it instead, so
/// that its image is bitwise the one of rendering the source, for every model.
///
/// The cache is made for the scene keys that choose data: input.velocity_array,
/// input.gradient_array and transfer_function.array (given to `vrf prepare` with --set). A
/// render that asks for other data than the cache holds is refused with the key to prepare with.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vrf/io/prepared_cache.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/render/prepared_field.h"
#include "vrf/render/scene.h"

namespace vrf::render {

/// What `vrf prepare` did.
struct PrepareReport {
  std::size_t nodes = 0, cells = 0;
  std::uint64_t bytes = 0;  ///< Size of the cache file.
  double load = 0.0, gradient = 0.0, topology = 0.0, write = 0.0, total = 0.0;  ///< Seconds.
  std::vector<std::string> warnings;  ///< Validation warnings and reader notes (printed as they come unless quiet).
};

/// Reads the scene's input file (resolved against `sceneDirectory`), prepares it and writes the
/// cache to `output` atomically (never over an input). Progress per phase on a terminal unless
/// `quiet`. InputError for a generator or time-series input, a cache as input, a file storing
/// several time steps, or what loading and preparing the source would refuse.
PrepareReport prepareCache(const SceneDesc& scene, const std::filesystem::path& sceneDirectory,
                           const std::filesystem::path& output, mesh::ValidationPolicy validation, bool quiet);

/// When the scene's input file is a cache: refuses it if stale (io::checkPreparedCacheFresh), if
/// the job is distributed (`ranks` > 1) or has timesteps, or if the scene asks for data the cache
/// does not hold; then names the cached velocity and gradient in the scene (input.velocity_array,
/// input.gradient_array), so that preparing the field takes them as they are. Returns whether
/// the input is a cache.
bool adaptSceneToPreparedCache(SceneDesc& scene, const std::filesystem::path& sceneDirectory, int ranks);

/// The header's derived values as prepareField takes them (the gradient aside, which is an
/// array): the bounds and default step, and the scales when the cache holds the gradient. A
/// value the header lacks stays unset, so prepareField computes it.
StoredFieldPreparation storedFieldPreparation(const io::PreparedCacheHeader& header);

}  // namespace vrf::render
