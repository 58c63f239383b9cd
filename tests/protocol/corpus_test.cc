// The committed corpus (one datagram per message type, tests/protocol/corpus) still decodes to
// its type and re-encodes to the same bytes: a schema or codec change that breaks old
// datagrams fails here (regenerate with hapfem-wire-corpus only for a new protocol version).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "protocol/codec.h"

namespace hapfem::protocol {
namespace {

TEST(CorpusTest, EveryMessageTypeHasADatagramThatDecodes) {
  std::set<size_t> types;
  Encoder encoder;
  for (const auto& entry : std::filesystem::directory_iterator(HAPFEM_CORPUS_DIR)) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    const size_t type = std::stoul(entry.path().filename().string().substr(0, 2));
    Datagram d;
    const DecodeResult r = Decode(bytes, &d);
    ASSERT_TRUE(r.ok()) << entry.path() << ": " << r.reason();
    EXPECT_EQ(d.message.index() + 1, type) << entry.path();
    const std::span<const uint8_t> again = encoder.Encode(d);
    EXPECT_TRUE(std::equal(again.begin(), again.end(), bytes.begin(), bytes.end())) << entry.path();
    types.insert(type);
  }
  EXPECT_EQ(types.size(), std::variant_size_v<Message>);
}

}  // namespace
}  // namespace hapfem::protocol
