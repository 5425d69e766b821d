#pragma once
/// \file What a reader may spend on one input: a memory budget checked against the sizes a
/// file's header declares before anything is allocated or inflated, and whether a `.pvtu` may
/// name pieces outside its own folder. The command line sets the process-wide defaults
/// (`--max-memory`, `--allow-outside-pieces`); every read that is not given limits uses them.

#include <cstdint>
#include <string>
#include <string_view>

namespace vrf::io {

struct ReadLimits {
  /// Bytes a read may hold in memory at its peak (the mesh plus the decoding buffers).
  std::uint64_t memoryBudgetBytes = 0;
  /// Follow `.pvtu` piece paths that are absolute or climb out of the `.pvtu`'s folder.
  bool allowOutsidePieces = false;
};

/// Half of the physical memory, or half of the address-space limit (RLIMIT_AS) when that is
/// lower: a file that would need more fails early with the estimate instead of swapping or
/// dying in the allocator.
std::uint64_t defaultMemoryBudgetBytes();

/// The process-wide limits (initially defaultMemoryBudgetBytes() and no outside pieces).
ReadLimits defaultReadLimits();
void setDefaultReadLimits(const ReadLimits& limits);

/// Parses a byte size: an integer with an optional K, M, G or T suffix (powers of 1024, an
/// optional trailing "B" or "iB"), e.g. "512M", "4GiB", "1000000". InputError naming `source`
/// (the option) for anything else, for zero, or past 2^63.
std::uint64_t parseByteSize(std::string_view text, std::string_view source);

/// "1.50 GiB", "12.0 MiB", "512 B": a size for messages.
std::string describeBytes(std::uint64_t bytes);

/// Accumulates the estimated peak memory of one read and fails as soon as it passes the budget.
class MemoryEstimate {
 public:
  MemoryEstimate(std::uint64_t budgetBytes, std::string source) : budget_(budgetBytes), source_(std::move(source)) {}
  /// Adds `bytes` (saturating) for `what`; InputError "<source>: <place>: <what> needs an
  /// estimated N in memory, more than the memory budget of M (--max-memory)" past the budget.
  void add(std::uint64_t bytes, std::string_view place, std::string_view what);
  /// Checks that `transientBytes` more (a decoding buffer freed again soon) fit on top of what is
  /// held, without keeping them; the same InputError as add() when they do not.
  void require(std::uint64_t transientBytes, std::string_view place, std::string_view what) const;
  std::uint64_t bytes() const { return bytes_; }
  std::uint64_t budget() const { return budget_; }

 private:
  std::uint64_t budget_;
  std::string source_;
  std::uint64_t bytes_ = 0;
};

/// bytes = a * b * c, saturating at UINT64_MAX (for estimates from untrusted counts).
std::uint64_t saturatingProduct(std::uint64_t a, std::uint64_t b, std::uint64_t c = 1);

}  // namespace vrf::io
