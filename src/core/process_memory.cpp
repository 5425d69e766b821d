#include "vrf/core/process_memory.h"

#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vrf {
namespace {

/// The value of a "Key:   N kB" line of /proc/self/status, in bytes; 0 where absent.
std::uint64_t statusBytes(const char* key) {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) return 0;
  const std::size_t keyLength = std::strlen(key);
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof line, status) != nullptr)
    if (std::strncmp(line, key, keyLength) == 0) kb = std::strtol(line + keyLength, nullptr, 10);
  std::fclose(status);
  return kb > 0 ? static_cast<std::uint64_t>(kb) * 1024u : 0u;
}

}  // namespace

std::uint64_t peakResidentBytes() { return statusBytes("VmHWM:"); }

std::uint64_t residentBytes() { return statusBytes("VmRSS:"); }

bool restartPeakResident() {
  // Without the trim, pages glibc keeps for reuse would count as the next phase's.
  malloc_trim(0);
  std::FILE* refs = std::fopen("/proc/self/clear_refs", "w");
  if (refs == nullptr) return false;
  const bool written = std::fputs("5", refs) >= 0;
  return (std::fclose(refs) == 0) && written;
}

}  // namespace vrf
