#include "render/mesh.hpp"
#include "io/bad_input.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <stdexcept>

namespace uavform::render {
namespace {

Eigen::Vector3f ParseAxis(const std::string& s) {
  if (s.size() == 2 && (s[0] == '+' || s[0] == '-')) {
    const float sign = s[0] == '+' ? 1.0f : -1.0f;
    if (s[1] == 'x') return {sign, 0, 0};
    if (s[1] == 'y') return {0, sign, 0};
    if (s[1] == 'z') return {0, 0, sign};
  }
  throw BadInput("NormalizeMesh(): axis \"" + s + "\" is not one of +x, -x, +y, -y, +z, -z");
}

void Collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, MeshData& out) {
  // aiMatrix4x4 is row-major with translation in the last column (a4, b4, c4).
  const aiMatrix4x4 m = parent * node->mTransformation;
  aiMatrix3x3 nm(m);
  nm.Inverse().Transpose();
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const uint32_t base = static_cast<uint32_t>(out.positions.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = m * mesh->mVertices[v];
      out.positions.emplace_back(p.x, p.y, p.z);
      aiVector3D n = mesh->mNormals ? nm * mesh->mNormals[v] : aiVector3D(0, 0, 1);
      n.Normalize();
      out.normals.emplace_back(n.x, n.y, n.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int i = 0; i < 3; ++i) out.indices.push_back(base + face.mIndices[i]);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) Collect(scene, node->mChildren[c], m, out);
}

constexpr unsigned kImportSteps =
    aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;

// The triangles of an imported scene; `name` says which file in errors.
MeshData MeshOf(const Assimp::Importer& importer, const aiScene* scene, const std::string& name) {
  if (!scene || !scene->mRootNode) {
    throw BadInput("LoadMesh(): failed to open " + name + ": " + importer.GetErrorString());
  }
  MeshData out;
  Collect(scene, scene->mRootNode, aiMatrix4x4(), out);
  if (out.indices.empty()) throw BadInput("LoadMesh(): " + name + " has no triangles");
  out.min = out.max = out.positions[0];
  for (const auto& p : out.positions) {
    out.min = out.min.cwiseMin(p);
    out.max = out.max.cwiseMax(p);
  }
  return out;
}

}  // namespace

MeshData LoadMesh(const std::filesystem::path& path) {
  Assimp::Importer importer;  // owns the scene
  return MeshOf(importer, importer.ReadFile(path.string(), kImportSteps), path.string());
}

std::string ShippedMeshName(bool coarse) { return coarse ? "cessna172_0p35_lod1.glb" : "cessna172_0p35.glb"; }

MeshData LoadShippedMesh(bool coarse) {
  const std::span<const unsigned char> bytes = ShippedMeshBytes(coarse);
  Assimp::Importer importer;  // owns the scene
  return MeshOf(importer, importer.ReadFileFromMemory(bytes.data(), bytes.size(), kImportSteps, "glb"),
                "(shipped) " + ShippedMeshName(coarse));
}

void NormalizeMesh(MeshData& mesh, const MeshAxes& axes, double length_m, double cg_fraction) {
  const Eigen::Vector3f fwd = ParseAxis(axes.forward), up = ParseAxis(axes.up);
  if (std::abs(fwd.dot(up)) > 0.5f) throw BadInput("NormalizeMesh(): forward and up must differ");
  // Rows: the body axes expressed in file coordinates (x = forward, y = left = up x forward, z = up).
  Eigen::Matrix3f R;
  R.row(0) = fwd.transpose();
  R.row(1) = up.cross(fwd).transpose();
  R.row(2) = up.transpose();
  Eigen::Vector3f lo(1e30f, 1e30f, 1e30f), hi = -lo;
  for (auto& p : mesh.positions) {
    p = R * p;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (auto& n : mesh.normals) n = R * n;
  const float len = hi.x() - lo.x();
  if (!(len > 0)) throw BadInput("NormalizeMesh(): the mesh has no extent along its forward axis");
  const float scale = static_cast<float>(length_m) / len;
  const Eigen::Vector3f origin(hi.x() - static_cast<float>(cg_fraction) * len, 0.5f * (lo.y() + hi.y()),
                               0.5f * (lo.z() + hi.z()));
  for (auto& p : mesh.positions) p = (p - origin) * scale;
  mesh.min = (lo - origin) * scale;
  mesh.max = (hi - origin) * scale;
}

}  // namespace uavform::render
