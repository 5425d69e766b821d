#include "vrf/distributed/serialization.h"

#include "vrf/core/error.h"

namespace vrf::distributed {

void BinaryWriter::putString(const std::string& text) {
  put<std::uint64_t>(text.size());
  append(std::as_bytes(std::span<const char>(text.data(), text.size())));
}

std::size_t BinaryReader::getCount(std::size_t elementBytes) {
  const auto count = get<std::uint64_t>();
  if (elementBytes > 0 && count > remaining() / elementBytes)
    throw InternalError(what_ + ": count " + std::to_string(count) + " of " + std::to_string(elementBytes) +
                        "-byte elements exceeds the " + std::to_string(remaining()) + " bytes left");
  return static_cast<std::size_t>(count);
}

std::string BinaryReader::getString() {
  const std::size_t length = getCount(1);
  const std::span<const std::byte> bytes = take(length);
  return std::string(reinterpret_cast<const char*>(bytes.data()), length);
}

void BinaryReader::expectEnd() const {
  if (offset_ != bytes_.size())
    throw InternalError(what_ + ": " + std::to_string(bytes_.size() - offset_) + " trailing bytes");
}

std::span<const std::byte> BinaryReader::take(std::size_t count) {
  if (count > bytes_.size() - offset_)
    throw InternalError(what_ + ": truncated (" + std::to_string(count) + " bytes wanted at offset " +
                        std::to_string(offset_) + ", " + std::to_string(bytes_.size() - offset_) + " left)");
  const std::span<const std::byte> bytes = bytes_.subspan(offset_, count);
  offset_ += count;
  return bytes;
}

}  // namespace vrf::distributed
