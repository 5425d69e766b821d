#pragma once
// The size a netCDF classic file (CDF-1, CDF-2 64-bit offset, CDF-5: what Exodus II files are)
// must have, from its header. The netCDF library reads past the end of a truncated classic file
// as zeros without an error (it supports files still being written), so the Exodus reader
// compares this against the file's size before trusting any value.

#include <cstdint>
#include <optional>
#include <string_view>

namespace vrf::io {

struct NetcdfClassicExtent {
  /// Bytes the header says the file holds at least: the end of the last variable's data
  /// (unpadded), with the record variables counted for every record.
  std::uint64_t dataEnd = 0;
  /// Whether the header ended inside `head` (else it is longer than the bytes given).
  bool headerComplete = false;
};

/// nullopt when `head` does not start with a classic magic ("CDF" 1, 2 or 5; e.g. a netCDF-4
/// file, which is HDF5 and checks its own length). A header that is malformed or ends early
/// gives headerComplete false.
std::optional<NetcdfClassicExtent> netcdfClassicExtent(std::string_view head);

}  // namespace vrf::io
