#pragma once
// Where a render job's data comes from and where its images go: the one place where a job in one
// process and a job as one rank of a distributed render differ. runRenderJob drives either
// through this interface: load the input (or a timestep), hand the mesh and the field context to
// the pipeline, restrict the samples to this rank's region, composite the rank images, and turn
// the per-rank report into the global one.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vrf/image/image.h"
#include "vrf/mesh/hex_mesh.h"
#include "vrf/mesh/spatial_order.h"
#include "vrf/parallel/communicator.h"
#include "vrf/render/camera.h"
#include "vrf/render/render_job.h"
#include "vrf/render/scene.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  /// Loads the input (timestep < 0) or the file of timestep `timestep`, at the file's stored
  /// time step `storedStep` (EnSight, Exodus II, CGNS; 0 for other formats). Returns whether the
  /// geometry changed (a timestep that shares the mesh replaces only its point data).
  virtual bool load(int timestep, std::size_t storedStep) = 0;

  /// What load() produced: this process's mesh and the name of its input.
  const mesh::HexMesh& mesh() const { return mesh_; }
  const std::string& source() const { return source_; }
  /// The face-neighbour table that came with the mesh (a prepared cache); empty otherwise.
  /// Handed over once: the caller builds the traversal from it.
  struct StoredFaceTable {
    std::vector<mesh::CellId> neighbourCells;
    std::vector<std::uint8_t> neighbourFaces;
  };
  StoredFaceTable takeStoredFaceTable() { return std::exchange(storedFaceTable_, {}); }
  /// What a prepared cache holds of preparing the field (its gradient for the flake models, the
  /// bounds, default step and scales), for prepareField to take; empty otherwise. Handed over once.
  StoredFieldPreparation takeStoredPreparation() { return std::exchange(storedPreparation_, {}); }
  /// How mesh() was renumbered from its input (mesh.reorder spatial, one process): the maps
  /// back to the file's cell and node numbers; null when mesh() is in the input's order.
  const mesh::SpatialOrder* spatialOrder() const { return order_ ? &*order_ : nullptr; }
  /// Cells of the whole mesh (over all ranks).
  virtual std::size_t globalCells() const = 0;
  /// For prepareField: null in one process.
  virtual const DistributedFieldContext* fieldContext() const = 0;
  /// The samples this process takes: all of them (nullopt), or its block's.
  virtual std::optional<SampleRegion> sampleRegion() const = 0;
  /// Adjusts the renderer's parameters to what composite() expects of the rank images.
  virtual void adaptParameters(RenderParameters& parameters) const = 0;
  /// Combines the images of all processes; afterwards `img` is the frame on the writer. Returns
  /// the seconds it took (0 when there is nothing to combine).
  virtual double composite(image::Image& img, const CameraDesc& cameraDesc, const Camera& camera) = 0;

  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  /// Whether the job spans ranks (the summary names them and the composite time).
  virtual bool distributed() const = 0;
  /// Bytes this process sent while loading and while compositing, all frames so far.
  virtual std::uint64_t loadBytesSent() const = 0;
  virtual std::uint64_t compositeBytesSent() const = 0;
  /// The steps of this process's distributed loads (all zero in one process).
  virtual distributed::LoadSteps loadSteps() const { return {}; }
  /// Collective in a distributed job: phase times become the slowest rank's, counts and per-rank
  /// slots are summed, so that every rank holds the global report.
  virtual void makeReportGlobal(RenderReport& report) = 0;

 protected:
  mesh::HexMesh mesh_;
  std::string source_;
  StoredFaceTable storedFaceTable_;
  StoredFieldPreparation storedPreparation_;
  std::optional<mesh::SpatialOrder> order_;
};

/// The frame source for one process (`communicator` null) or for this rank of `communicator`.
std::unique_ptr<FrameSource> makeFrameSource(const SceneDesc& scene, const RenderJobOptions& options,
                                             parallel::Communicator* communicator);

}  // namespace vrf::render
