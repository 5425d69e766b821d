#pragma once
/// \file Reading Exodus II files (`.exo`, `.e`, `.ex2`: what MOOSE, Cubit and Sierra write)
/// through Debian's libexodusii (over NetCDF). Only src/io/exodus_reader.cpp includes the
/// library's header.
///
/// What is read: the node coordinates (a 2-D file is refused: vrf renders volumes), every element
/// block whose type is HEX8 (`HEX8`, `HEX`, `HEXAHEDRON` with 8 nodes; Exodus orders a HEX8's
/// nodes as VTK_HEXAHEDRON does), in block order. Blocks of 3-D elements of other types (TETRA,
/// WEDGE, PYRAMID, HEX20, ...) are counted and the file is rejected with the count of each type;
/// blocks of surface and line elements (QUAD, SHELL, TRI, BAR, BEAM, ...) are skipped with a note.
/// At the chosen time step: every nodal variable (point data) and every element variable defined
/// on all the HEX8 blocks (cell data; one missing on some block is dropped with a note), with
/// component triples assembled into vectors by io/component_vectors.h (`vel_x, vel_y, vel_z` ->
/// `vel`, `VelocityX...` -> `Velocity`). Values are held as float32 (source type Float64 or
/// Float32 as stored).
///
/// Hostile input: the library's own messages are silenced (ex_opts(0)); its failures become one
/// line `<file>: <place>: <what>` (InputError); the declared node, element and variable sizes are
/// checked against the 32-bit limits and the memory budget before anything is allocated.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "vrf/io/read_limits.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf::io {

/// The time values the file stores, in step order (empty for a file without time steps).
std::vector<double> exodusTimeValues(const std::filesystem::path& path);

/// Reads `path` at time step `timeStep` (0-based; a file without time steps has only step 0,
/// without variables). `notes` (optional) receives one line per skipped block or variable.
mesh::HexMesh readExodus(const std::filesystem::path& path, std::size_t timeStep, const ReadLimits& limits,
                         std::vector<std::string>* notes = nullptr);

}  // namespace vrf::io
