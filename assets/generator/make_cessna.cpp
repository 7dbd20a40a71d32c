// Builds uavform's aircraft mesh: a Cessna-172-like high-wing monoplane at the
// paper's 0.35 scale (length 3.048 m, semi-span 1.829 m; Zhu & Wu 2025,
// Table 1), and writes it as glTF 2.0 binary through assimp's exporter.
//
// Body axes of the file: +x toward the nose, +y toward the left wing tip, +z up
// (FLU), metres, origin at the centre of gravity, 37 % of the length behind the
// nose. Every part is a loft of closed cross-sections; vertex normals are the
// area-weighted mean of the adjoining faces within a part (smooth shading),
// so the only creases are between parts.
//
//   uavform_make_mesh assets/cessna172_0p35.glb
//   uavform_make_mesh assets/cessna172_0p35_lod1.glb --coarse
#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace {

using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kLength = 3.048, kSemiSpan = 1.829, kCg = 0.37;
constexpr double kSpinnerLength = 0.15;
constexpr double kTipX = kCg * kLength;               // spinner tip: the nose, 37 % of the length ahead of the CG
constexpr double kNoseX = kTipX - kSpinnerLength;     // cowling front, where the spinner starts

// Tessellation. kFull is the shipped mesh; kCoarse the level of detail the
// renderer uses when an aircraft covers fewer than about 100 pixels.
struct Detail {
  int section, airfoil, rod, wheel_around, wheel_tube, fuselage_rings, wing_spans, htail_spans, vtail_spans,
      spinner_rings, spinner_around, blade_spans;
};
constexpr Detail kFull{18, 16, 6, 14, 6, 26, 8, 6, 8, 5, 12, 4};
constexpr Detail kCoarse{10, 10, 4, 8, 4, 12, 3, 2, 3, 2, 8, 2};
Detail g_detail = kFull;

struct Mesh {
  std::vector<Vector3d> p, n;
  std::vector<unsigned> idx;
};

// Connects rings (each a closed loop of m points) into a tube; optional flat
// caps at both ends. Normals are smooth within the tube.
void Loft(Mesh& out, const std::vector<std::vector<Vector3d>>& rings, bool caps) {
  const unsigned base = static_cast<unsigned>(out.p.size());
  const size_t m = rings[0].size();
  std::vector<Vector3d> normals(rings.size() * m, Vector3d::Zero());
  for (const auto& r : rings) out.p.insert(out.p.end(), r.begin(), r.end());
  auto at = [&](size_t i, size_t j) { return static_cast<unsigned>(i * m + (j % m)); };
  std::vector<unsigned> tri;
  for (size_t i = 0; i + 1 < rings.size(); ++i) {
    for (size_t j = 0; j < m; ++j) {
      const unsigned a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      tri.insert(tri.end(), {a, b, c, a, c, d});
    }
  }
  for (size_t t = 0; t < tri.size(); t += 3) {
    const Vector3d& A = out.p[base + tri[t]];
    const Vector3d fn = (out.p[base + tri[t + 1]] - A).cross(out.p[base + tri[t + 2]] - A);
    for (int k = 0; k < 3; ++k) normals[tri[t + k]] += fn;
  }
  for (auto& v : normals) v = v.norm() > 0 ? v.normalized() : Vector3d::UnitZ();
  out.n.insert(out.n.end(), normals.begin(), normals.end());
  for (unsigned t : tri) out.idx.push_back(base + t);
  if (!caps) return;
  for (size_t end : {size_t(0), rings.size() - 1}) {
    Vector3d c = Vector3d::Zero();
    for (const auto& q : rings[end]) c += q;
    c /= static_cast<double>(m);
    Vector3d axis = (end == 0 ? rings[0][0] - rings[1][0] : rings[end][0] - rings[end - 1][0]);
    Vector3d fn = Vector3d::Zero();
    for (size_t j = 0; j < m; ++j) fn += (rings[end][j] - c).cross(rings[end][(j + 1) % m] - c);
    if (fn.norm() == 0) continue;
    fn.normalize();
    const bool flip = fn.dot(axis) < 0;
    if (flip) fn = -fn;
    const unsigned cb = static_cast<unsigned>(out.p.size());
    out.p.push_back(c);
    out.n.push_back(fn);
    for (size_t j = 0; j < m; ++j) {
      out.p.push_back(rings[end][j]);
      out.n.push_back(fn);
    }
    for (unsigned j = 0; j < m; ++j) {
      const unsigned a = cb + 1 + j, b = cb + 1 + (j + 1) % m;
      if (flip) out.idx.insert(out.idx.end(), {cb, b, a});
      else out.idx.insert(out.idx.end(), {cb, a, b});
    }
  }
}

// Superellipse ring in the y-z plane at x: half-width a, half-height b.
std::vector<Vector3d> Section(double x, double zc, double a, double b, int m, double e = 2.6) {
  std::vector<Vector3d> r;
  for (int j = 0; j < m; ++j) {
    const double t = 2 * kPi * j / m;
    const double c = std::cos(t), s = std::sin(t);
    const double y = a * std::copysign(std::pow(std::abs(c), 2.0 / e), c);
    const double z = b * std::copysign(std::pow(std::abs(s), 2.0 / e), s);
    r.push_back({x, y, zc + z});
  }
  return r;
}

// A cambered airfoil ring (NACA 4-digit-like, 2 % camber, thickness t) with
// chord c, leading edge at le, in the plane spanned by the chord direction
// (-x) and the thickness direction `up`.
std::vector<Vector3d> Airfoil(const Vector3d& le, double c, double t, const Vector3d& up) {
  const int m = g_detail.airfoil;
  std::vector<Vector3d> r;
  for (int j = 0; j < m; ++j) {
    // Run from the trailing edge over the upper surface to the leading edge and back.
    const double th = 2 * kPi * j / m;
    const double xc = 0.5 * (1 + std::cos(th));  // 1 at TE, 0 at LE
    const double yt = 5 * t * (0.2969 * std::sqrt(xc) - 0.126 * xc - 0.3516 * xc * xc + 0.2843 * xc * xc * xc -
                               0.1036 * xc * xc * xc * xc);
    const double camber = xc < 0.4 ? 0.02 / 0.16 * (0.8 * xc - xc * xc) : 0.02 / 0.36 * (0.2 + 0.8 * xc - xc * xc);
    const double z = camber + (th < kPi ? yt : -yt);
    r.push_back(le + Vector3d(-xc * c, 0, 0) + up * (z * c));
  }
  return r;
}

// Round tube from a to b with radius r (struts, gear legs).
void Rod(Mesh& out, const Vector3d& a, const Vector3d& b, double ra, double rb) {
  const int m = g_detail.rod;
  const Vector3d ax = (b - a).normalized();
  const Vector3d u = ax.cross(std::abs(ax.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX()).normalized();
  const Vector3d v = ax.cross(u);
  std::vector<std::vector<Vector3d>> rings;
  for (int i = 0; i < 2; ++i) {
    std::vector<Vector3d> ring;
    const Vector3d c = i ? b : a;
    const double rr = i ? rb : ra;
    for (int j = 0; j < m; ++j) {
      const double t = 2 * kPi * j / m;
      ring.push_back(c + rr * (std::cos(t) * u + std::sin(t) * v));
    }
    rings.push_back(ring);
  }
  Loft(out, rings, true);
}

// Wheel: a torus-like tyre around the y axis at centre c.
void Wheel(Mesh& out, const Vector3d& c, double radius, double width) {
  std::vector<std::vector<Vector3d>> rings;
  const int n = g_detail.wheel_around, m = g_detail.wheel_tube;
  for (int i = 0; i <= n; ++i) {
    const double phi = 2 * kPi * i / n;
    std::vector<Vector3d> ring;
    for (int j = 0; j < m; ++j) {
      const double t = 2 * kPi * j / m;
      const double rr = radius - 0.5 * width + 0.5 * width * std::cos(t);
      ring.push_back(c + Vector3d(rr * std::cos(phi), 0.5 * width * std::sin(t), rr * std::sin(phi)));
    }
    rings.push_back(ring);
  }
  Loft(out, rings, false);
}

// Fuselage half-width, half-height and centre-line height along s in [0, 1]
// (nose to tail), shaped after the Cessna 172's side and top views.
void FuselageShape(double s, double& a, double& b, double& zc) {
  auto lerp = [](double x0, double x1, double y0, double y1, double x) {
    const double t = std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
    const double sm = t * t * (3 - 2 * t);
    return y0 + (y1 - y0) * sm;
  };
  if (s < 0.12) {  // cowling
    a = lerp(0.0, 0.12, 0.11, 0.17, s);
    b = lerp(0.0, 0.12, 0.12, 0.2, s);
    zc = lerp(0.0, 0.12, 0.0, 0.03, s);
  } else if (s < 0.42) {  // cabin, windshield rising to the wing
    a = lerp(0.12, 0.25, 0.17, 0.18, s);
    b = lerp(0.12, 0.25, 0.2, 0.255, s);
    zc = lerp(0.12, 0.25, 0.03, 0.06, s);
  } else {  // tail cone
    a = lerp(0.42, 1.0, 0.18, 0.035, s);
    b = lerp(0.42, 1.0, 0.255, 0.05, s);
    zc = lerp(0.42, 1.0, 0.06, 0.16, s);
  }
}

// x of the fuselage station s in [0, 1], from the cowling front to the tail.
double XAt(double s) { return kNoseX - s * (kLength - kSpinnerLength); }

Mesh BuildAircraft() {
  Mesh m;
  // Fuselage.
  std::vector<std::vector<Vector3d>> rings;
  const int rings_n = g_detail.fuselage_rings;
  for (int i = 0; i <= rings_n; ++i) {
    const double s = static_cast<double>(i) / rings_n;
    double a, b, zc;
    FuselageShape(s, a, b, zc);
    rings.push_back(Section(XAt(s), zc, a, b, g_detail.section));
  }
  Loft(m, rings, true);

  // High wing: rectangular inner panels, tapered outer panels, 1.7 deg dihedral.
  const double dihedral = 1.7 * kPi / 180;
  const double wing_z = 0.31, root_chord = 0.56, tip_chord = 0.39, inner_span = 0.86;
  const double le_x = XAt(0.245);
  for (int side : {1, -1}) {
    std::vector<std::vector<Vector3d>> w;
    const int n = g_detail.wing_spans;
    for (int i = 0; i <= n; ++i) {
      const double y = kSemiSpan * i / n;
      const double z = wing_z + std::tan(dihedral) * y;
      const double chord = y < inner_span ? root_chord
                                          : root_chord + (tip_chord - root_chord) * (y - inner_span) / (kSemiSpan - inner_span);
      const double sweep = y < inner_span ? 0.0 : 0.05 * (y - inner_span) / (kSemiSpan - inner_span);
      w.push_back(Airfoil(Vector3d(le_x - sweep, side * y, z), chord, 0.12, Vector3d::UnitZ()));
    }
    if (side < 0) std::reverse(w.begin(), w.end());
    Loft(m, w, true);
    // Strut from the lower fuselage to 0.62 of the inner panel.
    Rod(m, Vector3d(XAt(0.31), side * 0.16, -0.12), Vector3d(le_x - 0.22, side * 0.68, wing_z - 0.02), 0.018, 0.014);
    // Main gear: spring leg and wheel.
    const Vector3d hub(XAt(0.36), side * 0.44, -0.42);
    Rod(m, Vector3d(XAt(0.35), side * 0.12, -0.17), hub + Vector3d(0, -side * 0.03, 0.02), 0.017, 0.013);
    Wheel(m, hub, 0.075, 0.05);
  }
  // Nose gear.
  const Vector3d nose_hub(XAt(0.06), 0.0, -0.42);
  Rod(m, Vector3d(XAt(0.07), 0, -0.12), nose_hub + Vector3d(0, 0, 0.05), 0.016, 0.014);
  Wheel(m, nose_hub, 0.065, 0.045);

  // Horizontal tail.
  for (int side : {1, -1}) {
    std::vector<std::vector<Vector3d>> h;
    const int n = g_detail.htail_spans;
    for (int i = 0; i <= n; ++i) {
      const double y = 0.03 + 0.57 * i / n;
      const double chord = 0.36 - 0.12 * i / n;
      h.push_back(Airfoil(Vector3d(XAt(0.86) - 0.03 * i / n, side * y, 0.17), chord, 0.09, Vector3d::UnitZ()));
    }
    if (side < 0) std::reverse(h.begin(), h.end());
    Loft(m, h, true);
  }
  // Vertical tail, swept, with a dorsal fillet start.
  {
    std::vector<std::vector<Vector3d>> v;
    const int n = g_detail.vtail_spans;
    for (int i = 0; i <= n; ++i) {
      const double z = 0.18 + 0.48 * i / n;
      const double chord = 0.52 - 0.27 * i / n;
      const double le = XAt(0.79) - 0.26 * i / n;
      std::vector<Vector3d> ring = Airfoil(Vector3d(le, 0, z), chord, 0.09, Vector3d::UnitY());
      v.push_back(ring);
    }
    Loft(m, v, true);
  }
  // Spinner.
  {
    std::vector<std::vector<Vector3d>> sp;
    const int n = g_detail.spinner_rings;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      const double r = 0.105 * std::sqrt(std::max(0.0, 1 - t * t)) + 1e-4;
      sp.push_back(Section(kNoseX + kSpinnerLength * t, 0.0, r, r, g_detail.spinner_around, 2.0));
    }
    Loft(m, sp, true);
  }
  // Two-blade propeller just behind the spinner tip, in the y-z plane.
  for (double ang : {0.35, 0.35 + kPi}) {
    const Vector3d radial(0, std::cos(ang), std::sin(ang));
    std::vector<std::vector<Vector3d>> b;
    const int n = g_detail.blade_spans;
    for (int i = 0; i <= n; ++i) {
      const double r = 0.08 + 0.25 * i / n;
      const double chord = 0.06 - 0.025 * i / n;
      const Vector3d le = Vector3d(kNoseX + 0.07, 0, 0) + r * radial + Vector3d(0.5 * chord, 0, 0);
      std::vector<Vector3d> ring = Airfoil(le, chord, 0.12, radial.cross(Vector3d::UnitX()));
      // Airfoil() runs the chord along -x: a blade's chord lies in the disc.
      b.push_back(ring);
    }
    Loft(m, b, true);
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3 || (argc == 3 && std::string(argv[2]) != "--coarse")) {
    std::fprintf(stderr, "usage: uavform_make_mesh OUT.glb [--coarse]\n");
    return 2;
  }
  if (argc == 3) g_detail = kCoarse;
  const Mesh m = BuildAircraft();
  aiScene scene;
  scene.mRootNode = new aiNode("uavform_cessna172_0p35");
  scene.mRootNode->mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  aiColor4D white(0.92f, 0.92f, 0.9f, 1.0f);
  scene.mMaterials[0]->AddProperty(&white, 1, AI_MATKEY_COLOR_DIFFUSE);
  scene.mNumMeshes = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh* mesh = scene.mMeshes[0];
  mesh->mName = "airframe";
  mesh->mMaterialIndex = 0;
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mNumVertices = static_cast<unsigned>(m.p.size());
  mesh->mVertices = new aiVector3D[m.p.size()];
  mesh->mNormals = new aiVector3D[m.p.size()];
  for (size_t i = 0; i < m.p.size(); ++i) {
    mesh->mVertices[i] = aiVector3D(static_cast<float>(m.p[i].x()), static_cast<float>(m.p[i].y()), static_cast<float>(m.p[i].z()));
    mesh->mNormals[i] = aiVector3D(static_cast<float>(m.n[i].x()), static_cast<float>(m.n[i].y()), static_cast<float>(m.n[i].z()));
  }
  mesh->mNumFaces = static_cast<unsigned>(m.idx.size() / 3);
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned[3]{m.idx[3 * f], m.idx[3 * f + 1], m.idx[3 * f + 2]};
  }
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, "glb2", argv[1]) != AI_SUCCESS) {
    std::fprintf(stderr, "uavform_make_mesh: assimp could not write %s: %s\n", argv[1], exporter.GetErrorString());
    return 1;
  }
  std::printf("uavform_make_mesh: wrote %s (%u vertices, %u triangles)\n", argv[1], mesh->mNumVertices, mesh->mNumFaces);
  return 0;
}
