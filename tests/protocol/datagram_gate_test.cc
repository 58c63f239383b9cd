#include "protocol/datagram_gate.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

namespace hapfem::wire {
namespace {

std::vector<uint8_t> Bytes(const flatbuffers::FlatBufferBuilder& b) {
  return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}

// A Hello datagram: strings, vectors of structs and a struct field, so truncations cut into
// every kind of object.
std::vector<uint8_t> ValidHello(uint16_t version = kProtocolVersion,
                                Message type = Message::Hello) {
  flatbuffers::FlatBufferBuilder b;
  const std::vector<StreamRate> streams = {{Stream::ContactModels, 1000.0f}};
  const DeviceLimits limits(3.3f, 400.0f, 2.0f);
  const auto hello =
      CreateHello(b, Role::Haptic, b.CreateString("touch-1"), &limits,
                  b.CreateVectorOfStructs(streams), b.CreateVector(std::vector<uint8_t>(64)));
  const auto envelope = CreateEnvelope(b, version, 0, Channel::Control, 1, 123456789);
  b.FinishSizePrefixed(CreateDatagram(b, envelope, type, hello.Union()), kFileIdentifier);
  return Bytes(b);
}

GateError Open(const std::vector<uint8_t>& bytes) {
  GateError error = GateError::kNone;
  const Datagram* d = OpenDatagram(bytes, &error);
  EXPECT_EQ(d != nullptr, error == GateError::kNone);
  return error;
}

TEST(DatagramGateTest, ValidDatagramOpens) {
  const std::vector<uint8_t> bytes = ValidHello();
  GateError error = GateError::kTooLong;
  const Datagram* d = OpenDatagram(bytes, &error);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(error, GateError::kNone);
  EXPECT_EQ(d->message_as_Hello()->client_name()->str(), "touch-1");
}

TEST(DatagramGateTest, EveryTruncationIsRejected) {
  const std::vector<uint8_t> bytes = ValidHello();
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + n);
    EXPECT_EQ(Open(cut), n < 12 ? GateError::kTooShort : GateError::kSizeMismatch) << n;
    // Even with the size prefix rewritten to match, the verifier refuses what is left.
    if (n >= 12) {
      flatbuffers::WriteScalar<uint32_t>(cut.data(), static_cast<uint32_t>(n - 4));
      EXPECT_EQ(Open(cut), GateError::kMalformed) << n;
    }
  }
}

TEST(DatagramGateTest, TrailingBytesAreRejected) {
  std::vector<uint8_t> bytes = ValidHello();
  bytes.push_back(0);
  EXPECT_EQ(Open(bytes), GateError::kSizeMismatch);
}

TEST(DatagramGateTest, WrongIdentifierVersionAndUnknownMessageAreRejected) {
  std::vector<uint8_t> bytes = ValidHello();
  bytes[8] = 'X';
  EXPECT_EQ(Open(bytes), GateError::kNotHapfem);
  EXPECT_EQ(Open(ValidHello(2)), GateError::kVersion);
  // The generated verifier accepts an unknown union type; the gate does not.
  EXPECT_EQ(Open(ValidHello(kProtocolVersion, static_cast<Message>(200))),
            GateError::kUnknownMessage);
  EXPECT_EQ(Open(ValidHello(kProtocolVersion, Message::NONE)), GateError::kUnknownMessage);
}

TEST(DatagramGateTest, SealedAndOversizedDatagramsAreToldApart) {
  std::vector<uint8_t> sealed = {'H', 'F', 'S', 'L', 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  EXPECT_EQ(Open(sealed), GateError::kSealed);
  std::vector<uint8_t> big(kMaxDatagramBytes + 1, 0);
  flatbuffers::WriteScalar<uint32_t>(big.data(), static_cast<uint32_t>(big.size() - 4));
  EXPECT_EQ(Open(big), GateError::kTooLong);
  // A plain datagram's first 4 bytes are its size (< 1200): bytes 2 and 3 are zero, so no plain
  // datagram can begin with the sealed marker.
  const std::vector<uint8_t> plain = ValidHello();
  EXPECT_EQ(plain[2], 0);
  EXPECT_EQ(plain[3], 0);
}

TEST(DatagramGateTest, RandomBytesNeverOpen) {
  // Random contents behind a correct size prefix and identifier, so they reach the verifier.
  std::mt19937 rng(20261214);
  std::uniform_int_distribution<int> byte(0, 255), length(12, static_cast<int>(kMaxDatagramBytes));
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<uint8_t> bytes(length(rng));
    for (uint8_t& v : bytes) v = static_cast<uint8_t>(byte(rng));
    flatbuffers::WriteScalar<uint32_t>(bytes.data(), static_cast<uint32_t>(bytes.size() - 4));
    std::memcpy(bytes.data() + 8, kFileIdentifier, 4);
    ASSERT_NE(Open(bytes), GateError::kNone) << "trial " << trial;
  }
}

TEST(DatagramGateTest, ErrorNamesAreStable) {
  EXPECT_STREQ(GateErrorName(GateError::kSizeMismatch), "size_mismatch");
  EXPECT_STREQ(GateErrorName(GateError::kUnknownMessage), "unknown_message");
}

}  // namespace
}  // namespace hapfem::wire
