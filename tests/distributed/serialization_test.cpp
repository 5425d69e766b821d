// The message serializer: values, spans and strings come back as written, in order; every read
// past the end, an implausible count and unread trailing bytes are InternalErrors naming the message.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/distributed/serialization.h"

namespace {

using vrf::InternalError;
using vrf::distributed::BinaryReader;
using vrf::distributed::BinaryWriter;

TEST(Serialization, ValuesSpansAndStringsRoundTripInOrder) {
  BinaryWriter w;
  w.put<std::uint8_t>(7);
  w.put<double>(-2.5);
  const std::vector<float> xyz{1.0f, -0.0f, std::numeric_limits<float>::infinity()};
  w.putSpan(std::span<const float>(xyz));
  w.putString("velocity");
  w.putString("");
  w.put<std::int64_t>(-(std::int64_t{1} << 40));
  // 1 + 8 + 3 * 4 + (8 + 8) + 8 + 8 bytes.
  EXPECT_EQ(w.size(), 53u);
  const std::vector<std::byte> bytes = w.take();
  ASSERT_EQ(bytes.size(), 53u);
  EXPECT_EQ(w.size(), 0u);

  BinaryReader r(bytes, "test message");
  EXPECT_EQ(r.get<std::uint8_t>(), 7);
  EXPECT_EQ(r.get<double>(), -2.5);
  std::vector<float> back(3);
  r.getSpan(std::span<float>(back));
  EXPECT_EQ(back[0], 1.0f);
  EXPECT_TRUE(std::signbit(back[1]));
  EXPECT_EQ(back[2], std::numeric_limits<float>::infinity());
  EXPECT_EQ(r.getString(), "velocity");
  EXPECT_EQ(r.getString(), "");
  EXPECT_EQ(r.get<std::int64_t>(), -(std::int64_t{1} << 40));
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_NO_THROW(r.expectEnd());
}

TEST(Serialization, AReadPastTheEndIsAnInternalErrorNamingTheMessage) {
  BinaryWriter w;
  w.put<std::uint16_t>(1);
  const std::vector<std::byte> bytes = w.take();
  BinaryReader r(bytes, "layout message of rank 3");
  try {
    (void)r.get<std::uint32_t>();
    FAIL() << "expected InternalError";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("layout message of rank 3: truncated"), std::string::npos) << e.what();
  }
  // The failed read consumed nothing.
  EXPECT_EQ(r.remaining(), 2u);
  EXPECT_EQ(r.get<std::uint16_t>(), 1);
}

TEST(Serialization, ACountThatCannotFitTheBytesLeftIsRejectedBeforeAnyAllocation) {
  BinaryWriter w;
  w.put<std::uint64_t>(3);  // three 4-byte elements ...
  w.put<std::uint32_t>(1);
  w.put<std::uint32_t>(2);  // ... but only two follow
  const std::vector<std::byte> bytes = w.take();
  BinaryReader r(bytes, "m");
  EXPECT_THROW((void)r.getCount(4), InternalError);

  BinaryWriter huge;
  huge.put<std::uint64_t>(std::numeric_limits<std::uint64_t>::max());  // a string "length"
  const std::vector<std::byte> hugeBytes = huge.take();
  BinaryReader s(hugeBytes, "m");
  EXPECT_THROW((void)s.getString(), InternalError);

  BinaryWriter exact;
  exact.put<std::uint64_t>(2);
  exact.put<std::uint32_t>(1);
  exact.put<std::uint32_t>(2);
  const std::vector<std::byte> exactBytes = exact.take();
  BinaryReader t(exactBytes, "m");
  EXPECT_EQ(t.getCount(4), 2u);
}

TEST(Serialization, UnreadTrailingBytesAreReported) {
  BinaryWriter w;
  w.put<std::uint32_t>(5);
  w.put<std::uint8_t>(9);
  const std::vector<std::byte> bytes = w.take();
  BinaryReader r(bytes, "cell message");
  EXPECT_EQ(r.get<std::uint32_t>(), 5u);
  try {
    r.expectEnd();
    FAIL() << "expected InternalError";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("cell message: 1 trailing bytes"), std::string::npos) << e.what();
  }
}

}  // namespace
