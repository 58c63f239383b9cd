// hapfem-poke PORT: the scripted poke of poke_client.h against a daemon on 127.0.0.1:PORT
// (scripts/record-poke.sh records it into tests/data).
#include <cstdio>
#include <cstdlib>

#include "poke_client.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hapfem-poke PORT\n");
    return 2;
  }
  const int64_t models =
      hapfem::server::testing::Poke(static_cast<uint16_t>(std::atoi(argv[1])), {});
  std::printf("hapfem-poke: %lld contact models received\n", static_cast<long long>(models));
  return models > 0 ? 0 : 1;
}
