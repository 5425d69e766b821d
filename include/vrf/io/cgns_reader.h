#pragma once
/// \file Reading CGNS files (`.cgns`, aerospace CFD) through Debian's libcgns (CGNS 3.4 over
/// HDF5; legacy ADF files too). Only src/io/cgns_reader.cpp includes the library's headers.
///
/// What is read: every zone of the file's first base of cell dimension 3 (later bases are
/// skipped with a note).
///  - Unstructured zones: `HEXA_8` sections (CGNS orders a HEXA_8's nodes as VTK_HEXAHEDRON
///    does) and the HEXA_8 elements of `MIXED` sections. Other volume elements (TETRA_4, PENTA_6,
///    PYRA_5, HEXA_20, HEXA_27, NFACE_n, ...) are counted and the file is rejected with the count
///    of each type; surface and line sections (QUAD_4, TRI_3, BAR_2, NGON_n, ...) are skipped
///    with a note (boundary patches).
///  - Structured zones: the i x j x k vertices become (i-1)(j-1)(k-1) hexahedra, corner
///    (a, b, c) of cell (i, j, k) at vertex (i+a, j+b, k+c) in VTK_HEXAHEDRON order (a
///    left-handed zone gives inverted cells, which validation reports).
///  - FlowSolution_t at `Vertex` become point arrays, at `CellCenter` cell arrays (by element
///    number for unstructured zones: volume elements numbered 1..cells, as the SIDS ask); other
///    locations, rind planes and point-list solutions are skipped with a note. Component
///    triples are assembled into vectors by io/component_vectors.h (`VelocityX/Y/Z` ->
///    `Velocity`). Values are held as float32.
///  - Time steps: `BaseIterativeData` gives the step count and time values; at step s a zone
///    whose `ZoneIterativeData` holds `FlowSolutionPointers` (or ParaView's
///    `FlowSolutionVertexPointers` / `FlowSolutionCellPointers`) contributes the solutions named
///    in column s; a zone without pointers contributes all its solutions at every step.
///  - Several zones are merged into one mesh: unstructured zones have their own node lists and
///    structured zones repeat their shared faces, so nodes are merged by exact coordinates
///    (mesh/node_merge.h); every zone must then carry the same arrays.
///
/// Hostile input: the file type is checked (cgio_check_file) before opening, library failures
/// become one-line InputErrors naming the file and the node, and declared sizes are checked
/// against the 32-bit limits and the memory budget before anything is allocated.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// The time values of the first 3-D base's BaseIterativeData (empty when it has none).
std::vector<double> cgnsTimeValues(const std::filesystem::path& path);

/// Reads `path` at time step `timeStep` (0-based; a file without BaseIterativeData has step 0
/// only). `notes` (optional) receives one line per skipped section, solution or base.
mesh::HexMesh readCgns(const std::filesystem::path& path, std::size_t timeStep, const ReadLimits& limits,
                       std::vector<std::string>* notes = nullptr);

}  // namespace vrf::io
