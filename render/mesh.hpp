#pragma once
/// @file mesh.hpp
/// Aircraft meshes, loaded through assimp (any format it reads) and
/// normalised to the airframe: body axes FLU (+x nose, +y left wing, +z up),
/// metres, origin at the centre of gravity, scaled so that the length along
/// x equals the airframe's length.

#include <Eigen/Core>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace uavform::render {

struct MeshData {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<uint32_t> indices;  ///< triangles
  Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();
};

/// How the file's axes map to the body axes, e.g. forward "+x", up "+z" (our
/// mesh) or forward "-z", up "+y" (a typical glTF model).
struct MeshAxes {
  std::string forward = "+x";
  std::string up = "+z";
};

/// Reads every triangle of every mesh node (node transforms applied; smooth
/// normals generated where the file has none). Throws BadInput (a bad mesh
/// is bad input, whatever is wrong with it): "LoadMesh(): failed to open
/// FILE: <assimp's message>" or "... has no triangles".
MeshData LoadMesh(const std::filesystem::path& path);

/// Rotates into body axes, scales to length_m along x and puts the origin at
/// the CG (cg_fraction of the length behind the nose, centred in y and z).
/// Throws BadInput for axes that are not two distinct signed axes, and for a
/// mesh with no extent along its forward axis.
void NormalizeMesh(MeshData& mesh, const MeshAxes& axes, double length_m, double cg_fraction);

/// The mesh shipped in assets/ (cessna172_0p35.glb), compiled into the
/// binary so that it renders without the source tree: the file's bytes.
/// coarse: its 1 060-triangle level of detail (cessna172_0p35_lod1.glb;
/// 3 372 triangles in the full one), for aircraft that cover few pixels.
std::span<const unsigned char> ShippedMeshBytes(bool coarse = false);

/// The file name the shipped mesh has in assets/.
std::string ShippedMeshName(bool coarse = false);

/// LoadMesh() of the shipped mesh, from the bytes compiled in.
MeshData LoadShippedMesh(bool coarse = false);

}  // namespace uavform::render
