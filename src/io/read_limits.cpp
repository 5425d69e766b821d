#include "vrf/io/read_limits.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <limits>
#include <mutex>

#include "vrf/core/error.h"

namespace vrf::io {
namespace {

constexpr std::uint64_t kUnknownMemory = std::uint64_t{8} << 30;  // assumed when sysconf cannot tell

std::mutex& limitsMutex() {
  static std::mutex mutex;
  return mutex;
}

ReadLimits& processLimits() {
  static ReadLimits limits{defaultMemoryBudgetBytes(), false};
  return limits;
}

}  // namespace

std::uint64_t defaultMemoryBudgetBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long pageSize = ::sysconf(_SC_PAGE_SIZE);
  std::uint64_t physical = pages > 0 && pageSize > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(pageSize)
                                                     : kUnknownMemory;
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
    physical = std::min<std::uint64_t>(physical, limit.rlim_cur);
  return std::max<std::uint64_t>(physical / 2, 1);
}

ReadLimits defaultReadLimits() {
  std::lock_guard lock(limitsMutex());
  return processLimits();
}

void setDefaultReadLimits(const ReadLimits& limits) {
  std::lock_guard lock(limitsMutex());
  processLimits() = limits;
}

std::uint64_t parseByteSize(std::string_view text, std::string_view source) {
  const std::string given(text);
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end == text.data())
    throwInputError(source, given, "expected a byte size such as 512M, 4G or 1000000");
  std::string suffix(end, text.data() + text.size());
  std::transform(suffix.begin(), suffix.end(), suffix.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (suffix.ends_with("IB")) suffix.resize(suffix.size() - 2);
  else if (suffix.size() > 1 && suffix.ends_with("B")) suffix.resize(suffix.size() - 1);
  else if (suffix == "B") suffix.clear();
  int shift = 0;
  if (suffix == "K") shift = 10;
  else if (suffix == "M") shift = 20;
  else if (suffix == "G") shift = 30;
  else if (suffix == "T") shift = 40;
  else if (!suffix.empty())
    throwInputError(source, given, "unknown size suffix (use K, M, G or T)");
  if (value == 0) throwInputError(source, given, "must be positive");
  if (value > (std::uint64_t{1} << (63 - shift))) throwInputError(source, given, "is too large");
  return value << shift;
}

std::string describeBytes(std::uint64_t bytes) {
  static constexpr const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 6) {
    value /= 1024.0;
    ++unit;
  }
  char text[48];
  if (unit == 0) std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
  else std::snprintf(text, sizeof text, value < 10.0 ? "%.2f %s" : "%.1f %s", value, units[unit]);
  return text;
}

std::uint64_t saturatingProduct(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  constexpr std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  if (b != 0 && a > max / b) return max;
  const std::uint64_t ab = a * b;
  if (c != 0 && ab > max / c) return max;
  return ab * c;
}

namespace {

std::uint64_t saturatingSum(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

}  // namespace

void MemoryEstimate::add(std::uint64_t bytes, std::string_view place, std::string_view what) {
  require(bytes, place, what);
  bytes_ = saturatingSum(bytes_, bytes);
}

void MemoryEstimate::require(std::uint64_t transientBytes, std::string_view place, std::string_view what) const {
  const std::uint64_t peak = saturatingSum(bytes_, transientBytes);
  if (peak > budget_)
    throwInputError(source_, place,
                    std::string(what) + " brings the read to an estimated " + describeBytes(peak) +
                        " in memory, more than the memory budget of " + describeBytes(budget_) +
                        " (raise it with --max-memory)");
}

}  // namespace vrf::io
