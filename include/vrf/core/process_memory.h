#pragma once
/// \file The process's peak resident memory, for the bytes-per-cell figures of the benchmarks
/// and the per-rank memory of distributed runs.

#include <cstdint>

namespace vrf {

/// Peak resident set size of this process in bytes (Linux VmHWM); 0 where unknown.
std::uint64_t peakResidentBytes();

}  // namespace vrf
