// The sealed mode's pieces (protocol/sealing.h): key files, handshake and session boxes, the
// key exchange, the replay window.
#include "protocol/sealing.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <set>
#include <vector>

#include "temp_file.h"

namespace hapfem::protocol {
namespace {

Key TestKey(uint8_t fill) {
  Key k;
  k.fill(fill);
  return k;
}

// A key file holding `text`, with permissions `mode`, in a folder of its own.
struct TempFile {
  hapfem::testing::TempDir dir;
  std::filesystem::path path;
  TempFile(const std::string& text, mode_t mode) : path(dir.Write("key", text)) {
    chmod(path.c_str(), mode);
  }
};

TEST(SealingTest, KeyFilesMustBeOwnerOnlyAndHold64HexDigits) {
  const std::string hex(64, 'a');
  std::string error;
  const TempFile good(hex + "\n", 0600);
  const std::optional<Key> key = ReadKeyFile(good.path, &error);
  ASSERT_TRUE(key) << error;
  EXPECT_EQ((*key)[0], 0xaa);
  const TempFile open_to_group(hex, 0640);
  EXPECT_FALSE(ReadKeyFile(open_to_group.path, &error));
  EXPECT_EQ(error, open_to_group.path.string() +
                       ": the key file may be read by others than its owner (chmod 600 it)");
  const TempFile short_key(hex.substr(0, 63), 0600);
  EXPECT_FALSE(ReadKeyFile(short_key.path, &error));
  EXPECT_NE(error.find("64 hexadecimal digits"), std::string::npos) << error;
  const TempFile not_hex(std::string(63, 'a') + "g", 0600);
  EXPECT_FALSE(ReadKeyFile(not_hex.path, &error));
  EXPECT_FALSE(ReadKeyFile("/nonexistent/key", &error));
  EXPECT_EQ(error, "/nonexistent/key: cannot open key file");
}

TEST(SealingTest, AHandshakeOpensOnlyWithTheSameKeyAndUntouched) {
  const HandshakeSealer sealer(TestKey(1)), stranger(TestKey(2));
  const std::vector<uint8_t> plain = {1, 2, 3, 4, 5, 6, 7, 8};
  std::array<uint8_t, 256> box{};
  alignas(8) std::array<uint8_t, 256> out{};
  const std::span<const uint8_t> sealed = sealer.Seal(plain, box);
  ASSERT_EQ(sealed.size(), plain.size() + kHandshakeOverhead);
  const std::span<const uint8_t> opened = sealer.Open(sealed, out);
  EXPECT_TRUE(std::equal(opened.begin(), opened.end(), plain.begin(), plain.end()));
  EXPECT_TRUE(stranger.Open(sealed, out).empty());
  // Any byte changed, header included, and it does not open.
  for (size_t i = 0; i < sealed.size(); ++i) {
    std::vector<uint8_t> changed(sealed.begin(), sealed.end());
    changed[i] ^= 0x40;
    EXPECT_TRUE(sealer.Open(changed, out).empty()) << "byte " << i;
  }
  // Two seals of the same bytes differ (a random nonce each).
  std::array<uint8_t, 256> box2{};
  const std::span<const uint8_t> again = sealer.Seal(plain, box2);
  EXPECT_FALSE(std::equal(sealed.begin(), sealed.end(), again.begin(), again.end()));
}

TEST(SealingTest, BothSidesDeriveTheSameKeysAndEverySessionItsOwn) {
  const Key psk = TestKey(7);
  std::set<Key> seen;
  for (int session = 0; session < 4; ++session) {
    const KeyPair client = KeyPair::Generate(), server = KeyPair::Generate();
    SessionKeys c, s;
    ASSERT_TRUE(ClientSessionKeys(client, server.public_key, psk, &c));
    ASSERT_TRUE(ServerSessionKeys(server, client.public_key, psk, &s));
    EXPECT_EQ(c.send, s.receive);
    EXPECT_EQ(c.receive, s.send);
    EXPECT_NE(c.send, c.receive);
    EXPECT_TRUE(seen.insert(c.send).second);
    EXPECT_TRUE(seen.insert(c.receive).second);
    // Another pre-shared key, other keys: an exchange alone does not make a session.
    SessionKeys other;
    ASSERT_TRUE(ClientSessionKeys(client, server.public_key, TestKey(8), &other));
    EXPECT_NE(other.send, c.send);
  }
}

TEST(SealingTest, SessionDatagramsOpenOnceInAnyOrderWithinTheWindow) {
  const Key psk = TestKey(3);
  const KeyPair client = KeyPair::Generate(), server = KeyPair::Generate();
  SessionKeys c, s;
  ASSERT_TRUE(ClientSessionKeys(client, server.public_key, psk, &c));
  ASSERT_TRUE(ServerSessionKeys(server, client.public_key, psk, &s));
  SessionSealer sender(42, c), receiver(42, s), other_session(43, s);
  std::vector<std::vector<uint8_t>> sent;
  for (int i = 0; i < 3000; ++i) {
    std::array<uint8_t, 64> box{};
    const std::vector<uint8_t> plain(10, static_cast<uint8_t>(i));
    const std::span<const uint8_t> sealed = sender.Seal(plain, box);
    ASSERT_EQ(sealed.size(), plain.size() + kSessionOverhead);
    sent.emplace_back(sealed.begin(), sealed.end());
  }
  EXPECT_EQ(sender.sent(), 3000u);
  alignas(8) std::array<uint8_t, 64> out{};
  std::span<const uint8_t> plain;
  // Out of order within the window: each opens once.
  EXPECT_EQ(receiver.Open(sent[2999], out, &plain), SessionSealer::Opened::kOk);
  EXPECT_EQ(plain[0], static_cast<uint8_t>(2999));
  EXPECT_EQ(receiver.Open(sent[2999], out, &plain), SessionSealer::Opened::kReplayed);
  EXPECT_EQ(receiver.Open(sent[1000], out, &plain), SessionSealer::Opened::kOk);  // 1999 behind
  EXPECT_EQ(receiver.Open(sent[1000], out, &plain), SessionSealer::Opened::kReplayed);
  // Older than the window: refused, as it cannot be told from a replay.
  EXPECT_EQ(receiver.Open(sent[0], out, &plain), SessionSealer::Opened::kReplayed);
  // Forged: a changed byte; another session's id.
  std::vector<uint8_t> changed = sent[2000];
  changed.back() ^= 1;
  EXPECT_EQ(receiver.Open(changed, out, &plain), SessionSealer::Opened::kForged);
  EXPECT_EQ(receiver.Open(sent[2000], out, &plain), SessionSealer::Opened::kOk);  // not marked
  EXPECT_EQ(other_session.Open(sent[2001], out, &plain), SessionSealer::Opened::kNotSession);
}

TEST(SealingTest, TheReplayWindowForgetsOnlyWhatFallsOutOfIt) {
  ReplayWindow w;
  EXPECT_FALSE(w.Fresh(0));
  for (uint64_t c = 1; c <= 5000; c += 2) {
    ASSERT_TRUE(w.Fresh(c));
    w.Mark(c);
  }
  EXPECT_FALSE(w.Fresh(4999));
  EXPECT_TRUE(w.Fresh(4998));                      // never seen, within the window
  EXPECT_FALSE(w.Fresh(4999 - kReplayWindow));     // the newest is 4999: too old
  EXPECT_TRUE(w.Fresh(4999 - kReplayWindow + 1));  // the oldest it remembers, never seen
  w.Mark(5000 + 10 * kReplayWindow);               // a jump: everything before is too old
  EXPECT_FALSE(w.Fresh(5000));
  EXPECT_TRUE(w.Fresh(5000 + 10 * kReplayWindow - 1));
}

}  // namespace
}  // namespace hapfem::protocol
