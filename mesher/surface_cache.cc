#include "mesher/surface_cache.h"

#include <gmsh.h>
#include <sodium.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <system_error>

#include "solver/io/input_error.h"

namespace hapfem::mesher {
namespace {

// Everything the tets depend on, as one text; its hash names the cache file.
std::string CacheKey(const SurfaceSource& s) {
  std::string key = "hapfem mesh.surface 1; gmsh " GMSH_API_VERSION "\n";
  const auto add_file = [&](const std::filesystem::path& path) {
    const std::string bytes = io::ReadWholeFile(path, "surface file", io::kMaxMeshFileBytes);
    key += std::to_string(bytes.size()) + "\n" + bytes;
  };
  add_file(s.surface);
  for (const std::filesystem::path& region : s.regions) add_file(region);
  char options[160];
  std::snprintf(options, sizeof options, "unit %.17g edge %.17g tets %d flip %d", s.length_unit_m,
                s.sizing.edge_m, s.sizing.tets, s.flip_normals ? 1 : 0);
  return key + options;
}

std::string HexHash(const std::string& text) {
  if (sodium_init() < 0) io::ThrowInputError("libsodium", 0, "cannot be initialised");
  unsigned char hash[crypto_generichash_BYTES];  // BLAKE2b-256
  crypto_generichash(hash, sizeof hash, reinterpret_cast<const unsigned char*>(text.data()),
                     text.size(), nullptr, 0);
  char hex[2 * sizeof hash + 1];
  sodium_bin2hex(hex, sizeof hex, hash, sizeof hash);
  return hex;
}

}  // namespace

std::filesystem::path SurfaceCacheDir() {
  const auto env = [](const char* name) -> std::filesystem::path {
    const char* value = std::getenv(name);
    return value && *value ? value : "";
  };
  if (auto dir = env("HAPFEM_CACHE_DIR"); !dir.empty()) return dir;
  if (auto dir = env("CACHE_DIRECTORY"); !dir.empty()) return dir;
  if (auto dir = env("XDG_CACHE_HOME"); !dir.empty()) return dir / "hapfem";
  if (auto dir = env("HOME"); !dir.empty()) return dir / ".cache" / "hapfem";
  return std::filesystem::temp_directory_path() / "hapfem-cache";
}

CachedMesh CachedSurfaceMesh(const SurfaceSource& source, const std::filesystem::path& cache_dir) {
  CachedMesh cached;
  cached.file = cache_dir / (HexHash(CacheKey(source)) + ".msh");
  std::error_code error;
  if (std::filesystem::is_regular_file(cached.file, error)) {
    cached.from_cache = true;
    return cached;
  }
  const MeshedSurface meshed = MeshSurface(source);
  std::filesystem::create_directories(cache_dir, error);
  if (error) {
    io::ThrowInputError(cache_dir.string(), 0,
                        "cannot make the mesh cache folder (" + error.message() +
                            "); set HAPFEM_CACHE_DIR to a folder this user may write");
  }
  // Written beside, then renamed: a reader never sees half a file.
  // (Gmsh picks the format by the name's end.)
  std::filesystem::path partial = cached.file;
  partial.replace_extension(".partial-" + std::to_string(::getpid()) + ".msh");
  WriteGmsh41(meshed.mesh, partial);
  std::filesystem::rename(partial, cached.file, error);
  if (error) {
    std::filesystem::remove(partial, error);
    io::ThrowInputError(cached.file.string(), 0, "cannot store the meshed surface");
  }
  return cached;
}

}  // namespace hapfem::mesher
