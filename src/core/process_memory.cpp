#include "vrf/core/process_memory.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vrf {

std::uint64_t peakResidentBytes() {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) return 0;
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof line, status) != nullptr)
    if (std::strncmp(line, "VmHWM:", 6) == 0) kb = std::strtol(line + 6, nullptr, 10);
  std::fclose(status);
  return kb > 0 ? static_cast<std::uint64_t>(kb) * 1024u : 0u;
}

}  // namespace vrf
