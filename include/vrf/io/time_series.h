#pragma once
/// \file ParaView's time-series collections as inputs: a `.pvd` (VTK XML `Collection` of
/// `<DataSet timestep= file=>`) and a `.series` file (`.vtk.series`, `.vtu.series`,
/// `.vtm.series`: JSON `{"files": [{"name": ..., "time": ...}]}`), the forms foamToVTK and many
/// solvers write. Each entry names one mesh file of one time; the entries come back sorted by
/// time (entries of equal time keep their order in the file).

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/io/read_limits.h"

namespace vrf::io {

struct TimeSeriesEntry {
  std::filesystem::path file;  ///< Resolved against the collection's folder (listed_file.h).
  std::string name;            ///< The name as the collection wrote it (for messages).
  double time = 0.0;
  std::string place;           ///< Where the collection lists it: "DataSet 3", "files[2]".
};

/// True for a ".pvd" or a "*.series" path (any case).
bool isTimeSeriesPath(const std::filesystem::path& path);

/// The entries of collection text `bytes` (the format chosen by `path`'s extension), sorted by
/// time. Only the collection is parsed; no entry file is opened. InputError "<path>: <place>:
/// <what>" for malformed XML or JSON, a missing or non-finite time, an empty or missing name, a
/// name that is absolute or climbs out of the collection's folder (unless `allowOutsideFiles`,
/// the `--allow-outside-pieces` policy of .pvtu pieces), a .pvd timestep split into parts
/// (`part=`), and a collection without entries.
std::vector<TimeSeriesEntry> parseTimeSeries(std::string_view bytes, const std::filesystem::path& path,
                                             bool allowOutsideFiles = defaultReadLimits().allowOutsidePieces);

/// Reads the collection at `path` (a regular file) and parses it, then checks that every entry is
/// an existing regular file ("x.pvd: DataSet 3: file 'a/b.vtu': not found"), so that a sequence
/// does not stop half way; an entry that is itself a collection is refused.
std::vector<TimeSeriesEntry> readTimeSeries(const std::filesystem::path& path,
                                            const ReadLimits& limits = defaultReadLimits());

}  // namespace vrf::io
