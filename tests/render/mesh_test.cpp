#include "render/mesh.hpp"
#include "io/bad_input.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "render_test_util.hpp"

namespace uavform::render {
namespace {

constexpr double kDimTol = 1e-4;  // m

TEST(Mesh, ShippedMeshLoadsWithThePaperDimensions) {
  MeshData m = LoadShippedMesh();
  EXPECT_GT(m.indices.size(), 3000u);
  EXPECT_EQ(m.positions.size(), m.normals.size());
  NormalizeMesh(m, {}, 3.048, 0.37);
  EXPECT_NEAR(m.max.x() - m.min.x(), 3.048, kDimTol);  // Table 1 length
  EXPECT_NEAR(m.max.x(), 0.37 * 3.048, kDimTol);      // CG 37 % behind the nose
  EXPECT_NEAR(m.max.y(), 1.829, 0.02);                // semi-span (a wing-tip airfoil adds thickness)
  EXPECT_NEAR(m.min.y(), -1.829, 0.02);
  for (const auto& n : m.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-3f);
}

// The bytes compiled in are the committed files of assets/, and reading them
// from memory gives what assimp reads from the file.
TEST(Mesh, ShippedMeshIsTheCommittedAssetCompiledIn) {
  for (const bool coarse : {false, true}) {
    const std::filesystem::path file = std::filesystem::path(UAVFORM_SOURCE_DIR) / "assets" / ShippedMeshName(coarse);
    std::ifstream in(file, std::ios::binary);
    ASSERT_TRUE(in) << file;
    const std::vector<char> committed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::span<const unsigned char> compiled = ShippedMeshBytes(coarse);
    ASSERT_EQ(compiled.size(), committed.size()) << file;
    EXPECT_TRUE(std::equal(compiled.begin(), compiled.end(), committed.begin(),
                           [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); }))
        << file;
    const MeshData from_memory = LoadShippedMesh(coarse), from_file = LoadMesh(file);
    ASSERT_EQ(from_memory.indices, from_file.indices);
    ASSERT_EQ(from_memory.positions.size(), from_file.positions.size());
    for (size_t i = 0; i < from_file.positions.size(); ++i) ASSERT_EQ(from_memory.positions[i], from_file.positions[i]);
  }
}

TEST(Mesh, CoarseLevelOfDetailHasTheSameDimensions) {
  MeshData full = LoadShippedMesh(), coarse = LoadShippedMesh(true);
  EXPECT_LT(coarse.indices.size() * 3, full.indices.size());
  NormalizeMesh(full, {}, 3.048, 0.37);
  NormalizeMesh(coarse, {}, 3.048, 0.37);
  EXPECT_NEAR(coarse.max.x(), full.max.x(), kDimTol);
  EXPECT_NEAR(coarse.min.x(), full.min.x(), kDimTol);
  EXPECT_NEAR(coarse.max.y(), full.max.y(), 0.02);
}

TEST(Mesh, ObjAndPlyWrittenHereLoadAndNormalise) {
  const test::TempDir dir("mesh");
  // A unit tetrahedron-ish wedge 2 m long along +z ("nose" at +z), up +y.
  std::ofstream(dir / "w.obj") << "v 0 0 2\nv 0.5 0 0\nv -0.5 0 0\nv 0 0.4 0\n"
                                  "f 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";
  std::ofstream(dir / "w.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
                                  "0 0 2\n0.5 0 0\n-0.5 0 0\n0 0.4 0\n3 0 1 2\n3 0 2 3\n3 0 3 1\n3 1 3 2\n";
  for (const char* f : {"w.obj", "w.ply"}) {
    MeshData m = LoadMesh(dir / f);
    ASSERT_EQ(m.indices.size(), 12u) << f;
    NormalizeMesh(m, {"+z", "+y"}, 3.048, 0.37);
    EXPECT_NEAR(m.max.x() - m.min.x(), 3.048, kDimTol) << f;
    EXPECT_NEAR(m.max.x(), 0.37 * 3.048, kDimTol) << f;
    // File +y (up) became body +z; the file's +x became body -y... (left = up x forward).
    EXPECT_NEAR(m.max.z() - m.min.z(), 0.4 * 3.048 / 2, kDimTol) << f;
  }
}

TEST(Mesh, BadFilesGiveAssimpsMessage) {
  const test::TempDir dir("badmesh");
  std::ofstream(dir / "corrupt.glb") << "glTF this is not a binary glTF";
  std::ofstream(dir / "empty.obj") << "# nothing here\n";
  auto error_of = [](const std::filesystem::path& p) {
    try {
      LoadMesh(p);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string missing = error_of(dir / "missing.glb");
  EXPECT_EQ(missing.rfind("LoadMesh(): failed to open " + (dir / "missing.glb").string() + ": ", 0), 0u) << missing;
  EXPECT_GT(missing.size(), ("LoadMesh(): failed to open " + (dir / "missing.glb").string() + ": ").size()) << "assimp's own words";
  const std::string corrupt = error_of(dir / "corrupt.glb");
  EXPECT_EQ(corrupt.rfind("LoadMesh(): failed to open", 0), 0u) << corrupt;
  const std::string empty = error_of(dir / "empty.obj");
  EXPECT_NE(empty.find("LoadMesh()"), std::string::npos) << empty;
}

TEST(Mesh, AxesMustBeTwoDistinctSignedAxes) {
  MeshData m = LoadShippedMesh();
  EXPECT_THROW(NormalizeMesh(m, {"+x", "-x"}, 3.0, 0.37), BadInput);
  EXPECT_THROW(NormalizeMesh(m, {"forward", "+z"}, 3.0, 0.37), BadInput);
}

}  // namespace
}  // namespace uavform::render
