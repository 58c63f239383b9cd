// hapfem-poke PORT: the scripted poke of poke_client.h against a daemon on 127.0.0.1:PORT
// (scripts/record-poke.sh records it into tests/data), with the pose -> force latency of every
// pose: from sending it to receiving the contact model computed at it.
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "poke_client.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hapfem-poke PORT\n");
    return 2;
  }
  hapfem::server::testing::PokeResult r =
      hapfem::server::testing::Poke(static_cast<uint16_t>(std::atoi(argv[1])), {});
  std::printf("hapfem-poke: %lld contact models received\n", static_cast<long long>(r.models));
  std::vector<int64_t>& l = r.latencies_ns;
  if (!l.empty()) {
    std::sort(l.begin(), l.end());
    const auto at = [&](double q) {
      return l[std::min(l.size() - 1, static_cast<size_t>(q * l.size()))] / 1e3;
    };
    std::printf(
        "hapfem-poke: pose -> force latency over %zu poses: p50 %.0f us, p99 %.0f us, max %.0f "
        "us\n",
        l.size(), at(0.5), at(0.99), l.back() / 1e3);
  }
  return r.models > 0 ? 0 : 1;
}
