#include "render/frame_renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "image/palette.hpp"
#include "io/bad_input.hpp"
#include "render/gl_objects.hpp"
#include "render/overlay_colors.hpp"
#include "render/pose.hpp"
#include "render/text.hpp"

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

Matrix4f Orthographic(float half_w, float half_h, float n, float f) {
  Matrix4f m = Matrix4f::Identity();
  m(0, 0) = 1.0f / half_w;
  m(1, 1) = 1.0f / half_h;
  m(2, 2) = -2.0f / (f - n);
  m(2, 3) = -(f + n) / (f - n);
  return m;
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

// The convex hull of points, counter-clockwise (Andrew's monotone chain).
std::vector<Eigen::Vector2f> ConvexHull(std::vector<Eigen::Vector2f> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2f> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// True if a convex polygon and a rectangle intersect (separating axes: the
// rectangle's two and each edge's normal).
bool ConvexOverlapsRect(const std::vector<Eigen::Vector2f>& hull, const PixelRect& r) {
  if (hull.empty()) return false;
  const Eigen::Vector2f corners[4] = {{r.x0, r.y0}, {r.x1, r.y0}, {r.x1, r.y1}, {r.x0, r.y1}};
  std::vector<Eigen::Vector2f> axes{{1, 0}, {0, 1}};
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2f e = hull[(i + 1) % hull.size()] - hull[i];
    axes.emplace_back(-e.y(), e.x());
  }
  for (const Eigen::Vector2f& a : axes) {
    float h0 = 1e30f, h1 = -1e30f, r0 = 1e30f, r1 = -1e30f;
    for (const auto& p : hull) h0 = std::min(h0, a.dot(p)), h1 = std::max(h1, a.dot(p));
    for (const auto& p : corners) r0 = std::min(r0, a.dot(p)), r1 = std::max(r1, a.dot(p));
    if (h1 < r0 || r1 < h0) return false;
  }
  return true;
}

}  // namespace


CameraPreset ParseCamera(const std::string& s) {
  if (s == "auto") return CameraPreset::kAuto;
  if (s == "chase") return CameraPreset::kChase;
  if (s == "top") return CameraPreset::kTop;
  if (s == "side") return CameraPreset::kSide;
  throw BadInput("unknown camera \"" + s + "\" (use auto, chase, top or side)");
}

// The renderer's state for one run and view: GL objects, the frames'
// mappings (view_frames.hpp) and the overlay laid out once.
struct FrameRenderer::Impl {
  const RunData& run;
  View view;
  RenderOptions opt;
  Framebuffer fbo;
  ShaderProgram program{"scene", kVs, kFs};
  VertexBuffer mesh_buf{{3, 3, 4}};
  VertexBuffer dyn{{3, 3, 4}};       // per-frame lit triangles (trails, rings, conflicts)
  VertexBuffer lines{{3, 3, 4}};     // per-frame unlit lines
  VertexBuffer static_lines{{3, 3, 4}};  // grid and axes
  VertexBuffer shadow_buf{{3, 3, 4}};  // the mesh's roughly horizontal triangles
  VertexBuffer overlay_quads{{3, 3, 4}};  // legend swatches and the note's backing, in pixels
  VertexBuffer frame_quads{{3, 3, 4}};  // per frame, in pixels: the wind arrow, the conflict labels' backings
  Geometry frame_geometry;             // what frame_quads gets
  GlyphAtlas atlas_small, atlas_large;
  std::unique_ptr<TextRenderer> text_small, text_large;
  std::vector<Vector3f> colors;  // per UAV
  OverlayColors palette;         // text, grid, axes and shadows for the background
  OverlayStyle style;
  // Frames: view -> track (cruise), track -> display (axes.display).
  CruiseFrame cruise;
  AxesBox axes;                  // the grid's box in track and display coordinates
  double scale_mesh = 1;
  Vector3f box_lo, box_hi;       // the box in display coordinates
  float tube_radius = 0.1f;
  double formation_radius = 10.0;  // largest slot offset, m
  // Overlay: laid out once; the axes are laid out per frame.
  OverlayPlan overlay;
  std::vector<OverlayItem> overlay_items;  // the last frame's overlay
  std::vector<ConflictOnScreen> conflicts_now;  // the last frame's conflicting pairs
  std::vector<PixelRect> scene_boxes;           // the last frame's aircraft and rings on the image
  Camera last_camera{Matrix4f::Identity(), Vector3f::Zero(), Vector3f::Zero()};
  PixelRect scene_rect;  // where the auto camera frames the box: the image, or beside the legend
  Vector3f mesh_lo = Vector3f::Zero(), mesh_hi = Vector3f::Zero();  // the mesh's bounding box, body axes

  Impl(const RunData& r, const MeshData& mesh, View v, const RenderOptions& o)
      : run(r), view(v), opt(o), fbo(o.width, o.height, o.msaa_samples),
        scene_rect{0, 0, static_cast<float>(o.width), static_cast<float>(o.height)} {
    // Colours: leader near black (near white on a dark background), followers by order of appearance.
    colors = image::UavColors(run.leader_flags(), o.background);
    palette = OverlayColorsOn(o.background);
    UploadMesh(mesh);
    MakeFonts();
    Frame();
    if (opt.overlay) {
      LayOutFixedOverlay();
      // The flight drawn smaller beside the legend may need larger aircraft
      // to stay visible (which the note states), which reach further out:
      // twice round.
      for (int round = 0; round < 2 && KeepTheSceneOffTheLegend(); ++round) {
        if (opt.mesh_scale > 0 || opt.camera == CameraPreset::kChase) break;
        const double before = scale_mesh;
        RaiseScaleToVisible();
        if (scale_mesh == before) break;
        LayOutFixedOverlay();
      }
    }
  }

  void UploadMesh(const MeshData& mesh) {
    Geometry g;
    for (size_t i = 0; i < mesh.positions.size(); ++i) g.Add(mesh.positions[i], mesh.normals[i], Vector4f(1, 1, 1, 1));
    if (!mesh.positions.empty()) mesh_lo = mesh_hi = mesh.positions[0];
    for (const Vector3f& p : mesh.positions) mesh_lo = mesh_lo.cwiseMin(p), mesh_hi = mesh_hi.cwiseMax(p);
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
  }

  // Text follows the smaller of the height and the height of a 16:9 frame
  // of the same width in a landscape frame, and the width in a portrait
  // one: a frame turned on its side keeps its text size (1080 x 1920 reads
  // as 1920 x 1080), and a wide strip does not get text taller than its width allows.
  void MakeFonts() {
    const int base = opt.width >= opt.height ? std::min(opt.height, opt.width * 9 / 16) : opt.width;
    atlas_small = BuildGlyphAtlas(DefaultFontPath(), std::max(10, base / 50));
    atlas_large = BuildGlyphAtlas(DefaultFontPath(), std::max(12, base / 34));
    text_small = std::make_unique<TextRenderer>(atlas_small);
    text_large = std::make_unique<TextRenderer>(atlas_large);
    style.small_font = &atlas_small;
    style.large_font = &atlas_large;
    style.margin_px = 0.02f * static_cast<float>(base);
    style.ink = {palette.ink.x(), palette.ink.y(), palette.ink.z(), 1.0f};
    style.faint = {palette.faint.x(), palette.faint.y(), palette.faint.z(), 1.0f};
    style.conflict = {palette.conflict_text.x(), palette.conflict_text.y(), palette.conflict_text.z(), 1.0f};
    style.background = opt.background;
  }

  // A sample's position in the view frame (m): inertial, or relative to the
  // frame moving at the cruise velocity.
  Vector3d ViewPoint(const Vector3d& inertial_m, double t) const {
    return view == View::kInertial ? inertial_m : RelativePosition(run, inertial_m, t);
  }
  Vector3f DisplayFromTrack(const Vector3d& track_m) const { return axes.display.DisplayFromTrack(track_m); }
  Vector3f DisplayFromView(const Vector3d& view_m) const { return DisplayFromTrack(cruise.TrackFromView(view_m)); }
  // An inertial position at time t, as drawn.
  Vector3f DisplayAt(const Vector3d& inertial_m, double t) const { return DisplayFromView(ViewPoint(inertial_m, t)); }

  // The box every sample (and, in the relative view, every final slot)
  // lies in, track coordinates, padded by 4 % of its size (at least 0.4 m).
  std::pair<Vector3d, Vector3d> TrackBox() const {
    Vector3d lo(1e300, 1e300, 1e300), hi = -lo;
    auto take = [&](const Vector3d& view_m) {
      const Vector3d p = cruise.TrackFromView(view_m);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    };
    for (const auto& u : run.uavs) {
      for (const auto& s : u.samples) take(ViewPoint(s.position_m, s.t_s));
    }
    if (view == View::kRelative && !run.slots_m.empty()) {
      const auto& l = run.uavs[run.leader_index()].samples.back();
      for (const auto& d : run.slots_m) take(ViewPoint(l.position_m, l.t_s) + d);
    }
    const Vector3d pad = (hi - lo).cwiseMax(Vector3d::Constant(10.0)) * 0.04;
    return {lo - pad, hi + pad};
  }

  // The cross-track and vertical stretch: asked for, or automatic in the
  // inertial view (the formation visible along a long flight, whatever the
  // heading), or true aspect.
  double Stretch(const Vector3d& ext) const {
    if (opt.stretch > 0) return opt.stretch;
    if (view == View::kInertial && opt.camera != CameraPreset::kChase) {
      return std::max(1.0, std::round(0.22 * ext.x() / std::max(ext.y(), ext.z())));
    }
    return 1.0;
  }

  // The aircraft's visibility scale before the camera is known: asked for,
  // 1 for the chase camera (true size, close up), or a fraction of the
  // scene's extent, which FitScaleToNeighboursAndScreen then bounds.
  double MeshScale(double extent) const {
    if (opt.mesh_scale > 0) return opt.mesh_scale;
    if (opt.camera == CameraPreset::kChase) return 1.0;
    const double fraction = view == View::kInertial ? 0.045 : 0.07;  // aircraft length / scene extent
    return std::max(1.0, std::round(fraction * extent / run.length_m));
  }

  // The frames' mappings, the box, the scales and the grid.
  void Frame() {
    cruise = MakeCruiseFrame(run);
    const auto [lo, hi] = TrackBox();
    const Vector3d ext = hi - lo;
    const bool chase = opt.camera == CameraPreset::kChase;
    axes.cruise = cruise;
    axes.lo_track_m = lo;
    axes.hi_track_m = hi;
    axes.display.center_track_m = 0.5 * (lo + hi);
    axes.display.stretch = Stretch(ext);
    const double k = axes.display.stretch;
    const double extent = std::max({ext.x(), k * ext.y(), k * ext.z()});
    scale_mesh = MeshScale(extent);
    formation_radius = 10.0;
    for (const auto& d : run.slots_m) formation_radius = std::max(formation_radius, d.norm());
    tube_radius = static_cast<float>(chase ? 0.004 * formation_radius : 0.0018 * extent);
    box_lo = DisplayFromTrack(lo);
    box_hi = DisplayFromTrack(hi);
    axes.floor_z = box_lo.z() - 0.08f * static_cast<float>(extent);
    axes.grid_step_m[0] = NiceStep(ext.x(), 8);
    axes.grid_step_m[1] = NiceStep(ext.y(), k > 1 ? 4 : 6);  // a stretched axis gets fewer lines
    axes.grid_step_m[2] = NiceStep(ext.z(), 4);
    if (opt.mesh_scale <= 0 && !chase) FitScaleToNeighboursAndScreen();
    BuildStaticLines();
  }

  // The automatic scale (docs/rendering.md, "Aircraft scale"): at most the
  // fraction of the scene's extent; at most 80 % of the largest scale at
  // which no two aircraft of the run's end state overlap as drawn (the
  // drawn boxes of two aircraft along the track are apart when they are
  // apart along one display axis: |dx| >= s L, |dy| >= s S or |dz| >= s H,
  // with L, S, H the mesh's length, span and height and d the display
  // offset, stretch included); and at least the scale that draws an
  // aircraft 1.6 % of the image's larger side long (12 px at least) at the
  // formation's centre at the start, middle and end, which wins when the two disagree (a formation far
  // smaller than its flight). The chase camera and a scale asked for are
  // left alone.
  void FitScaleToNeighboursAndScreen() {
    const std::vector<TrackSample> end = SamplesAt(run.t_end_s);
    std::vector<Vector3f> at;
    for (const TrackSample& s : end) at.push_back(DisplayAt(s.position_m, run.t_end_s));
    const Vector3f size = (mesh_hi - mesh_lo).cwiseMax(Vector3f::Constant(1e-3f));
    double apart = 1e300;
    for (size_t i = 0; i < at.size(); ++i) {
      for (size_t j = i + 1; j < at.size(); ++j) apart = std::min(apart, static_cast<double>((at[i] - at[j]).cwiseAbs().cwiseQuotient(size).maxCoeff()));
    }
    if (at.size() >= 2) scale_mesh = std::min(scale_mesh, std::max(1.0, std::floor(0.8 * apart)));
    RaiseScaleToVisible();
  }

  void RaiseScaleToVisible() {
    const float visible_px = std::max(12.0f, 0.016f * static_cast<float>(std::max(opt.width, opt.height)));
    const std::vector<TrackSample> end = SamplesAt(run.t_end_s);
    // A true-size aircraft as drawn where the formation is at the start, the
    // middle and the end (in perspective the far end of a flight is drawn
    // smaller): the shortest.
    const Camera cam = MakeCamera(run.t_end_s, end);
    float length_px = 1e30f;
    for (double t : {run.t_begin_s, 0.5 * (run.t_begin_s + run.t_end_s), run.t_end_s}) {
      Vector3f c = Vector3f::Zero();
      for (const TrackSample& s : SamplesAt(t)) c += DisplayAt(s.position_m, t) / static_cast<float>(run.uavs.size());
      Eigen::Vector2f a, b;
      if (ProjectToPixels(cam.view_proj, c, opt.width, opt.height, a) &&
          ProjectToPixels(cam.view_proj, c + Vector3f(static_cast<float>(run.length_m), 0, 0), opt.width, opt.height, b)) {
        length_px = std::min(length_px, (b - a).norm());
      }
    }
    if (length_px > 0 && length_px < 1e30f) scale_mesh = std::max(scale_mesh, static_cast<double>(std::ceil(visible_px / length_px)));
  }

  // Grid lines at multiples of the steps in track coordinates, which are
  // multiples in world coordinates too when the axes are world axes; the
  // three axes (AxesBox).
  void BuildStaticLines() {
    Geometry g;
    const Vector4f grid(palette.grid.x(), palette.grid.y(), palette.grid.z(), 1.0f);
    const Vector4f axis(palette.axis.x(), palette.axis.y(), palette.axis.z(), 1.0f);
    const Vector3d& lo = axes.lo_track_m;
    const Vector3d& hi = axes.hi_track_m;
    auto line = [&](const Vector3f& a, const Vector3f& b, const Vector4f& c) {
      g.Add(a, Vector3f::Zero(), c);
      g.Add(b, Vector3f::Zero(), c);
    };
    const double* step = axes.grid_step_m;
    for (double s = std::ceil(lo.x() / step[0]) * step[0]; s <= hi.x(); s += step[0]) {
      line(axes.FloorPoint(s, lo.y()), axes.FloorPoint(s, hi.y()), grid);
    }
    for (double n = std::ceil(lo.y() / step[1]) * step[1]; n <= hi.y(); n += step[1]) {
      line(axes.FloorPoint(lo.x(), n), axes.FloorPoint(hi.x(), n), grid);
    }
    for (int a = 0; a < 3; ++a) line(axes.AxisEnd(a, 0), axes.AxisEnd(a, 1), axis);
    static_lines.Upload(g.v);
  }

  // Every UAV's sample at time t, in the order of run.uavs.
  std::vector<TrackSample> SamplesAt(double t) const {
    std::vector<TrackSample> now;
    now.reserve(run.uavs.size());
    for (const auto& u : run.uavs) now.push_back(SampleAt(u, t));
    return now;
  }

  // Drawn heading (display frame) of a sample's velocity: the true heading
  // against the cruise heading, through the cross-track stretch.
  double DrawnHeading(const TrackSample& s) const {
    const double d = s.psi_rad - cruise.heading_rad;
    const double k = axes.display.stretch;
    return std::atan2(k * std::sin(d), std::cos(d));
  }

  // now: SamplesAt(t); the chase camera follows it, the others do not move.
  // Top and side are orthographic, so that positions can be read off the
  // grid; auto and chase are perspective.
  Camera MakeCamera(double t, const std::vector<TrackSample>& now) const {
    switch (opt.camera) {
      case CameraPreset::kTop:
      case CameraPreset::kSide:
        return OrthographicCamera(opt.camera == CameraPreset::kTop);
      case CameraPreset::kChase:
        return ChaseCamera(t, now);
      case CameraPreset::kAuto:
      default:
        return AutoCamera();
    }
  }

  static constexpr float kFovRad = 22.0f * static_cast<float>(M_PI) / 180.0f;
  float Aspect() const { return static_cast<float>(opt.width) / opt.height; }
  // Half the box, from the floor up.
  Vector3f HalfBox() const {
    Vector3f half = 0.5f * (box_hi - box_lo);
    half.z() = std::max(half.z(), 0.5f * (box_hi.z() - axes.floor_z));
    return half;
  }

  // Looking down with the track to the right, or from the right of the
  // track (display -y) with z up. The box's footprint fills the frame but
  // for bands kept for the text: the title, time and w rows above, the tick
  // labels, axis name and note below, the cross axis' ticks and name on the
  // left. Looking down, a footprint drawn larger with the track running up
  // the image (a long flight in a portrait frame) is drawn so, the
  // cross-track axis (+y to the left) at the bottom and the along-track
  // axis' labels on the right.
  Camera OrthographicCamera(bool top) const {
    const Vector3f c = 0.5f * (box_lo + box_hi);
    const Vector3f half = HalfBox();
    const float radius = half.norm();
    const Vector3f target = top ? c : Vector3f(c.x(), c.y(), 0.5f * (axes.floor_z + box_hi.z()));
    const Vector3f dir = top ? Vector3f(0, 0, 1) : Vector3f(0, -1, 0);  // from target to eye
    const float W = static_cast<float>(opt.width), H = static_cast<float>(opt.height);
    // The drawing area and scale with the track across (turned = false) or up the image.
    auto fit = [&](bool turned, float& x0, float& x1, float& y0, float& y1) {
      x0 = 0, x1 = W, y0 = 0, y1 = H;
      if (opt.overlay) {
        const float ls = style.LineHeight(false), ll = style.LineHeight(true), margin = style.margin_px;
        y0 = margin + ll + 3.4f * ls;  // the time, w, the closest pair, the convergence line
        y1 = H - margin - 2.6f * ls;
        x0 = turned ? margin : margin + 6 * ls;
        x1 = turned ? W - margin - 6 * ls : W - margin;
        if (x1 - x0 < 0.5f * W || y1 - y0 < 0.5f * H) x0 = 0, x1 = W, y0 = 0, y1 = H;  // too small for bands
      }
      const float across = half.x(), up = top ? half.y() : half.z();
      const float fx = turned ? up : across, fy = turned ? across : up;
      return std::min((x1 - x0) / (2.08f * fx), (y1 - y0) / (2.08f * fy));
    };
    float x0, x1, y0, y1;
    float px_per_unit = fit(false, x0, x1, y0, y1);
    bool turned = false;
    if (top) {
      float tx0, tx1, ty0, ty1;
      const float turned_px_per_unit = fit(true, tx0, tx1, ty0, ty1);
      if (turned_px_per_unit > px_per_unit) {
        turned = true;
        px_per_unit = turned_px_per_unit, x0 = tx0, x1 = tx1, y0 = ty0, y1 = ty1;
      }
    }
    const Vector3f up = top ? (turned ? Vector3f(1, 0, 0) : Vector3f(0, 1, 0)) : Vector3f(0, 0, 1);
    const float dist = 2 * radius + 1;
    const float n = 0.01f * dist, f = dist + 3 * radius;
    Matrix4f proj = Orthographic(1, 1, n, f);
    proj(0, 0) = 2 * px_per_unit / W;
    proj(0, 3) = (x0 + x1) / W - 1;
    proj(1, 1) = 2 * px_per_unit / H;
    proj(1, 3) = 1 - (y0 + y1) / H;
    const Vector3f eye = target + dist * dir;
    return {proj * LookAt(eye, target, up), eye, target};
  }

  // Behind, above and to the right of the formation, along the leader's
  // heading, far enough back that every UAV at time t fits in the view: span
  // is at least twice the largest slot offset, and more while the UAVs are
  // spread wider than the target shape (early in a reconfiguration).
  Camera ChaseCamera(double t, const std::vector<TrackSample>& now) const {
    const float radius = HalfBox().norm();
    const double h = DrawnHeading(now[run.leader_index()]);
    const Vector3f fwd(static_cast<float>(std::cos(h)), static_cast<float>(std::sin(h)), 0);
    std::vector<Vector3f> at;
    Vector3f centre = Vector3f::Zero();
    for (const TrackSample& su : now) {
      at.push_back(DisplayAt(su.position_m, t));
      centre += at.back();
    }
    centre /= static_cast<float>(at.size());
    float spread = 0;
    for (const auto& q : at) spread = std::max(spread, (q - centre).norm());
    spread += static_cast<float>(run.length_m);
    // The eye sits about 1.05 span from the target (the offsets below); at
    // the chase camera's 48 deg field of view a sphere of radius R fits at a
    // distance R / tan(24 deg), with 20 % to spare.
    const float fit = 1.2f * spread / std::tan(kFovRad * 1.1f) / 1.05f;
    const float span = std::max(static_cast<float>(2.0 * formation_radius * std::max(1.0, scale_mesh)), fit);
    const Vector3f p = centre;  // the leader alone when it flies alone
    const Vector3f target = p + 0.1f * span * fwd;
    const Vector3f right(fwd.y(), -fwd.x(), 0);
    const Vector3f eye = p - 0.85f * span * fwd + 0.32f * span * Vector3f::UnitZ() + 0.3f * span * right;
    const Matrix4f proj = Perspective(kFovRad * 2.2f, Aspect(), 0.01f * span, 40.0f * span + 4 * radius);
    return {proj * LookAt(eye, target, Vector3f::UnitZ()), eye, target};
  }

  // The box's corners, floor included, display coordinates, grown by half
  // an aircraft as drawn (one at the box's edge reaches that far out): what
  // the auto camera frames.
  std::array<Vector3f, 8> BoxCorners() const {
    const float reach = 0.5f * static_cast<float>(scale_mesh) * (mesh_hi - mesh_lo).maxCoeff();
    const Vector3f lo(box_lo.x() - reach, box_lo.y() - reach, std::min(axes.floor_z, box_lo.z() - reach));
    const Vector3f hi = box_hi + Vector3f::Constant(reach);
    std::array<Vector3f, 8> corners;
    for (int i = 0; i < 8; ++i) {
      corners[i] = Vector3f((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    }
    return corners;
  }

  // The share of the image the box's corners span under cam (their bounding
  // rectangle's area over the image's).
  float Fill(const Camera& cam) const {
    float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
    for (const Vector3f& p : BoxCorners()) {
      const Vector4f c = cam.view_proj * Vector4f(p.x(), p.y(), p.z(), 1.0f);
      x0 = std::min(x0, c.x() / c.w()), x1 = std::max(x1, c.x() / c.w());
      y0 = std::min(y0, c.y() / c.w()), y1 = std::max(y1, c.y() / c.w());
    }
    return std::min(x1 - x0, 2.0f) * std::min(y1 - y0, 2.0f) / 4.0f;
  }

  // From the front right, 62 deg round and 32 deg up, as close as fits the
  // box's corners in both directions of the frustum. An image of another
  // aspect (portrait, square) may be filled better from nearer the front
  // and higher up, where the long along-track axis runs up the image: in
  // an image (or scene_rect) narrower than 1.3:1, of the directions below
  // the one whose box fills the most of it, the first unless another fills
  // 15 % more.
  Camera AutoCamera() const {
    static constexpr std::pair<float, float> kDirections_deg[] = {{-62, 32}, {-50, 38}, {-40, 45}, {-30, 50}, {-20, 55}};
    Camera best = AutoCameraFrom(kDirections_deg[0].first, kDirections_deg[0].second);
    if ((scene_rect.x1 - scene_rect.x0) >= 1.3f * (scene_rect.y1 - scene_rect.y0)) return InSceneRect(best);
    const float first = Fill(best);
    float most = first;
    for (const auto& [az, el] : kDirections_deg) {
      const Camera c = AutoCameraFrom(az, el);
      const float f = Fill(c);
      if (f > most && f > 1.15f * first) best = c, most = f;
    }
    return InSceneRect(best);
  }

  // A camera framed for an image of scene_rect's size, moved into scene_rect.
  Camera InSceneRect(Camera c) const {
    const float W = static_cast<float>(opt.width), H = static_cast<float>(opt.height);
    const PixelRect& r = scene_rect;
    Matrix4f m = Matrix4f::Identity();
    m(0, 0) = (r.x1 - r.x0) / W;
    m(0, 3) = (r.x0 + r.x1) / W - 1;
    m(1, 1) = (r.y1 - r.y0) / H;
    m(1, 3) = 1 - (r.y0 + r.y1) / H;
    c.view_proj = m * c.view_proj;
    return c;
  }

  // The box's outline on the image under cam.
  std::vector<Eigen::Vector2f> BoxOutline(const Camera& cam) const {
    std::vector<Eigen::Vector2f> px;
    for (const Vector3f& p : BoxCorners()) {
      const Vector4f c = cam.view_proj * Vector4f(p.x(), p.y(), p.z(), 1.0f);
      px.emplace_back((c.x() / c.w() * 0.5f + 0.5f) * opt.width, (0.5f - c.y() / c.w() * 0.5f) * opt.height);
    }
    return ConvexHull(px);
  }

  // The auto camera frames the box in the whole image, which in a small or
  // portrait frame puts the legend over the flight. When the box's outline
  // meets the legend, the box is framed beside it (right of the legend,
  // below the rows at the top right) or below it (full width) instead,
  // whichever draws it larger. Returns whether it moved the box.
  bool KeepTheSceneOffTheLegend() {
    if (opt.camera != CameraPreset::kAuto) return false;
    PixelRect legend{1e30f, 1e30f, -1e30f, -1e30f};
    auto take = [&](const PixelRect& b) {
      legend = {std::min(legend.x0, b.x0), std::min(legend.y0, b.y0), std::max(legend.x1, b.x1), std::max(legend.y1, b.y1)};
    };
    for (const OverlayLabel& l : overlay.labels) {
      if (l.kind == OverlayKind::kLegend) take(TextRect(style.Font(l.large), l.text, l.x, l.y, l.align));
    }
    for (const PixelRect& s : overlay.legend_swatches) take(s);
    if (legend.x1 < legend.x0) return false;
    const float pad = style.Pad(), W = static_cast<float>(opt.width), H = static_cast<float>(opt.height);
    PixelRect grown{legend.x0 - pad, legend.y0 - pad, legend.x1 + pad, legend.y1 + pad};
    if (!ConvexOverlapsRect(BoxOutline(AutoCamera()), grown)) return false;
    // The rows at the top right (time, w, closest pair, ...): every box
    // taken right of the legend that starts in the image's top half.
    float rows_bottom = 0;
    for (const PixelRect& b : overlay.taken.placed()) {
      if (b.x0 >= grown.x1 && b.y0 < 0.5f * H) rows_bottom = std::max(rows_bottom, b.y1 + pad);
    }
    float best_area = -1;
    PixelRect best = scene_rect;
    for (const PixelRect& r : {PixelRect{grown.x1, rows_bottom, W, H}, PixelRect{0, grown.y1, W, H}}) {
      if (r.x1 - r.x0 < 0.25f * W || r.y1 - r.y0 < 0.25f * H) continue;
      scene_rect = r;
      float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
      for (const auto& p : BoxOutline(AutoCamera())) x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
      const float area = (x1 - x0) * (y1 - y0);
      if (area > best_area) best_area = area, best = r;
    }
    if (best_area < 0) return false;  // no room beside or below the legend: the image it is
    scene_rect = best;
    return true;
  }

  Camera AutoCameraFrom(float az_deg, float el_deg) const {
    const Vector3f c = 0.5f * (box_lo + box_hi);
    const float radius = HalfBox().norm(), fov = kFovRad;
    const float aspect = (scene_rect.x1 - scene_rect.x0) / (scene_rect.y1 - scene_rect.y0);
    const float az = az_deg * static_cast<float>(M_PI) / 180, el = el_deg * static_cast<float>(M_PI) / 180;
    const Vector3f dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Vector3f fwd = -dir;
    const Vector3f right = fwd.cross(Vector3f::UnitZ()).normalized(), cam_up = right.cross(fwd);
    float need = 0;
    for (const Vector3f& corner : BoxCorners()) {
      const Vector3f d = corner - c;
      const float depth = d.dot(fwd);
      need = std::max(need, std::abs(d.dot(right)) / (std::tan(fov / 2) * aspect) - depth);
      need = std::max(need, std::abs(d.dot(cam_up)) / std::tan(fov / 2) - depth);
    }
    const float dist = need * 1.06f;
    const Vector3f eye = c + dist * dir;
    const Matrix4f proj = Perspective(fov, aspect, std::max(0.01f * dist, dist - 3 * radius), dist + 3 * radius);
    return {proj * LookAt(eye, c, Vector3f::UnitZ()), eye, c};
  }

  // The mesh at a sample: posed along its drawn path (pose.hpp,
  // DrawnAttitude), so that in a stretched view the aircraft points where
  // its trail goes.
  Matrix4f Pose(const TrackSample& s, double t) const {
    const Vector3f p = DisplayAt(s.position_m, t);
    const Eigen::Matrix3f R =
        DrawnAttitude(s.psi_rad, s.gamma_rad, s.alpha_rad, s.sigma_rad, cruise.heading_rad, axes.display.stretch);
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

  // One frame: grid, shadows and drop lines, aircraft, trails and rings,
  // conflicts, overlay.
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
    last_camera = cam;
    program.Use();
    gl.UniformMatrix4fv(program.Uniform("view_proj"), 1, GL_FALSE, cam.view_proj.data());
    const Vector3f light(0.35f, -0.45f, 1.0f);
    gl.Uniform3fv(program.Uniform("light_dir"), 1, light.data());
    gl.Uniform3fv(program.Uniform("eye"), 1, cam.eye.data());

    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    static_lines.Draw(GL_LINES);
    DrawShadowsAndDropLines(t, now);
    DrawAircraft(t, now);
    DrawTrailsAndRings(t, now);
    DrawConflicts(cam, t, now);
    if (opt.overlay) DrawOverlay(cam, t, now);
  }

  // Shadows on the floor and drop lines: the contact cue.
  void DrawShadowsAndDropLines(double t, const std::vector<TrackSample>& now) {
    const GlApi& gl = Gl();
    gl.DepthMask(GL_FALSE);
    Matrix4f flatten = Matrix4f::Identity();
    flatten(2, 2) = 0;
    flatten(2, 3) = axes.floor_z + 0.002f * (box_hi.z() - box_lo.z());
    SetTint(Vector4f(palette.shadow.x(), palette.shadow.y(), palette.shadow.z(), palette.shadow_alpha), true);
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      SetModel(flatten * Pose(now[i], t));
      shadow_buf.Draw(GL_TRIANGLES);
    }
    Geometry lg;
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      const Vector3f p = DisplayAt(now[i].position_m, t);
      const Vector4f c(colors[i].x(), colors[i].y(), colors[i].z(), 0.35f);
      lg.Add(p, Vector3f::Zero(), c);
      lg.Add(Vector3f(p.x(), p.y(), axes.floor_z), Vector3f::Zero(), c);
    }
    lines.Upload(lg.v);
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    lines.Draw(GL_LINES);
    gl.DepthMask(GL_TRUE);
  }

  void DrawAircraft(double t, const std::vector<TrackSample>& now) {
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      SetModel(Pose(now[i], t));
      const Vector3f c = colors[i];
      SetTint(Vector4f(0.2f + 0.8f * c.x(), 0.2f + 0.8f * c.y(), 0.2f + 0.8f * c.z(), 1.0f), false);
      mesh_buf.Draw(GL_TRIANGLES);
    }
  }

  // UAV i's trail up to t: at most about 160 points, fading with age.
  void AddTrail(Geometry& g, size_t i, double t, const TrackSample& now) const {
    const double trail = opt.trail_s > 0 ? opt.trail_s : (t - run.t_begin_s);
    const auto& s = run.uavs[i].samples;
    std::vector<Vector3f> pts;
    std::vector<Vector4f> cols;
    const double t0 = t - trail;
    const size_t stride = std::max<size_t>(1, s.size() / 160);
    auto push = [&](const Vector3d& pos, double ts) {
      const double age = std::clamp((t - ts) / std::max(trail, 1e-6), 0.0, 1.0);
      const float a = static_cast<float>(0.95 - 0.8 * age);
      pts.push_back(DisplayAt(pos, ts));
      cols.emplace_back(colors[i].x(), colors[i].y(), colors[i].z(), a);
    };
    for (size_t k = 0; k < s.size() && s[k].t_s < t; k += stride) {
      if (s[k].t_s >= t0) push(s[k].position_m, s[k].t_s);
    }
    push(now.position_m, t);
    const float r = run.uavs[i].leader ? 1.5f * tube_radius : tube_radius;
    Tube(g, pts, cols, r, false);
  }

  // The relative view's rings at t: each follower's slot around the leader,
  // 40 points, with the follower's index (none outside the relative view).
  std::vector<std::pair<size_t, std::vector<Vector3f>>> SlotRings(double t, const std::vector<TrackSample>& now) const {
    std::vector<std::pair<size_t, std::vector<Vector3f>>> rings;
    if (view != View::kRelative || run.slots_m.empty()) return rings;
    const int li = run.leader_index();
    const Vector3d lp = ViewPoint(now[li].position_m, t);
    const float ring_r = static_cast<float>(std::max(1.2 * scale_mesh * run.semi_span_m, 2.5));
    for (size_t i = 0; i < run.uavs.size(); ++i) {
      const int slot = run.uavs[i].slot;
      if (run.uavs[i].leader || slot < 1 || slot > static_cast<int>(run.slots_m.size())) continue;
      const Vector3f c = DisplayFromView(lp + run.slots_m[slot - 1]);
      std::vector<Vector3f> ring;
      for (int k = 0; k < 40; ++k) {
        const float a = 2.0f * static_cast<float>(M_PI) * k / 40;
        ring.push_back(c + ring_r * Vector3f(std::cos(a), std::sin(a), 0));
      }
      rings.emplace_back(i, std::move(ring));
    }
    return rings;
  }

  void AddSlotRings(Geometry& g, double t, const std::vector<TrackSample>& now) const {
    for (const auto& [i, ring] : SlotRings(t, now)) {
      const std::vector<Vector4f> rc(ring.size(), Vector4f(colors[i].x(), colors[i].y(), colors[i].z(), 0.9f));
      Tube(g, ring, rc, 0.6f * tube_radius, true);
    }
  }

  // The pixel box around points (display coordinates) in front of the
  // camera; nothing when one is behind it.
  std::optional<PixelRect> BoxOnImage(const Camera& cam, const std::vector<Vector3f>& pts) const {
    PixelRect r{1e30f, 1e30f, -1e30f, -1e30f};
    for (const Vector3f& p : pts) {
      const Vector4f c = cam.view_proj * Vector4f(p.x(), p.y(), p.z(), 1.0f);
      if (c.w() <= 0) return std::nullopt;
      const float x = (c.x() / c.w() * 0.5f + 0.5f) * opt.width, y = (0.5f - c.y() / c.w() * 0.5f) * opt.height;
      r = {std::min(r.x0, x), std::min(r.y0, y), std::max(r.x1, x), std::max(r.y1, y)};
    }
    if (pts.empty()) return std::nullopt;
    return r;
  }

  // What the axes' labels must not cover: each aircraft and each slot ring
  // as the camera shows them at t. An aircraft is the box around its
  // extremes (nose, tail, wing tips, top and bottom of its bounding box: the
  // middles of the box's faces), tighter than the box's corners for an
  // aircraft seen at an angle.
  void FindSceneBoxes(const Camera& cam, double t, const std::vector<TrackSample>& now) {
    scene_boxes.clear();
    const Vector3f mid = 0.5f * (mesh_lo + mesh_hi);
    for (const TrackSample& s : now) {
      const Matrix4f m = Pose(s, t);
      std::vector<Vector3f> extremes;
      for (int axis = 0; axis < 3; ++axis) {
        for (const Vector3f* end : {&mesh_lo, &mesh_hi}) {
          Vector3f b = mid;
          b[axis] = (*end)[axis];
          extremes.push_back((m * b.homogeneous()).head<3>());
        }
      }
      if (const auto r = BoxOnImage(cam, extremes)) scene_boxes.push_back(*r);
    }
    for (const auto& ring : SlotRings(t, now)) {
      if (const auto r = BoxOnImage(cam, ring.second)) scene_boxes.push_back(*r);
    }
  }

  // Trails and slot rings: lit tubes, translucent, drawn after the aircraft.
  void DrawTrailsAndRings(double t, const std::vector<TrackSample>& now) {
    Geometry tg;
    for (size_t i = 0; i < run.uavs.size(); ++i) AddTrail(tg, i, t, now[i]);
    if (view == View::kRelative && !run.slots_m.empty()) AddSlotRings(tg, t, now);
    dyn.Upload(tg.v, tg.idx);
    const GlApi& gl = Gl();
    gl.DepthMask(GL_FALSE);
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), false);
    dyn.Draw(GL_TRIANGLES);
    gl.DepthMask(GL_TRUE);
  }

  // Pairs closer than D: a red segment between them (their distance is
  // written beside it in the overlay).
  void DrawConflicts(const Camera& cam, double t, const std::vector<TrackSample>& now) {
    conflicts_now.clear();
    Geometry g;
    const Vector4f red(kConflictColor.x(), kConflictColor.y(), kConflictColor.z(), 0.95f);
    for (size_t i = 0; i < now.size(); ++i) {
      for (size_t j = i + 1; j < now.size(); ++j) {
        const double d = (now[i].position_m - now[j].position_m).norm();
        if (!(d < run.conflict_distance_m)) continue;
        const Vector3f pa = DisplayAt(now[i].position_m, t), pb = DisplayAt(now[j].position_m, t);
        Tube(g, {pa, pb}, {red, red}, 2.5f * tube_radius, false);
        Eigen::Vector2f px;
        if (ProjectToPixels(cam.view_proj, 0.5f * (pa + pb), opt.width, opt.height, px)) conflicts_now.push_back({px, d});
      }
    }
    if (g.v.empty()) return;
    dyn.Upload(g.v, g.idx);
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    Gl().Disable(GL_DEPTH_TEST);  // seen through the aircraft: the point is the pair
    dyn.Draw(GL_TRIANGLES);
    Gl().Enable(GL_DEPTH_TEST);
  }

  // ---- Overlay (what goes where: overlay_layout.hpp) ---------------------

  void LayOutFixedOverlay() {
    OverlayScene scene;
    scene.view = view;
    scene.cruise = cruise;
    scene.stretch = axes.display.stretch;
    scene.mesh_scale = scale_mesh;
    scene.uav_colors = colors;
    overlay = LayOutOverlay(run, scene, style, opt.width, opt.height);
    Geometry quads;
    for (const OverlayQuad& q : overlay.quads) {
      const PixelRect& r = q.box;
      for (const auto& p : {Vector3f(r.x0, r.y0, 0), Vector3f(r.x1, r.y0, 0), Vector3f(r.x1, r.y1, 0), Vector3f(r.x0, r.y0, 0),
                            Vector3f(r.x1, r.y1, 0), Vector3f(r.x0, r.y1, 0)}) {
        quads.Add(p, Vector3f::Zero(), q.color);
      }
    }
    overlay_quads.Upload(quads.v);
  }

  // The mean wind over the UAVs as an arrow (its direction on the screen)
  // in the box reserved for it.
  void AddWindArrow(const Camera& cam, double t, const Vector3d& w, const Vector3d& centroid_m) {
    // The wind's horizontal direction as the camera shows it (a wind vane;
    // the vertical part, turbulence mostly, would point it at the sky): two
    // points of the scene 10 m apart along it, projected.
    const Vector3d horizontal(w.x(), w.y(), 0.0);
    const Vector3d along = horizontal.norm() > 1e-6 ? horizontal : w;
    Eigen::Vector2f p0, p1;
    const Vector3d step = 10.0 * along / along.norm();
    const Vector3d c = ViewPoint(centroid_m, t);
    if (!ProjectToPixels(cam.view_proj, DisplayFromView(c), opt.width, opt.height, p0) ||
        !ProjectToPixels(cam.view_proj, DisplayFromView(c + step), opt.width, opt.height, p1) || (p1 - p0).norm() < 1e-3f) {
      return;
    }
    const Eigen::Vector2f dir = (p1 - p0).normalized(), side(-dir.y(), dir.x());
    const float lh = style.LineHeight(false), half = 0.9f * lh, width = 0.09f * lh;
    const Eigen::Vector2f mid = overlay.wind_arrow_center_px;
    const Eigen::Vector2f tail = mid - half * dir, neck = mid + 0.35f * half * dir, tip = mid + half * dir;
    auto tri = [&](const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& d) {
      for (const auto& q : {a, b, d}) frame_geometry.Add(Vector3f(q.x(), q.y(), 0), Vector3f::Zero(), style.ink);
    };
    tri(tail + width * side, tail - width * side, neck - width * side);
    tri(tail + width * side, neck - width * side, neck + width * side);
    tri(neck + 3.5f * width * side, neck - 3.5f * width * side, tip);
  }

  // A conflict's distance on a backing in the background colour, so that it
  // reads over the aircraft and trails it is drawn beside.
  void AddConflictLabel(const OverlayLabel& l) {
    const PixelRect r = TextRect(style.Font(l.large), l.text, l.x, l.y, l.align);
    const Vector4f back(opt.background.x(), opt.background.y(), opt.background.z(), 0.8f);
    const float x0 = r.x0 - 3, y0 = r.y0 - 1, x1 = r.x1 + 3, y1 = r.y1 + 1;
    for (const auto& q : {Vector3f(x0, y0, 0), Vector3f(x1, y0, 0), Vector3f(x1, y1, 0), Vector3f(x0, y0, 0), Vector3f(x1, y1, 0),
                          Vector3f(x0, y1, 0)}) {
      frame_geometry.Add(q, Vector3f::Zero(), back);
    }
  }

  // The texts that change with time, in their slots.
  void AddReadouts(const Camera& cam, double t, const std::vector<TrackSample>& now,
                   const std::function<void(const OverlayLabel&)>& draw) {
    const OverlayPlan& p = overlay;
    if (p.time.shown) draw({OverlayKind::kTime, TimeText(t), p.time.x, p.time.y, 1.0f, p.time.large, style.ink});
    if (p.w.shown) draw({OverlayKind::kW, WText(WAt(run, t)), p.w.x, p.w.y, 1.0f, false, style.ink});
    if (p.converged.shown && t >= *run.t_converged_s) {
      draw({OverlayKind::kConverged, p.converged_text, p.converged.x, p.converged.y, 1.0f, false, style.faint});
    }
    if (p.separation.shown && now.size() >= 2) {
      const ClosestPair pair = ClosestPairOf(now);
      const double d = pair.distance_m;
      const Vector4f c = d < run.conflict_distance_m ? style.conflict : style.ink;
      draw({OverlayKind::kSeparation, SeparationText(run, pair), p.separation.x, p.separation.y, 1.0f, false, c});
    }
    if (p.wind.shown) {
      Vector3d w = Vector3d::Zero(), c = Vector3d::Zero();
      for (const TrackSample& s : now) w += s.wind_mps / static_cast<double>(now.size()), c += s.position_m / static_cast<double>(now.size());
      draw({OverlayKind::kWind, WindText(w.norm()), p.wind.x, p.wind.y, 0.0f, false, style.ink});
      if (w.norm() >= 1e-6) AddWindArrow(cam, t, w, c);
    }
  }

  void DrawOverlay(const Camera& cam, double t, const std::vector<TrackSample>& now) {
    const GlApi& gl = Gl();
    gl.Disable(GL_DEPTH_TEST);
    const int W = opt.width, H = opt.height;
    overlay_items.clear();
    auto draw = [&](const OverlayLabel& l) {
      (l.large ? *text_large : *text_small).Add(l.text, l.x, l.y, l.color, l.align);
      overlay_items.push_back({l.kind, l.text, TextRect(style.Font(l.large), l.text, l.x, l.y, l.align), l.axis});
    };
    for (const PixelRect& r : overlay.legend_swatches) overlay_items.push_back({OverlayKind::kSwatch, "", r});
    for (const OverlayLabel& l : overlay.labels) draw(l);
    frame_geometry.Clear();
    AddReadouts(cam, t, now, draw);
    LabelLayout l = overlay.taken;
    for (const OverlayLabel& c : LayOutConflictLabels(conflicts_now, style, overlay.taken)) {
      AddConflictLabel(c);
      draw(c);
      l.Reserve(TextRect(style.Font(c.large), c.text, c.x, c.y, c.align));
    }
    frame_quads.Upload(frame_geometry.v);
    // The axes are laid out anew in every frame, clear of the aircraft and
    // rings where they are now.
    FindSceneBoxes(cam, t, now);
    for (const PixelRect& r : scene_boxes) l.Reserve(r);
    std::vector<OverlayLabel> axis_labels;
    LayOutAxes(axes, cam, style, W, H, l, axis_labels);
    for (const OverlayLabel& a : axis_labels) draw(a);

    Matrix4f ortho = Matrix4f::Identity();
    ortho(0, 0) = 2.0f / W;
    ortho(0, 3) = -1;
    ortho(1, 1) = -2.0f / H;
    ortho(1, 3) = 1;
    program.Use();
    gl.UniformMatrix4fv(program.Uniform("view_proj"), 1, GL_FALSE, ortho.data());
    SetModel(Matrix4f::Identity());
    SetTint(Vector4f(1, 1, 1, 1), true);
    overlay_quads.Draw(GL_TRIANGLES);
    frame_quads.Draw(GL_TRIANGLES);
    text_small->Flush(W, H);
    text_large->Flush(W, H);
    gl.Enable(GL_DEPTH_TEST);
  }
};

FrameRenderer::FrameRenderer(const RunData& run, const MeshData& mesh, View view, const RenderOptions& options)
    : impl_(std::make_unique<Impl>(run, mesh, view, options)) {}
FrameRenderer::~FrameRenderer() = default;

double FrameRenderer::mesh_scale() const { return impl_->scale_mesh; }
double FrameRenderer::stretch() const { return impl_->axes.display.stretch; }
int FrameRenderer::msaa_samples() const { return impl_->fbo.samples(); }
const std::vector<OverlayItem>& FrameRenderer::overlay_items() const { return impl_->overlay_items; }
const std::vector<PixelRect>& FrameRenderer::scene_boxes() const { return impl_->scene_boxes; }
const AxesBox& FrameRenderer::axes_box() const { return impl_->axes; }
const Camera& FrameRenderer::camera() const { return impl_->last_camera; }

void FrameRenderer::Render(double t, image::RgbImage& img) {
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
