// hapfem-protocol-bench (Google Benchmark): encode and decode times of the per-tick messages
// and of the largest chunk, and the gate's time to refuse junk (docs/PROTOCOL.md "Costs").
//   build/release/bench/protocol/hapfem-protocol-bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true      (one command line)

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "protocol/chunking.h"
#include "protocol/codec.h"

namespace {

using namespace hapfem;
using namespace hapfem::protocol;

Datagram ProbePoseDatagram() {
  ProbePose p;
  p.pose = wire::Pose(wire::Vec3(0.1f, 0.2f, 0.3f), wire::Quat(0.7071068f, 0, 0.7071068f, 0));
  p.linear_velocity_m_per_s = wire::Vec3(0.01f, 0, 0);
  return {{}, p};
}

Datagram ContactModelDatagram() {
  ContactModel m;
  m.pose = wire::Pose(wire::Vec3(0.1f, 0.2f, 0.3f), wire::Quat(1, 0, 0, 0));
  m.force_n = wire::Vec3(0, 0, 1.5f);
  for (int i = 0; i < 4; ++i)
    m.contacts.PushBack(
        wire::Contact(wire::Vec3(0, 0, 0.01f * i), wire::Vec3(0, 0, 1), -0.001f, wire::Mat3()));
  m.validity_radius_m = 0.005f;
  m.valid_for_ns = 3'000'000;
  return {{}, m};
}

Datagram FrameChunkDatagram() {
  std::vector<float> positions(3 * 20000, 0.25f);
  VertexFrameChunk c;
  FillVertexFrameChunk(positions, wire::VertexEncoding::Quantized16,
                       wire::Bounds(wire::Vec3(0, 0, 0), wire::Vec3(1, 1, 1)), 3, &c);
  return {{}, c};
}

void BM_Encode(benchmark::State& state, Datagram (*make)()) {
  const Datagram d = make();
  Encoder encoder;
  for (auto _ : state) benchmark::DoNotOptimize(encoder.Encode(d).data());
  state.counters["bytes"] = static_cast<double>(encoder.Encode(d).size());
}

void BM_Decode(benchmark::State& state, Datagram (*make)()) {
  Encoder encoder;
  const std::span<const uint8_t> view = encoder.Encode(make());
  const std::vector<uint8_t> bytes(view.begin(), view.end());
  Datagram out;
  for (auto _ : state) benchmark::DoNotOptimize(Decode(bytes, &out).ok());
}

void BM_RefuseJunk(benchmark::State& state) {
  // Random bytes with a correct size prefix and identifier: they reach the verifier.
  std::mt19937 rng(3);
  std::vector<std::vector<uint8_t>> junk(64, std::vector<uint8_t>(600));
  for (auto& j : junk) {
    for (uint8_t& b : j) b = static_cast<uint8_t>(rng());
    flatbuffers::WriteScalar<uint32_t>(j.data(), static_cast<uint32_t>(j.size() - 4));
    std::copy(wire::kFileIdentifier, wire::kFileIdentifier + 4, j.begin() + 8);
  }
  Datagram out;
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(Decode(junk[i++ % junk.size()], &out).ok());
}

BENCHMARK_CAPTURE(BM_Encode, probe_pose, &ProbePoseDatagram);
BENCHMARK_CAPTURE(BM_Decode, probe_pose, &ProbePoseDatagram);
BENCHMARK_CAPTURE(BM_Encode, contact_model_4, &ContactModelDatagram);
BENCHMARK_CAPTURE(BM_Decode, contact_model_4, &ContactModelDatagram);
BENCHMARK_CAPTURE(BM_Encode, frame_chunk_q16, &FrameChunkDatagram);
BENCHMARK_CAPTURE(BM_Decode, frame_chunk_q16, &FrameChunkDatagram);
BENCHMARK(BM_RefuseJunk);

}  // namespace

BENCHMARK_MAIN();
