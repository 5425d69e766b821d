#pragma once
/// \file The process's resident memory, for the bytes-per-cell figures of the benchmarks and the
/// per-rank memory of distributed runs.

#include <cstdint>

namespace vrf {

/// Peak resident set size of this process in bytes (Linux VmHWM); 0 where unknown.
std::uint64_t peakResidentBytes();

/// Resident set size of this process now in bytes (Linux VmRSS); 0 where unknown.
std::uint64_t residentBytes();

/// Hands freed heap pages back to the system and restarts the peak of peakResidentBytes() at the
/// current resident size (Linux: /proc/self/clear_refs, value 5), so that a benchmark can report
/// the peak of one phase rather than of everything before it. Returns false where the kernel
/// does not allow it (the peak then still counts from the process's start).
bool restartPeakResident();

}  // namespace vrf
