// SPDX-License-Identifier: MIT
// The samples' glTF reader (samples/common/gltf_model.h) on CesiumMan.glb: the model reads whole,
// its skin is the skeleton Flinch's importer reads (tests/data/models/CesiumMan.skeleton.txt),
// and truncated or bit-flipped copies are refused with a message, never a crash.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "common/gltf_model.h"

using namespace sample_files;

namespace {

const std::string kModels = FLINCH_SOURCE_DIR "/tests/data/models/";

std::vector<unsigned char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct SkeletonLine {
  std::string name;
  int parent = -1;
  Rigid bind;
};

std::vector<SkeletonLine> skeleton_file(const std::string& path) {
  std::ifstream in(path);
  REQUIRE_MESSAGE(in.good(), path);
  std::vector<SkeletonLine> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    SkeletonLine s;
    Vec3& t = s.bind.translation;
    Quat& q = s.bind.rotation;
    f >> s.name >> s.parent >> t.x >> t.y >> t.z >> q.x >> q.y >> q.z >> q.w;
    REQUIRE(!f.fail());
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST_SUITE("sample gltf model") {
  TEST_CASE("CesiumMan.glb reads whole: nodes, mesh, skin, texture, walk") {
    GltfModel model;
    REQUIRE(read_gltf_file(kModels + "CesiumMan.glb", model) == "");
    CHECK(model.json.find("nodes")->size() == 22);
    CHECK(model.json.find("skins")->size() == 1);
    CHECK(model.json.find("images")->size() == 1);
    CHECK(model.json.find("animations")->size() == 1);
    REQUIRE(model.buffers.size() == 1);
    CHECK(model.buffers[0].size() == 637192);
    std::vector<float> inverse_binds;
    const size_t accessor =
        static_cast<size_t>((*model.json.find("skins"))[0].find("inverseBindMatrices")->number());
    REQUIRE(read_floats(model, accessor, 16, inverse_binds) == "");
    CHECK(inverse_binds.size() == 19 * 16);
  }

  TEST_CASE(
      "its skin is the host skeleton Flinch's importer reads, Z_UP and Armature in its root") {
    GltfModel model;
    REQUIRE(read_gltf_file(kModels + "CesiumMan.glb", model) == "");
    SkinRig rig;
    REQUIRE(skin_rig(model, 0, rig) == "");
    const std::vector<SkeletonLine> expected = skeleton_file(kModels + "CesiumMan.skeleton.txt");
    REQUIRE(rig.skeleton.names.size() == expected.size());
    for (size_t j = 0; j < expected.size(); ++j) {
      CAPTURE(expected[j].name);
      CHECK(rig.skeleton.names[j] == expected[j].name);
      CHECK(rig.skeleton.parents[j] == expected[j].parent);
      const Rigid& a = rig.skeleton.bind_local[j];
      const Rigid& b = expected[j].bind;
      CHECK(length(a.translation - b.translation) < 1e-5f);
      const float d = std::abs(a.rotation.x * b.rotation.x + a.rotation.y * b.rotation.y +
                               a.rotation.z * b.rotation.z + a.rotation.w * b.rotation.w);
      CHECK(d > 1.0f - 1e-6f);
    }
  }

  TEST_CASE("a written model reads back the same, as .glb and as .gltf") {
    GltfModel model;
    REQUIRE(read_gltf_file(kModels + "CesiumMan.glb", model) == "");
    merge_buffers(model);
    const std::string glb = glb_bytes(model), text = gltf_text(model);
    for (const std::string* bytes : {&glb, &text}) {
      GltfModel back;
      REQUIRE(read_gltf(std::vector<unsigned char>(bytes->begin(), bytes->end()), back) == "");
      CHECK(back.buffers == model.buffers);
      CHECK(json_serialize(*back.json.find("nodes")) == json_serialize(*model.json.find("nodes")));
    }
  }

  TEST_CASE("a truncated GLB is refused, saying so") {
    const std::vector<unsigned char> bytes = file_bytes(kModels + "CesiumMan.glb");
    // Every length through the headers and the JSON chunk, then a stride through the BIN chunk.
    for (size_t length = 0; length < bytes.size(); length += length < 30000 ? 1 : 4093) {
      GltfModel model;
      const std::string error =
          read_gltf(std::vector<unsigned char>(bytes.begin(), bytes.begin() + length), model);
      REQUIRE_MESSAGE(!error.empty(), "a prefix of " << length << " bytes was accepted");
      CHECK(model.json.is_null());
    }
  }

  TEST_CASE("bit flips in the GLB's headers and JSON are read or refused, never a crash") {
    std::vector<unsigned char> flipped = file_bytes(kModels + "CesiumMan.glb");
    int refused = 0;
    // Every bit of the headers, then every bit of one byte in 41 of the JSON chunk.
    for (size_t byte = 0; byte < 28316; byte += byte < 40 ? 1 : 41) {
      for (int bit = 0; bit < 8; ++bit) {
        flipped[byte] ^= static_cast<unsigned char>(1 << bit);  // flipped back below
        GltfModel model;
        const std::string error = read_gltf(flipped, model);
        if (error.empty()) {
          SkinRig rig;
          (void)skin_rig(model, 0, rig);  // must not crash either
        } else {
          ++refused;
        }
        flipped[byte] ^= static_cast<unsigned char>(1 << bit);
      }
    }
    CHECK(refused > 500);
  }

  TEST_CASE("a malformed model is refused, naming the part") {
    const auto error_of = [](const std::string& json) {
      GltfModel model;
      return read_gltf(std::vector<unsigned char>(json.begin(), json.end()), model);
    };
    CHECK(error_of("{\"asset\":{\"version\":\"1.0\"}}").find("asset.version") != std::string::npos);
    CHECK(error_of("{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":4,"
                   "\"uri\":\"data:application/octet-stream;base64,AAA\"}]}")
              .find("buffers[0].uri: base64") != std::string::npos);
    CHECK(error_of("{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":4,"
                   "\"uri\":\"data:application/octet-stream;base64,AAA=\"}]}")
              .find("fewer than its byteLength") != std::string::npos);
    CHECK(error_of("{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[1]},"
                   "{\"children\":[0]}]}")
              .find("cycle") != std::string::npos);
    CHECK(error_of("{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[3]}]}")
              .find("nodes[0].children[0] is not a node index") != std::string::npos);
    CHECK(error_of("{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"rotation\":[0,0,0,2]}]}")
              .find("nodes[0].rotation is not a unit quaternion") != std::string::npos);
    CHECK(error_of("{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":0,\"uri\":"
                   "\"data:application/octet-stream;base64,\"}],\"bufferViews\":[{\"buffer\":0,"
                   "\"byteLength\":8}]}")
              .find("bufferViews[0] runs past the end of buffer 0") != std::string::npos);
  }
}
