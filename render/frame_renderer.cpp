#include "render/frame_renderer.hpp"

#include "render/label_layout.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "render/gl_objects.hpp"
#include "render/overlay_colors.hpp"
#include "render/pose.hpp"
#include "render/text.hpp"
#include "run/uav_colors.hpp"

namespace uavform::render {
namespace {

using Eigen::Matrix4f;
using Eigen::Vector3d;
using Eigen::Vector3f;
using Eigen::Vector4f;
using Clock = std::chrono::steady_clock;

// One program for everything: lit triangles (mesh, tubes) and unlit geometry
// (grid, lines, shadows) share a vertex layout of position, normal, colour.
const char* kVs = R"(#version 450 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 color;
uniform mat4 model;
uniform mat3 normal_matrix;
uniform mat4 view_proj;
out vec3 v_normal;
out vec3 v_world;
out vec4 v_color;
void main() {
  vec4 w = model * vec4(pos, 1.0);
  v_world = w.xyz;
  v_normal = normal_matrix * normal;
  v_color = color;
  gl_Position = view_proj * w;
})";

const char* kFs = R"(#version 450 core
in vec3 v_normal;
in vec3 v_world;
in vec4 v_color;
uniform vec4 tint;
uniform int unlit;
uniform vec3 light_dir;
uniform vec3 eye;
out vec4 frag;
void main() {
  vec4 base = v_color * tint;
  if (unlit == 1) { frag = base; return; }
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 l = normalize(light_dir);
  vec3 v = normalize(eye - v_world);
  float diff = max(dot(n, l), 0.0);
  float hemi = 0.5 + 0.5 * n.z;               // sky above, ground below
  float spec = pow(max(dot(n, normalize(l + v)), 0.0), 48.0);
  vec3 rgb = base.rgb * (0.28 + 0.14 * hemi + 0.62 * diff) + vec3(0.22) * spec;
  frag = vec4(rgb, base.a);
})";

Matrix4f Perspective(float fovy, float aspect, float n, float f) {
  const float t = 1.0f / std::tan(fovy / 2);
  Matrix4f m = Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m;
}

Matrix4f LookAt(const Vector3f& eye, const Vector3f& target, const Vector3f& up) {
  const Vector3f f = (target - eye).normalized();
  const Vector3f s = f.cross(up).normalized();
  const Vector3f u = s.cross(f);
  Matrix4f m = Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

double NiceStep(double span, int target_ticks) {
  const double raw = span / std::max(1, target_ticks);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (raw <= m * p) return m * p;
  }
  return 10 * p;
}

std::string FormatTick(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-9 ? 0.0 : v);
  return buf;
}

// Vertex stream with the shared layout.
struct Geometry {
  std::vector<float> v;
  std::vector<uint32_t> idx;
  void Add(const Vector3f& p, const Vector3f& n, const Vector4f& c) {
    v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), c[0], c[1], c[2], c[3]});
  }
  uint32_t count() const { return static_cast<uint32_t>(v.size() / 10); }
  void Clear() {
    v.clear();
    idx.clear();
  }
};

// A tube along a polyline with per-point colour (trails, rings).
void Tube(Geometry& g, const std::vector<Vector3f>& pts, const std::vector<Vector4f>& colors, float radius, bool closed) {
  const int sides = 5;
  const size_t n = pts.size();
  if (n < 2) return;
  Vector3f prev_u = Vector3f::UnitZ();
  for (size_t i = 0; i < n; ++i) {
    Vector3f t;
    if (closed) {
      t = pts[(i + 1) % n] - pts[(i + n - 1) % n];
    } else {
      t = pts[std::min(i + 1, n - 1)] - pts[i > 0 ? i - 1 : 0];
    }
    if (t.norm() < 1e-9f) t = Vector3f::UnitX();
    t.normalize();
    Vector3f u = prev_u - prev_u.dot(t) * t;  // parallel transport of the frame
    if (u.norm() < 1e-4f) u = (std::abs(t.z()) < 0.9f ? Vector3f::UnitZ() : Vector3f::UnitX()).cross(t).cross(t);
    u.normalize();
    prev_u = u;
    const Vector3f w = t.cross(u);
    const uint32_t base = g.count();
    for (int k = 0; k < sides; ++k) {
      const float a = 2.0f * static_cast<float>(M_PI) * k / sides;
      const Vector3f nrm = std::cos(a) * u + std::sin(a) * w;
      g.Add(pts[i] + radius * nrm, nrm, colors[i]);
    }
    const bool link = i + 1 < n || closed;
    if (!link) continue;
    const uint32_t next = (i + 1 < n) ? base + sides : g.count() - static_cast<uint32_t>(n) * sides;
    for (int k = 0; k < sides; ++k) {
      const uint32_t a = base + k, b = base + (k + 1) % sides;
      const uint32_t c = next + (k + 1) % sides, d = next + k;
      g.idx.insert(g.idx.end(), {a, b, c, a, c, d});
    }
  }
}

}  // namespace

const char* ToString(View v) { return v == View::kInertial ? "inertial" : "relative"; }

CameraPreset ParseCamera(const std::string& s) {
  if (s == "auto") return CameraPreset::kAuto;
  if (s == "chase") return CameraPreset::kChase;
  if (s == "top") return CameraPreset::kTop;
  if (s == "side") return CameraPreset::kSide;
  throw std::invalid_argument("unknown camera \"" + s + "\" (use auto, chase, top or side)");
}

struct FrameRenderer::Impl {
  const RunData& run;
  View view;
  RenderOptions opt;
  Framebuffer fbo;
  ShaderProgram program{"scene", kVs, kFs};
  VertexBuffer mesh_buf{{3, 3, 4}};
  VertexBuffer dyn{{3, 3, 4}};       // per-frame lit triangles (trails, rings)
  VertexBuffer lines{{3, 3, 4}};     // per-frame unlit lines
  VertexBuffer static_lines{{3, 3, 4}};  // grid and axes
  VertexBuffer shadow_buf{{3, 3, 4}};  // the mesh's roughly horizontal triangles
  GlyphAtlas atlas_small, atlas_large;
  std::unique_ptr<TextRenderer> text_small, text_large;
  std::vector<Vector3f> colors;  // per UAV
  OverlayColors palette;         // text, grid, axes and shadows for the background
  std::vector<size_t> legend_order;  // indices into run.uavs, the leader first
  // Display mapping and framing.
  Vector3d center = Vector3d::Zero();
  double k_stretch = 1;
  double scale_mesh = 1;
  Vector3f box_lo, box_hi;  // display coordinates
  Vector3d real_lo, real_hi;  // the same box in real metres of this view
  float floor_z = 0;
  double grid_step_x = 1, grid_step_y = 1, grid_step_z = 1;
  float tube_radius = 0.1f;
  double formation_radius = 10.0;  // largest slot offset, m
  std::vector<OverlayItem> overlay_items;  // the last frame's overlay

  Impl(const RunData& r, const MeshData& mesh, View v, const RenderOptions& o)
      : run(r), view(v), opt(o), fbo(o.width, o.height, o.msaa_samples) {
    // Colours: leader near black, followers by order of appearance.
    colors = UavColors(run, o.background);
    palette = OverlayColorsOn(o.background);
    // The legend lists the leader first, then the followers in file order.
    legend_order.push_back(static_cast<size_t>(run.leader_index()));
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      if (i != legend_order.front()) legend_order.push_back(i);
    }
    // Mesh (static).
    Geometry g;
    for (size_t i = 0; i < mesh.positions.size(); ++i) g.Add(mesh.positions[i], mesh.normals[i], Vector4f(1, 1, 1, 1));
    g.idx = mesh.indices;
    mesh_buf.Upload(g.v, g.idx);
    // The shadow needs only the triangles facing up in body axes: half the
    // work, and no double-darkened overlaps.
    Geometry sg;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const Vector3f& a = mesh.positions[mesh.indices[t]];
      const Vector3f n = (mesh.positions[mesh.indices[t + 1]] - a).cross(mesh.positions[mesh.indices[t + 2]] - a);
      if (std::abs(n.z()) < 0.3f * n.norm()) continue;
      for (int k = 0; k < 3; ++k) sg.Add(mesh.positions[mesh.indices[t + k]], Vector3f::UnitZ(), Vector4f(1, 1, 1, 1));
    }
    shadow_buf.Upload(sg.v);
    const int small = std::max(10, o.height / 50), large = std::max(12, o.height / 34);
    atlas_small = BuildGlyphAtlas(DefaultFontPath(), small);
    atlas_large = BuildGlyphAtlas(DefaultFontPath(), large);
    text_small = std::make_unique<TextRenderer>(atlas_small);
    text_large = std::make_unique<TextRenderer>(atlas_large);
    Frame();
  }

  // Real coordinates of a sample in this view (m): inertial, or relative to
  // the frame moving at the cruise velocity.
  Vector3d Real(const Vector3d& p, double t) const {
    return view == View::kInertial ? p : RelativePosition(run, p, t);
  }
  Vector3f Display(const Vector3d& real) const {
    const Vector3d d = real - center;
    return Vector3f(static_cast<float>(d.x()), static_cast<float>(k_stretch * d.y()), static_cast<float>(k_stretch * d.z()));
  }

  void Frame() {
    Vector3d lo(1e300, 1e300, 1e300), hi = -lo;
    for (const auto& u : run.uavs) {
      for (const auto& s : u.samples) {
        const Vector3d p = Real(s.position_m, s.t_s);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    if (view == View::kRelative && !run.slots_m.empty()) {
      // Include the final slots around the leader.
      const auto& l = run.uavs[run.leader_index()].samples.back();
      for (const auto& d : run.slots_m) {
        const Vector3d p = Real(l.position_m, l.t_s) + d;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    const Vector3d pad = (hi - lo).cwiseMax(Vector3d::Constant(10.0)) * 0.04;
    lo -= pad;
    hi += pad;
    center = 0.5 * (lo + hi);
    const Vector3d ext = hi - lo;
    const bool chase = opt.camera == CameraPreset::kChase;  // close up: true aspect, true size
    if (view == View::kInertial && !chase) {
      k_stretch = opt.stretch > 0 ? opt.stretch : std::max(1.0, std::round(0.22 * ext.x() / std::max(ext.y(), ext.z())));
    } else {
      k_stretch = opt.stretch > 0 ? opt.stretch : 1.0;
    }
    const double extent = std::max({ext.x(), k_stretch * ext.y(), k_stretch * ext.z()});
    const double fraction = view == View::kInertial ? 0.045 : 0.07;  // aircraft length / scene extent
    scale_mesh = opt.mesh_scale > 0 ? opt.mesh_scale
                 : chase           ? 1.0
                                   : std::max(1.0, std::round(fraction * extent / run.length_m));
    if (opt.mesh_scale <= 0 && view == View::kRelative && !run.slots_m.empty()) {
      // In the relative view neighbours in the target shape must not overlap:
      // the span stays below 60 % of the closest pair of slots (the leader at 0).
      double spacing = 1e300;
      for (size_t i = 0; i < run.slots_m.size(); ++i) {
        spacing = std::min(spacing, run.slots_m[i].norm());
        for (size_t j = i + 1; j < run.slots_m.size(); ++j) spacing = std::min(spacing, (run.slots_m[i] - run.slots_m[j]).norm());
      }
      scale_mesh = std::min(scale_mesh, std::max(1.0, std::floor(0.6 * spacing / (2 * run.semi_span_m))));
    }
    formation_radius = 10.0;
    for (const auto& d : run.slots_m) formation_radius = std::max(formation_radius, d.norm());
    tube_radius = static_cast<float>(chase ? 0.004 * formation_radius : 0.0018 * extent);
    box_lo = Display(lo);
    box_hi = Display(hi);
    floor_z = box_lo.z() - 0.08f * static_cast<float>(extent);
    grid_step_x = NiceStep(ext.x(), 8);
    grid_step_y = NiceStep(ext.y(), view == View::kInertial ? 4 : 6);
    grid_step_z = NiceStep(ext.z(), 4);
    real_lo = lo;
    real_hi = hi;
    if (opt.mesh_scale <= 0 && !chase) CapScaleBySeparationOnScreen();
    BuildStaticLines(lo, hi);
  }

  // The automatic scale makes aircraft visible across the whole flight; in a
  // dense formation that draws neighbours into one another. Cap it so that an
  // aircraft's drawn length is at most 2.5 times the median distance on the
  // screen from a UAV to its nearest neighbour at the end of the run (the
  // cameras other than the chase camera do not move). Measured at 1280 x 720:
  // the paper's hexagon has a median of 12.8 true-size lengths, so its x30
  // stays; the 8 x 8 grid of swarm_64 has 6.5, so x49 (one block of colour)
  // becomes x16 and the grid shows.
  void CapScaleBySeparationOnScreen() {
    if (run.uavs.size() < 2) return;
    const std::vector<TrackSample> end = SamplesAt(run.t_end_s);
    const Camera cam = MakeCamera(run.t_end_s, end);
    const int W = opt.width, H = opt.height;
    std::vector<Eigen::Vector2f> px;
    Vector3f centroid = Vector3f::Zero();
    for (const TrackSample& s : end) {
      const Vector3f d = Display(Real(s.position_m, run.t_end_s));
      centroid += d;
      Eigen::Vector2f p;
      if (Project(cam.view_proj, d, W, H, p)) px.push_back(p);
    }
    if (px.size() < 2) return;
    centroid /= static_cast<float>(end.size());
    std::vector<float> nearest(px.size(), 1e30f);
    for (size_t i = 0; i < px.size(); ++i) {
      for (size_t j = 0; j < px.size(); ++j) {
        if (i != j) nearest[i] = std::min(nearest[i], (px[i] - px[j]).norm());
      }
    }
    std::sort(nearest.begin(), nearest.end());
    const float median_nearest = nearest[nearest.size() / 2];
    // Drawn length of a true-size aircraft along x at the formation's centre.
    Eigen::Vector2f a, b;
    if (!Project(cam.view_proj, centroid, W, H, a) ||
        !Project(cam.view_proj, centroid + Vector3f(static_cast<float>(run.length_m), 0, 0), W, H, b)) {
      return;
    }
    const float length_px = (b - a).norm();
    if (!(length_px > 0)) return;
    scale_mesh = std::min(scale_mesh, std::max(1.0, std::floor(2.5 * median_nearest / length_px)));
  }

  void BuildStaticLines(const Vector3d& lo, const Vector3d& hi) {
    Geometry g;
    const Vector4f grid(palette.grid.x(), palette.grid.y(), palette.grid.z(), 1.0f);
    const Vector4f axis(palette.axis.x(), palette.axis.y(), palette.axis.z(), 1.0f);
    auto line = [&](const Vector3f& a, const Vector3f& b, const Vector4f& c) {
      g.Add(a, Vector3f::Zero(), c);
      g.Add(b, Vector3f::Zero(), c);
    };
    const double x0 = std::ceil(lo.x() / grid_step_x) * grid_step_x, y0 = std::ceil(lo.y() / grid_step_y) * grid_step_y;
    for (double x = x0; x <= hi.x(); x += grid_step_x) {
      Vector3f a = Display({x, lo.y(), 0}), b = Display({x, hi.y(), 0});
      a.z() = b.z() = floor_z;
      line(a, b, grid);
    }
    for (double y = y0; y <= hi.y(); y += grid_step_y) {
      Vector3f a = Display({lo.x(), y, 0}), b = Display({hi.x(), y, 0});
      a.z() = b.z() = floor_z;
      line(a, b, grid);
    }
    // Axes: x along the front edge, y along the left edge, z up the back-left corner.
    Vector3f o = Display({lo.x(), lo.y(), 0});
    o.z() = floor_z;
    Vector3f xe = Display({hi.x(), lo.y(), 0});
    xe.z() = floor_z;
    Vector3f ye = Display({lo.x(), hi.y(), 0});
    ye.z() = floor_z;
    Vector3f zb = Display({lo.x(), hi.y(), 0});
    zb.z() = floor_z;
    Vector3f zt = Display({lo.x(), hi.y(), hi.z()});
    line(o, xe, axis);
    line(o, ye, axis);
    line(zb, zt, axis);
    static_lines.Upload(g.v);
  }

  struct Camera {
    Matrix4f view_proj;
    Vector3f eye;
  };

  // Every UAV's sample at time t, in the order of run.uavs.
  std::vector<TrackSample> SamplesAt(double t) const {
    std::vector<TrackSample> now;
    now.reserve(run.uavs.size());
    for (const auto& u : run.uavs) now.push_back(SampleAt(u, t));
    return now;
  }

  // now: SamplesAt(t); the chase camera follows it, the others do not move.
  Camera MakeCamera(double t, const std::vector<TrackSample>& now) const {
    const float aspect = static_cast<float>(opt.width) / opt.height;
    const float fov = 22.0f * static_cast<float>(M_PI) / 180.0f;
    const Vector3f c = 0.5f * (box_lo + box_hi);
    Vector3f half = 0.5f * (box_hi - box_lo);
    half.z() = std::max(half.z(), 0.5f * (box_hi.z() - floor_z));
    const float radius = half.norm();
    Vector3f dir;  // from target to eye
    Vector3f up = Vector3f::UnitZ();
    Vector3f target = c;
    float dist = 0;
    switch (opt.camera) {
      case CameraPreset::kTop:
        dir = Vector3f(0, -0.001f, 1).normalized();
        up = Vector3f::UnitY();
        dist = std::max(half.x() / aspect, half.y()) / std::tan(fov / 2) * 1.08f + half.z();
        break;
      case CameraPreset::kSide:
        dir = Vector3f(0, -1, 0);
        dist = std::max(half.x() / aspect, half.z()) / std::tan(fov / 2) * 1.08f + half.y();
        break;
      case CameraPreset::kChase: {
        const TrackSample& s = now[run.leader_index()];
        const Vector3f fwd = view == View::kInertial
                                 ? Vector3f(static_cast<float>(std::cos(s.psi_rad)), static_cast<float>(std::sin(s.psi_rad)), 0)
                                 : Vector3f(1, 0, 0);
        // Behind, above and to the right of the formation, far enough back
        // that every UAV at time t fits in the view: span is at least twice
        // the largest slot offset, and more while the UAVs are spread wider
        // than the target shape (early in a reconfiguration).
        std::vector<Vector3f> at;
        Vector3f centre = Vector3f::Zero();
        for (const TrackSample& su : now) {
          at.push_back(Display(Real(su.position_m, t)));
          centre += at.back();
        }
        centre /= static_cast<float>(at.size());
        float spread = 0;
        for (const auto& q : at) spread = std::max(spread, (q - centre).norm());
        spread += static_cast<float>(run.length_m);
        // The eye sits about 1.05 span from the target (the offsets below); at
        // the chase camera's 48 deg field of view a sphere of radius R fits
        // at a distance R / tan(24 deg), with 20 % to spare.
        const float fit = 1.2f * spread / std::tan(fov * 1.1f) / 1.05f;
        const float span = std::max(static_cast<float>(2.0 * formation_radius * std::max(1.0, scale_mesh)), fit);
        const Vector3f p = centre;  // the leader alone when it flies alone
        target = p + 0.1f * span * fwd;
        const Vector3f right(fwd.y(), -fwd.x(), 0);
        const Vector3f eye = p - 0.85f * span * fwd + 0.32f * span * Vector3f::UnitZ() + 0.3f * span * right;
        const Matrix4f proj = Perspective(fov * 2.2f, aspect, 0.01f * span, 40.0f * span + 4 * radius);
        return {proj * LookAt(eye, target, up), eye};
      }
      case CameraPreset::kAuto:
      default: {
        const float az = -62.0f * static_cast<float>(M_PI) / 180, el = 32.0f * static_cast<float>(M_PI) / 180;
        dir = Vector3f(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        // Fit the box's corners in both directions of the frustum.
        const Vector3f fwd = -dir;
        const Vector3f right = fwd.cross(up).normalized(), cam_up = right.cross(fwd);
        float need = 0;
        for (int i = 0; i < 8; ++i) {
          const Vector3f corner((i & 1) ? box_hi.x() : box_lo.x(), (i & 2) ? box_hi.y() : box_lo.y(),
                                (i & 4) ? box_hi.z() : floor_z);
          const Vector3f d = corner - c;
          const float depth = d.dot(fwd);
          need = std::max(need, std::abs(d.dot(right)) / (std::tan(fov / 2) * aspect) - depth);
          need = std::max(need, std::abs(d.dot(cam_up)) / std::tan(fov / 2) - depth);
        }
        dist = need * 1.06f;
        break;
      }
    }
    const Vector3f eye = target + dist * dir;
    const Matrix4f proj = Perspective(fov, aspect, std::max(0.01f * dist, dist - 3 * radius), dist + 3 * radius);
    return {proj * LookAt(eye, target, up), eye};
  }

  static bool Project(const Matrix4f& vp, const Vector3f& p, int w, int h, Eigen::Vector2f& px) {
    const Vector4f c = vp * Vector4f(p.x(), p.y(), p.z(), 1.0f);
    if (c.w() <= 0) return false;
    px = {(c.x() / c.w() * 0.5f + 0.5f) * w, (0.5f - c.y() / c.w() * 0.5f) * h};
    return px.x() > -50 && px.x() < w + 50 && px.y() > -50 && px.y() < h + 50;
  }

  Matrix4f Pose(const TrackSample& s, double t) const {
    const Vector3f p = Display(Real(s.position_m, t));
    const Eigen::Matrix3f R = AttitudeMatrix(s.psi_rad, s.gamma_rad + s.alpha_rad, s.sigma_rad);
    Matrix4f m = Matrix4f::Identity();
    m.block<3, 3>(0, 0) = R * static_cast<float>(scale_mesh);
    m.block<3, 1>(0, 3) = p;
    return m;
  }

  void SetModel(const Matrix4f& m) {
    const GlApi& gl = Gl();
    gl.UniformMatrix4fv(program.Uniform("model"), 1, GL_FALSE, m.data());
    const Eigen::Matrix3f nm = m.block<3, 3>(0, 0).inverse().transpose();
    gl.UniformMatrix3fv(program.Uniform("normal_matrix"), 1, GL_FALSE, nm.data());
  }
  void SetTint(const Vector4f& c, bool unlit) {
    Gl().Uniform4fv(program.Uniform("tint"), 1, c.data());
    Gl().Uniform1i(program.Uniform("unlit"), unlit ? 1 : 0);
  }

  void Draw(double t) {
    const GlApi& gl = Gl();
    fbo.Bind();
    gl.ClearColor(opt.background.x(), opt.background.y(), opt.background.z(), 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LEQUAL);
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    const std::vector<TrackSample> now = SamplesAt(t);
    const Camera cam = MakeCamera(t, now);
    program.Use();
    gl.UniformMatrix4fv(program.Uniform("view_proj"), 1, GL_FALSE, cam.view_proj.data());
    const Vector3f light(0.35f, -0.45f, 1.0f);
    gl.Uniform3fv(program.Uniform("light_dir"), 1, light.data());
    gl.Uniform3fv(program.Uniform("eye"), 1, cam.eye.data());

    // Grid and axes.
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    static_lines.Draw(GL_LINES);

    // Shadows on the floor and drop lines: the contact cue.
    gl.DepthMask(GL_FALSE);
    Matrix4f flatten = Matrix4f::Identity();
    flatten(2, 2) = 0;
    flatten(2, 3) = floor_z + 0.002f * (box_hi.z() - box_lo.z());
    SetTint(Vector4f(palette.shadow.x(), palette.shadow.y(), palette.shadow.z(), palette.shadow_alpha), true);
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      SetModel(flatten * Pose(now[i], t));
      shadow_buf.Draw(GL_TRIANGLES);
    }
    Geometry lg;
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      const Vector3f p = Display(Real(now[i].position_m, t));
      const Vector4f c(colors[i].x(), colors[i].y(), colors[i].z(), 0.35f);
      lg.Add(p, Vector3f::Zero(), c);
      lg.Add(Vector3f(p.x(), p.y(), floor_z), Vector3f::Zero(), c);
    }
    lines.Upload(lg.v);
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    lines.Draw(GL_LINES);
    gl.DepthMask(GL_TRUE);

    // Aircraft.
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      SetModel(Pose(now[i], t));
      const Vector3f c = colors[i];
      SetTint(Vector4f(0.2f + 0.8f * c.x(), 0.2f + 0.8f * c.y(), 0.2f + 0.8f * c.z(), 1.0f), false);
      mesh_buf.Draw(GL_TRIANGLES);
    }

    // Trails and slot rings (lit tubes, translucent, drawn last).
    Geometry tg;
    const double trail = opt.trail_s > 0 ? opt.trail_s : (t - run.t_begin_s);
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      const auto& s = run.uavs[i].samples;
      std::vector<Vector3f> pts;
      std::vector<Vector4f> cols;
      const double t0 = t - trail;
      // At most about 160 points per trail.
      const size_t stride = std::max<size_t>(1, s.size() / 160);
      auto push = [&](const Vector3d& pos, double ts) {
        const double age = std::clamp((t - ts) / std::max(trail, 1e-6), 0.0, 1.0);
        const float a = static_cast<float>(0.95 - 0.8 * age);
        pts.push_back(Display(Real(pos, ts)));
        cols.emplace_back(colors[i].x(), colors[i].y(), colors[i].z(), a);
      };
      for (size_t k = 0; k < s.size() && s[k].t_s < t; k += stride) {
        if (s[k].t_s >= t0) push(s[k].position_m, s[k].t_s);
      }
      push(now[i].position_m, t);
      const float r = run.uavs[i].leader ? 1.5f * tube_radius : tube_radius;
      Tube(tg, pts, cols, r, false);
    }
    if (view == View::kRelative && !run.slots_m.empty()) {
      const int li = run.leader_index();
      const Vector3d lp = Real(now[li].position_m, t);
      const float ring_r = static_cast<float>(std::max(1.2 * scale_mesh * run.semi_span_m, 2.5));
      for (size_t i = 0; i < run.uavs.size(); ++i) {
        const int slot = run.uavs[i].slot;
        if (run.uavs[i].leader || slot < 1 || slot > static_cast<int>(run.slots_m.size())) continue;
        const Vector3f c = Display(lp + run.slots_m[slot - 1]);
        std::vector<Vector3f> ring;
        std::vector<Vector4f> rc;
        for (int k = 0; k < 40; ++k) {
          const float a = 2.0f * static_cast<float>(M_PI) * k / 40;
          ring.push_back(c + ring_r * Vector3f(std::cos(a), std::sin(a), 0));
          rc.emplace_back(colors[i].x(), colors[i].y(), colors[i].z(), 0.9f);
        }
        Tube(tg, ring, rc, 0.6f * tube_radius, true);
      }
    }
    dyn.Upload(tg.v, tg.idx);
    gl.DepthMask(GL_FALSE);
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), false);
    dyn.Draw(GL_TRIANGLES);
    gl.DepthMask(GL_TRUE);

    if (opt.overlay) DrawOverlay(cam, t);
  }

  void DrawOverlay(const Camera& cam, double t) {
    const GlApi& gl = Gl();
    gl.Disable(GL_DEPTH_TEST);
    const int W = opt.width, H = opt.height;
    const Vector4f ink(palette.ink.x(), palette.ink.y(), palette.ink.z(), 1.0f);
    const Vector4f faint(palette.faint.x(), palette.faint.y(), palette.faint.z(), 1.0f);
    TextRenderer& ts = *text_small;
    TextRenderer& tl = *text_large;
    const float m = 0.02f * H;
    const float lh = static_cast<float>(atlas_small.line_height);

    // Required text first, each box reserved; then the tick labels, each left
    // out where it would leave the image or touch a reserved box.
    LabelLayout layout(W, H, 0.3f * lh);
    overlay_items.clear();
    OverlayKind kind = OverlayKind::kTitle;
    auto put = [&](TextRenderer& r, const std::string& s, float x, float y, const Vector4f& c, float align) {
      r.Add(s, x, y, c, align);
      layout.Reserve(TextRect(r.atlas(), s, x, y, align));
      overlay_items.push_back({kind, s, layout.placed().back()});
    };

    // Title, time and w.
    const std::string title = run.scene + (view == View::kInertial ? "  \xC2\xB7  inertial frame" : "  \xC2\xB7  relative-motion frame");
    char buf[160];
    std::snprintf(buf, sizeof buf, "t = %6.2f s", t);
    const bool roomy = atlas_large.Measure(title) + atlas_large.Measure(buf) + 4 * m < W;
    put(roomy ? tl : ts, title, m, m + atlas_large.ascender, ink, 0.0f);
    kind = OverlayKind::kTime;
    put(tl, buf, W - m, m + atlas_large.ascender, ink, 1.0f);
    if (!run.w_t_s.empty()) {
      kind = OverlayKind::kW;
      const Vector3d w = WAt(run, t);
      std::snprintf(buf, sizeof buf, "w = [%.2f, %.2f, %.2f] m\xC2\xB2", w.x(), w.y(), w.z());
      put(ts, buf, W - m, m + atlas_large.line_height + atlas_small.ascender + 4, ink, 1.0f);
      if (run.t_converged_s && t >= *run.t_converged_s) {
        kind = OverlayKind::kConverged;
        std::snprintf(buf, sizeof buf, "converged (max w <= %g m\xC2\xB2) at t = %.2f s", run.converged_w_m2, *run.t_converged_s);
        put(ts, buf, W - m, m + atlas_large.line_height + atlas_small.ascender + 6 + lh, faint, 1.0f);
      }
    }
    // Scale notes.
    std::string note;
    if (view == View::kInertial && k_stretch != 1.0) {
      std::snprintf(buf, sizeof buf, "y and z stretched \xC3\x97%g;  ", k_stretch);
      note += buf;
    }
    if (view == View::kRelative) {
      const Vector3d& v = run.relative_velocity_mps;
      std::snprintf(buf, sizeof buf, "frame moves at [%.2f, %.2f, %.2f] m/s;  ", v.x(), v.y(), v.z());
      note += buf;
    }
    std::snprintf(buf, sizeof buf, "aircraft drawn \xC3\x97%g", scale_mesh);
    note += buf;
    kind = OverlayKind::kNote;
    put(ts, note, W - m, H - m, faint, 1.0f);

    // Pixel-space quads (the note's backing, the legend's swatches), drawn
    // below with an orthographic matrix before the text.
    Geometry sw;
    auto quad = [&](float x0, float y0, float x1, float y1, const Vector4f& c) {
      for (const auto& p : {Vector3f(x0, y0, 0), Vector3f(x1, y0, 0), Vector3f(x1, y1, 0), Vector3f(x0, y0, 0),
                            Vector3f(x1, y1, 0), Vector3f(x0, y1, 0)}) {
        sw.Add(p, Vector3f::Zero(), c);
      }
    };
    {
      // The note sits in the scene's corner, where axes and grid lines pass:
      // a backing in the background colour keeps it legible.
      const PixelRect r = TextRect(ts.atlas(), note, W - m, H - m, 1.0f);
      quad(r.x0 - 4, r.y0 - 2, r.x1 + 4, r.y1 + 2, Vector4f(opt.background.x(), opt.background.y(), opt.background.z(), 0.85f));
    }

    // Legend: swatch, id, role/slot.
    float y = m + atlas_large.line_height + 10;
    const float sx = m, box = 0.8f * lh;
    for (size_t row = 0; row < legend_order.size() && row < 24; ++row) {
      const size_t i = legend_order[row];
      const auto& u = run.uavs[i];
      const Vector4f c(colors[i].x(), colors[i].y(), colors[i].z(), 1.0f);
      const float y0 = y + 0.15f * lh, y1 = y0 + box;
      quad(sx, y0, sx + box, y1, c);
      layout.Reserve({sx, y0, sx + box, y1});
      overlay_items.push_back({OverlayKind::kSwatch, "", layout.placed().back()});
      kind = OverlayKind::kLegend;
      std::snprintf(buf, sizeof buf, "%s  %s", u.id.c_str(), u.leader ? "leader" : ("slot " + std::to_string(u.slot)).c_str());
      put(ts, buf, sx + box + 8, y + atlas_small.ascender, ink, 0.0f);
      y += lh * 1.05f;
    }
    if (run.uavs.size() > 24) {
      kind = OverlayKind::kLegend;
      std::snprintf(buf, sizeof buf, "... %zu UAVs in all", run.uavs.size());
      put(ts, buf, sx, y + atlas_small.ascender, faint, 0.0f);
    }

    // Axes (real metres): names reserved, then the tick labels that fit.
    // Ticks run along the front edge (x), the left edge (y) and the
    // back-left corner (z).
    const Vector3d& lo = real_lo;
    const Vector3d& hi = real_hi;
    const double steps[3] = {grid_step_x, grid_step_y, grid_step_z};
    const char* names[3] = {"x (m)", "y (m)", "z (m)"};
    auto axis_base = [&](int a) { return Vector3d(lo.x(), a == 2 ? hi.y() : lo.y(), 0); };
    Eigen::Vector2f px;
    for (int a = 0; a < 3; ++a) {
      Vector3d q = axis_base(a);
      // x: halfway between the two ticks around the axis' middle, so that
      // the name sits in a gap of the tick labels below it; y: the middle
      // (its name stands off to the left of the tick labels); z: the top.
      const double mid = 0.5 * (lo[a] + hi[a]);
      const double gap = (std::floor(mid / steps[a]) + 0.5) * steps[a];
      q[a] = a == 2 ? hi.z() : (a == 0 && gap >= lo[a] && gap <= hi[a] ? gap : mid);
      Vector3f d = Display(q);
      if (a != 2) d.z() = floor_z;
      if (Project(cam.view_proj, d, W, H, px)) {
        kind = OverlayKind::kAxisName;
        put(ts, names[a], px.x() + (a == 1 ? -3.2f * lh : (a == 2 ? -8.0f : 0.0f)), px.y() + (a == 2 ? -0.6f * lh : 2.3f * lh),
            ink, a == 0 ? 0.5f : 1.0f);
      }
    }
    for (int a = 0; a < 3; ++a) {
      const double st = steps[a];
      for (double v = std::ceil(lo[a] / st) * st; v <= hi[a] + 1e-9; v += st) {
        Vector3d q = axis_base(a);
        q[a] = v;
        Vector3f d = Display(q);
        if (a != 2) d.z() = floor_z;
        if (!Project(cam.view_proj, d, W, H, px)) continue;
        const float dx = a == 2 ? -8.0f : 0.0f, dy = a == 2 ? 0.35f * lh : (a == 0 ? 1.1f * lh : 0.9f * lh);
        const std::string label = FormatTick(v, st);
        const float align = a == 0 ? 0.5f : 1.0f;
        if (layout.TryPlace(TextRect(ts.atlas(), label, px.x() + dx, px.y() + dy, align))) {
          ts.Add(label, px.x() + dx, px.y() + dy, faint, align);
          overlay_items.push_back({OverlayKind::kTick, label, layout.placed().back()});
        }
      }
    }

    Matrix4f ortho = Matrix4f::Identity();
    ortho(0, 0) = 2.0f / W;
    ortho(0, 3) = -1;
    ortho(1, 1) = -2.0f / H;
    ortho(1, 3) = 1;
    program.Use();
    gl.UniformMatrix4fv(program.Uniform("view_proj"), 1, GL_FALSE, ortho.data());
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    lines.Upload(sw.v);
    lines.Draw(GL_TRIANGLES);
    ts.Flush(W, H);
    tl.Flush(W, H);
    gl.Enable(GL_DEPTH_TEST);
  }
};

FrameRenderer::FrameRenderer(const RunData& run, const MeshData& mesh, View view, const RenderOptions& options)
    : impl_(std::make_unique<Impl>(run, mesh, view, options)) {}
FrameRenderer::~FrameRenderer() = default;

double FrameRenderer::mesh_scale() const { return impl_->scale_mesh; }
double FrameRenderer::stretch() const { return impl_->k_stretch; }
int FrameRenderer::msaa_samples() const { return impl_->fbo.samples(); }
const std::vector<OverlayItem>& FrameRenderer::overlay_items() const { return impl_->overlay_items; }

void FrameRenderer::Render(double t, RgbImage& img) {
  const auto t0 = Clock::now();
  impl_->Draw(t);
  Gl().Finish();
  const auto t1 = Clock::now();
  img.width = impl_->opt.width;
  img.height = impl_->opt.height;
  impl_->fbo.ReadRgb(img.rgb);
  const auto t2 = Clock::now();
  timings_.draw_s += std::chrono::duration<double>(t1 - t0).count();
  timings_.readback_s += std::chrono::duration<double>(t2 - t1).count();
  ++timings_.frames;
}

}  // namespace uavform::render
