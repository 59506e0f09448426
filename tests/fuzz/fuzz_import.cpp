// SPDX-License-Identifier: MIT
// libFuzzer target for the importer, in-process as flinch-import runs it: Assimp and Flinch's own
// BVH pre-read, the unit and axis detection, the role mapping and the library build. The first
// byte picks the format (BVH, FBX, glTF binary, glTF text, COLLADA); the rest is the file, written
// where the importer reads files from. A malformed file must give an error naming it.
#include <unistd.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "editor_tools/lib/import/importer.h"
#include "runtime/anim/library.h"

namespace {

const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "flinch-fuzz-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    return std::filesystem::path(pattern);
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  constexpr std::array<const char*, 5> kExtensions = {".bvh", ".fbx", ".glb", ".gltf", ".dae"};
  const std::filesystem::path file =
      scratch_dir() / (std::string("input") + kExtensions[data[0] % kExtensions.size()]);
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  const std::filesystem::path files[] = {file};
  auto raw = flinch::tools::import_files(files, flinch::tools::ImportOptions{});
  if (raw.ok()) (void)flinch::Library::build(*raw);
  std::filesystem::remove(file);
  return 0;
}
