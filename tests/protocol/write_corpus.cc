// hapfem-wire-corpus DIR: writes one valid datagram per message type into DIR as
// NN_<Message>.hapf (NN = the union type), the corpus the decoder tests and fuzzers start from.
//   build/release/tests/protocol/hapfem-wire-corpus tests/protocol/corpus

#include <cstdio>
#include <fstream>
#include <string>
#include <variant>

#include "protocol/codec.h"
#include "random_messages.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hapfem-wire-corpus DIR\n");
    return 2;
  }
  using namespace hapfem;
  protocol::RandomMessages random(1);
  protocol::Encoder encoder;
  for (size_t type = 0; type < std::variant_size_v<protocol::Message>; ++type) {
    const auto bytes = encoder.Encode(random.Make(type));
    char name[64];
    std::snprintf(name, sizeof name, "/%02zu_%s.hapf", type + 1,
                  wire::EnumNamesMessage()[type + 1]);
    std::ofstream(argv[1] + std::string(name), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
  }
  return 0;
}
