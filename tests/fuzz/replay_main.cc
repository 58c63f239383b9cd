// The fuzz targets as ordinary programs (any compiler, no libFuzzer): runs
// LLVMFuzzerTestOneInput once on every file of the folders and files given, so that ctest
// replays the corpus and every input a fuzzer ever crashed on. Exit 0 when all ran.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

void Run(const std::filesystem::path& file, int* count) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  ++*count;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path path(argv[i]);
    if (std::filesystem::is_directory(path)) {
      for (const auto& entry : std::filesystem::directory_iterator(path))
        if (entry.is_regular_file()) Run(entry.path(), &count);
    } else {
      Run(path, &count);
    }
  }
  std::printf("%s: %d inputs replayed\n", argv[0], count);
  return count > 0 ? 0 : 1;
}
