#include "render/frame_renderer.hpp"
#include "io/bad_input.hpp"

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
#include "image/palette.hpp"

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

Matrix4f Orthographic(float half_w, float half_h, float n, float f) {
  Matrix4f m = Matrix4f::Identity();
  m(0, 0) = 1.0f / half_w;
  m(1, 1) = 1.0f / half_h;
  m(2, 2) = -2.0f / (f - n);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

// A cruise heading within this of a multiple of 90 deg is taken as that
// multiple, so that the axes are world axes (a run whose frame velocity is
// not in summary.json takes the leader's first velocity, rarely exact).
constexpr double kAxisSnapRad = 5.0 * M_PI / 180;

// The horizontal frame both views are drawn in: display x along the cruise
// heading h (the relative frame's velocity), display y to its left, z up.
// Track coordinates: s = x cos h + y sin h, n = -x sin h + y cos h. When h is
// a multiple of 90 deg, s and n are world x or y up to sign, and the axes are
// named and labelled as such; otherwise they are "along-track" and
// "cross-track" and the note gives h.
struct CruiseFrame {
  double heading_rad = 0, cos_h = 1, sin_h = 0;
  bool aligned = true;
  std::string name[2] = {"x", "y"};  // display x and y
  double sign[2] = {1, 1};           // world value = sign * track value

  Vector3d Track(const Vector3d& p) const {
    return {p.x() * cos_h + p.y() * sin_h, -p.x() * sin_h + p.y() * cos_h, p.z()};
  }
};

CruiseFrame MakeCruiseFrame(const RunData& run) {
  Eigen::Vector2d v = run.relative_velocity_mps.head<2>();
  if (v.norm() < 1e-6) {
    // A frame at rest: the leader's way from its first to its last sample.
    const auto& s = run.uavs[run.leader_index()].samples;
    v = (s.back().position_m - s.front().position_m).head<2>();
  }
  const double h = v.norm() < 1e-6 ? 0.0 : std::atan2(v.y(), v.x());
  const double quarter = std::round(h / (M_PI / 2));
  CruiseFrame f;
  if (std::abs(h - quarter * M_PI / 2) <= kAxisSnapRad) {
    const int q = (static_cast<int>(quarter) % 4 + 4) % 4;
    // q = 0: s = x, n = y;  1: s = y, n = -x;  2: s = -x, n = -y;  3: s = -y, n = x.
    static const double kCos[4] = {1, 0, -1, 0}, kSin[4] = {0, 1, 0, -1};
    static const char* kName0[4] = {"x", "y", "x", "y"};
    static const char* kName1[4] = {"y", "x", "y", "x"};
    static const double kSign0[4] = {1, 1, -1, -1}, kSign1[4] = {1, -1, -1, 1};
    f.heading_rad = q * M_PI / 2;
    f.cos_h = kCos[q];
    f.sin_h = kSin[q];
    f.name[0] = kName0[q];
    f.name[1] = kName1[q];
    f.sign[0] = kSign0[q];
    f.sign[1] = kSign1[q];
  } else {
    f.heading_rad = h;
    f.cos_h = std::cos(h);
    f.sin_h = std::sin(h);
    f.aligned = false;
    f.name[0] = "along-track";
    f.name[1] = "cross-track";
  }
  return f;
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
  throw BadInput("unknown camera \"" + s + "\" (use auto, chase, top or side)");
}

struct FrameRenderer::Impl {
  // A text of the overlay at a fixed place (baseline at y; x is the left,
  // centre or right end for align 0, 0.5, 1).
  struct Label {
    OverlayKind kind;
    std::string text;
    float x, y, align;
    bool large;
    Vector4f color;
  };
  // Where a text that changes from frame to frame goes: right-aligned at x,
  // baseline y. Its box was reserved at the widest the run needs.
  struct Slot {
    bool shown = false;
    float x = 0, y = 0;
    bool large = false;
  };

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
  VertexBuffer overlay_quads{{3, 3, 4}};  // legend swatches and the note's backing, in pixels
  GlyphAtlas atlas_small, atlas_large;
  std::unique_ptr<TextRenderer> text_small, text_large;
  std::vector<Vector3f> colors;  // per UAV
  OverlayColors palette;         // text, grid, axes and shadows for the background
  std::vector<size_t> legend_order;  // indices into run.uavs, the leader first
  // Display mapping and framing.
  CruiseFrame cruise;
  Vector3d center = Vector3d::Zero();  // track coordinates
  double k_stretch = 1;
  double scale_mesh = 1;
  Vector3f box_lo, box_hi;  // display coordinates
  Vector3d real_lo, real_hi;  // the same box in track coordinates (m)
  float floor_z = 0;
  double grid_step[3] = {1, 1, 1};  // along-track, cross-track, vertical (m)
  float tube_radius = 0.1f;
  double formation_radius = 10.0;  // largest slot offset, m
  // Overlay: laid out once; the chase camera's axes are laid out per frame.
  float margin = 4;
  std::vector<Label> labels;       // title, note, legend; axes for a fixed camera
  LabelLayout layout_base{1, 1, 0};  // every box but the axes'
  Slot time_slot, w_slot, converged_slot, separation_slot, wind_slot;
  Eigen::Vector2f wind_arrow_center = Eigen::Vector2f::Zero();  // pixels
  VertexBuffer wind_arrow{{3, 3, 4}};  // per frame, in pixels
  std::string converged_text;
  std::vector<PixelRect> legend_swatches;
  std::vector<OverlayItem> overlay_items;  // the last frame's overlay

  Impl(const RunData& r, const MeshData& mesh, View v, const RenderOptions& o)
      : run(r), view(v), opt(o), fbo(o.width, o.height, o.msaa_samples) {
    // Colours: leader near black (near white on a dark background), followers by order of appearance.
    colors = image::UavColors(run.leader_flags(), o.background);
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
    // Text follows the smaller of the height and the height of a 16:9 frame
    // of the same width, so a portrait frame does not get landscape-sized text.
    const int base = std::min(o.height, o.width * 9 / 16);
    atlas_small = BuildGlyphAtlas(DefaultFontPath(), std::max(10, base / 50));
    atlas_large = BuildGlyphAtlas(DefaultFontPath(), std::max(12, base / 34));
    text_small = std::make_unique<TextRenderer>(atlas_small);
    text_large = std::make_unique<TextRenderer>(atlas_large);
    margin = 0.02f * static_cast<float>(base);
    Frame();
    if (opt.overlay) LayOutOverlay();
  }

  // Real coordinates of a sample in this view (m): inertial, or relative to
  // the frame moving at the cruise velocity.
  Vector3d Real(const Vector3d& p, double t) const {
    return view == View::kInertial ? p : RelativePosition(run, p, t);
  }
  // Track coordinates (m) to drawing units: centred, cross-track and
  // vertical stretched.
  Vector3f DisplayTrack(const Vector3d& q) const {
    const Vector3d d = q - center;
    return Vector3f(static_cast<float>(d.x()), static_cast<float>(k_stretch * d.y()), static_cast<float>(k_stretch * d.z()));
  }
  Vector3f Display(const Vector3d& real) const { return DisplayTrack(cruise.Track(real)); }

  void Frame() {
    cruise = MakeCruiseFrame(run);
    Vector3d lo(1e300, 1e300, 1e300), hi = -lo;
    for (const auto& u : run.uavs) {
      for (const auto& s : u.samples) {
        const Vector3d p = cruise.Track(Real(s.position_m, s.t_s));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    if (view == View::kRelative && !run.slots_m.empty()) {
      // Include the final slots around the leader.
      const auto& l = run.uavs[run.leader_index()].samples.back();
      for (const auto& d : run.slots_m) {
        const Vector3d p = cruise.Track(Real(l.position_m, l.t_s) + d);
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
    // The automatic stretch makes the formation visible along a long flight:
    // cross-track and vertical against along-track, whatever the heading.
    if (opt.stretch > 0) {
      k_stretch = opt.stretch;
    } else if (view == View::kInertial && !chase) {
      k_stretch = std::max(1.0, std::round(0.22 * ext.x() / std::max(ext.y(), ext.z())));
    } else {
      k_stretch = 1.0;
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
    box_lo = DisplayTrack(lo);
    box_hi = DisplayTrack(hi);
    floor_z = box_lo.z() - 0.08f * static_cast<float>(extent);
    grid_step[0] = NiceStep(ext.x(), 8);
    grid_step[1] = NiceStep(ext.y(), k_stretch > 1 ? 4 : 6);  // a stretched axis gets fewer lines
    grid_step[2] = NiceStep(ext.z(), 4);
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
    // Drawn length of a true-size aircraft along the track at the formation's centre.
    Eigen::Vector2f a, b;
    if (!Project(cam.view_proj, centroid, W, H, a) ||
        !Project(cam.view_proj, centroid + Vector3f(static_cast<float>(run.length_m), 0, 0), W, H, b)) {
      return;
    }
    const float length_px = (b - a).norm();
    if (!(length_px > 0)) return;
    scale_mesh = std::min(scale_mesh, std::max(1.0, std::floor(2.5 * median_nearest / length_px)));
  }

  // Grid lines at multiples of the steps in track coordinates, which are
  // multiples in world coordinates too when the axes are world axes.
  void BuildStaticLines(const Vector3d& lo, const Vector3d& hi) {
    Geometry g;
    const Vector4f grid(palette.grid.x(), palette.grid.y(), palette.grid.z(), 1.0f);
    const Vector4f axis(palette.axis.x(), palette.axis.y(), palette.axis.z(), 1.0f);
    auto floor = [&](double s, double n) {
      Vector3f p = DisplayTrack({s, n, 0});
      p.z() = floor_z;
      return p;
    };
    auto line = [&](const Vector3f& a, const Vector3f& b, const Vector4f& c) {
      g.Add(a, Vector3f::Zero(), c);
      g.Add(b, Vector3f::Zero(), c);
    };
    for (double s = std::ceil(lo.x() / grid_step[0]) * grid_step[0]; s <= hi.x(); s += grid_step[0]) {
      line(floor(s, lo.y()), floor(s, hi.y()), grid);
    }
    for (double n = std::ceil(lo.y() / grid_step[1]) * grid_step[1]; n <= hi.y(); n += grid_step[1]) {
      line(floor(lo.x(), n), floor(hi.x(), n), grid);
    }
    // Axes: along-track on the front edge, cross-track on the left edge,
    // vertical up the back-left corner.
    line(floor(lo.x(), lo.y()), floor(hi.x(), lo.y()), axis);
    line(floor(lo.x(), lo.y()), floor(lo.x(), hi.y()), axis);
    line(floor(lo.x(), hi.y()), DisplayTrack({lo.x(), hi.y(), hi.z()}), axis);
    static_lines.Upload(g.v);
  }

  struct Camera {
    Matrix4f view_proj;
    Vector3f eye;
    Vector3f target;  // the point looked at (display)
  };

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
    return std::atan2(k_stretch * std::sin(d), std::cos(d));
  }

  // now: SamplesAt(t); the chase camera follows it, the others do not move.
  // Top and side are orthographic, so that positions can be read off the
  // grid; auto and chase are perspective.
  Camera MakeCamera(double t, const std::vector<TrackSample>& now) const {
    const float aspect = static_cast<float>(opt.width) / opt.height;
    const float fov = 22.0f * static_cast<float>(M_PI) / 180.0f;
    const Vector3f c = 0.5f * (box_lo + box_hi);
    Vector3f half = 0.5f * (box_hi - box_lo);
    half.z() = std::max(half.z(), 0.5f * (box_hi.z() - floor_z));
    const float radius = half.norm();
    switch (opt.camera) {
      case CameraPreset::kTop:
      case CameraPreset::kSide: {
        // Looking down with the track to the right, or from the right of the
        // track (display -y) with z up. The box's footprint fills the frame
        // but for bands kept for the text: the title, time and w rows above,
        // the tick labels, axis name and note below, the cross axis' ticks
        // and name on the left (LayOutOverlay places them there).
        const bool top = opt.camera == CameraPreset::kTop;
        const Vector3f target = top ? c : Vector3f(c.x(), c.y(), 0.5f * (floor_z + box_hi.z()));
        const Vector3f dir = top ? Vector3f(0, 0, 1) : Vector3f(0, -1, 0);  // from target to eye
        const Vector3f up = top ? Vector3f(0, 1, 0) : Vector3f(0, 0, 1);
        const float W = static_cast<float>(opt.width), H = static_cast<float>(opt.height);
        float x0 = 0, x1 = W, y0 = 0, y1 = H;
        if (opt.overlay) {
          const float ls = LineHeight(false), ll = LineHeight(true);
          y0 = margin + ll + 2 * ls;
          y1 = H - margin - 2.6f * ls;
          x0 = margin + 6 * ls;
          x1 = W - margin;
          if (x1 - x0 < 0.5f * W || y1 - y0 < 0.5f * H) x0 = 0, x1 = W, y0 = 0, y1 = H;  // too small for bands
        }
        const float fx = half.x(), fy = top ? half.y() : half.z();
        const float px_per_unit = std::min((x1 - x0) / (2.08f * fx), (y1 - y0) / (2.08f * fy));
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
      case CameraPreset::kChase: {
        const TrackSample& s = now[run.leader_index()];
        const double h = DrawnHeading(s);
        const Vector3f fwd(static_cast<float>(std::cos(h)), static_cast<float>(std::sin(h)), 0);
        // Behind, above and to the right of the formation, along the leader's
        // heading, far enough back that every UAV at time t fits in the
        // view: span is at least twice the largest slot offset, and more
        // while the UAVs are spread wider than the target shape (early in a
        // reconfiguration).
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
        const Vector3f target = p + 0.1f * span * fwd;
        const Vector3f right(fwd.y(), -fwd.x(), 0);
        const Vector3f eye = p - 0.85f * span * fwd + 0.32f * span * Vector3f::UnitZ() + 0.3f * span * right;
        const Matrix4f proj = Perspective(fov * 2.2f, aspect, 0.01f * span, 40.0f * span + 4 * radius);
        return {proj * LookAt(eye, target, Vector3f::UnitZ()), eye, target};
      }
      case CameraPreset::kAuto:
      default: {
        const float az = -62.0f * static_cast<float>(M_PI) / 180, el = 32.0f * static_cast<float>(M_PI) / 180;
        const Vector3f dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        // Fit the box's corners in both directions of the frustum.
        const Vector3f fwd = -dir;
        const Vector3f right = fwd.cross(Vector3f::UnitZ()).normalized(), cam_up = right.cross(fwd);
        float need = 0;
        for (int i = 0; i < 8; ++i) {
          const Vector3f corner((i & 1) ? box_hi.x() : box_lo.x(), (i & 2) ? box_hi.y() : box_lo.y(),
                                (i & 4) ? box_hi.z() : floor_z);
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
    }
  }

  static bool Project(const Matrix4f& vp, const Vector3f& p, int w, int h, Eigen::Vector2f& px) {
    const Vector4f c = vp * Vector4f(p.x(), p.y(), p.z(), 1.0f);
    if (c.w() <= 0) return false;
    px = {(c.x() / c.w() * 0.5f + 0.5f) * w, (0.5f - c.y() / c.w() * 0.5f) * h};
    return px.x() > -50 && px.x() < w + 50 && px.y() > -50 && px.y() < h + 50;
  }

  // The mesh at a sample: posed along its drawn path (pose.hpp,
  // DrawnAttitude), so that in a stretched view the aircraft points where
  // its trail goes.
  Matrix4f Pose(const TrackSample& s, double t) const {
    const Vector3f p = Display(Real(s.position_m, t));
    const Eigen::Matrix3f R = DrawnAttitude(s.psi_rad, s.gamma_rad, s.alpha_rad, s.sigma_rad, cruise.heading_rad, k_stretch);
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

    DrawConflicts(t, now);
    if (opt.overlay) DrawOverlay(cam, t, now);
  }

  // A pair closer than the conflict distance D, as drawn at one time.
  struct Conflict {
    size_t a, b;
    double distance_m;
    Vector3f middle;  // display
  };
  std::vector<Conflict> conflicts_now;

  // Pairs closer than D: a red segment between them (their distance is
  // written beside it in the overlay).
  void DrawConflicts(double t, const std::vector<TrackSample>& now) {
    conflicts_now.clear();
    Geometry g;
    const Vector4f red(kConflictColor.x(), kConflictColor.y(), kConflictColor.z(), 0.95f);
    for (size_t i = 0; i < now.size(); ++i) {
      for (size_t j = i + 1; j < now.size(); ++j) {
        const double d = (now[i].position_m - now[j].position_m).norm();
        if (!(d < run.conflict_distance_m)) continue;
        const Vector3f pa = Display(Real(now[i].position_m, t)), pb = Display(Real(now[j].position_m, t));
        Tube(g, {pa, pb}, {red, red}, 2.5f * tube_radius, false);
        conflicts_now.push_back({i, j, d, 0.5f * (pa + pb)});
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

  // ---- Overlay ----------------------------------------------------------
  // Every element is placed with the same rules (label_layout.hpp): inside
  // the image and clear of everything placed before it, trying its
  // candidate places and forms in order and left out when none fits. In
  // order of importance: the time, the scale note, the title, w and the
  // convergence line, the legend, the axis names, the tick labels. Texts
  // that change with time get a box as wide as the run needs, so nothing
  // moves between frames.

  float LineHeight(bool large) const { return static_cast<float>((large ? atlas_large : atlas_small).line_height); }
  const GlyphAtlas& Atlas(bool large) const { return large ? atlas_large : atlas_small; }
  Vector4f Ink() const { return {palette.ink.x(), palette.ink.y(), palette.ink.z(), 1.0f}; }
  Vector4f Faint() const { return {palette.faint.x(), palette.faint.y(), palette.faint.z(), 1.0f}; }
  float Pad() const { return 0.3f * LineHeight(false); }

  static std::string TimeText(double t) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t = %6.2f s", t);
    return buf;
  }
  static std::string WText(const Vector3d& w) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "w = [%.2f, %.2f, %.2f] m\xC2\xB2", w.x(), w.y(), w.z());
    return buf;
  }

  // Places the first candidate that fits; returns its index or -1.
  // Each candidate is (text, x, baseline y, align, large).
  struct Candidate {
    std::string text;
    float x, y, align;
    bool large;
  };
  int PlaceFirst(LabelLayout& layout, const std::vector<Candidate>& cands, PixelRect* box = nullptr) const {
    for (size_t i = 0; i < cands.size(); ++i) {
      const Candidate& c = cands[i];
      const PixelRect r = TextRect(Atlas(c.large), c.text, c.x, c.y, c.align);
      if (layout.TryPlace(r)) {
        if (box) *box = r;
        return static_cast<int>(i);
      }
    }
    return -1;
  }

  void LayOutOverlay() {
    const int W = opt.width, H = opt.height;
    const float m = margin, lh = LineHeight(false);
    LabelLayout layout(W, H, Pad());
    Geometry quads;
    auto quad = [&](const PixelRect& r, const Vector4f& c) {
      for (const auto& p : {Vector3f(r.x0, r.y0, 0), Vector3f(r.x1, r.y0, 0), Vector3f(r.x1, r.y1, 0), Vector3f(r.x0, r.y0, 0),
                            Vector3f(r.x1, r.y1, 0), Vector3f(r.x0, r.y1, 0)}) {
        quads.Add(p, Vector3f::Zero(), c);
      }
    };

    // Time, top right: its box as wide as the run's widest time.
    {
      const std::string widest = TimeText(std::abs(run.t_end_s) >= std::abs(run.t_begin_s) ? run.t_end_s : run.t_begin_s);
      PixelRect r;
      const int k = PlaceFirst(layout, {{widest, W - m, m + atlas_large.ascender, 1.0f, true},
                                        {widest, W - m, m + atlas_small.ascender, 1.0f, false}}, &r);
      if (k >= 0) time_slot = {true, W - m, k == 0 ? m + atlas_large.ascender : m + atlas_small.ascender, k == 0};
    }

    // Scale note, bottom right, on a backing in the background colour (axes
    // and grid lines pass there): one line, or one line per part, long or
    // short forms; the frame's velocity is dropped last.
    {
      char buf[160];
      std::vector<std::pair<std::string, std::string>> parts;  // long, short
      if (view == View::kRelative) {
        const Vector3d& v = run.relative_velocity_mps;
        std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f] m/s", v.x(), v.y(), v.z());
        parts.emplace_back(std::string("frame moves at ") + buf, std::string("frame at ") + buf);
      }
      if (!cruise.aligned) {
        std::snprintf(buf, sizeof buf, "%.0f\xC2\xB0", cruise.heading_rad * 180 / M_PI);
        parts.emplace_back(std::string("along-track: heading ") + buf, std::string("heading ") + buf);
      }
      if (k_stretch != 1.0) {
        std::snprintf(buf, sizeof buf, "%s and z stretched \xC3\x97%g", cruise.name[1].c_str(), k_stretch);
        std::string l = buf;
        std::snprintf(buf, sizeof buf, "%s, z \xC3\x97%g", cruise.name[1].c_str(), k_stretch);
        parts.emplace_back(l, buf);
      }
      std::snprintf(buf, sizeof buf, "\xC3\x97%g", scale_mesh);
      parts.emplace_back(std::string("aircraft drawn ") + buf, std::string("aircraft ") + buf);
      auto join = [&](bool shrt, size_t from) {
        std::string s;
        for (size_t i = from; i < parts.size(); ++i) s += (s.empty() ? "" : ";  ") + (shrt ? parts[i].second : parts[i].first);
        return std::vector<std::string>{s};
      };
      auto stack = [&](bool shrt, size_t from) {
        std::vector<std::string> v;
        for (size_t i = from; i < parts.size(); ++i) v.push_back(shrt ? parts[i].second : parts[i].first);
        return v;
      };
      const size_t essential = view == View::kRelative ? 1 : 0;  // the frame's velocity can go
      const std::vector<std::vector<std::string>> forms{join(false, 0), join(true, 0), stack(false, 0), stack(true, 0),
                                                        stack(true, essential)};
      const float pitch = 1.05f * lh;
      // The bottom line's baseline: the margin above the edge, or less where
      // the margin is too thin for the descenders and the backing.
      const float bottom = std::min(H - m, H - 3 - (lh - atlas_small.ascender));
      for (const auto& lines : forms) {
        // The lines are one block (checked against the rest, not each other).
        std::vector<PixelRect> backs;
        bool ok = true;
        for (size_t i = 0; i < lines.size() && ok; ++i) {
          // Bottom line first, upward.
          const std::string& s = lines[lines.size() - 1 - i];
          const float y = bottom - static_cast<float>(i) * pitch;
          const PixelRect r = TextRect(atlas_small, s, W - m, y, 1.0f);
          const PixelRect back{std::max(0.0f, r.x0 - 4), std::max(0.0f, r.y0 - 2), std::min<float>(W, r.x1 + 4),
                               std::min<float>(H, r.y1 + 2)};
          ok = layout.Fits(r) && layout.Fits(back);
          backs.push_back(back);
        }
        if (!ok) continue;
        for (const PixelRect& b : backs) layout.Reserve(b);
        for (size_t i = 0; i < lines.size(); ++i) {
          const float y = bottom - static_cast<float>(i) * pitch;
          labels.push_back({OverlayKind::kNote, lines[lines.size() - 1 - i], W - m, y, 1.0f, false, Faint()});
          quad(backs[i], Vector4f(opt.background.x(), opt.background.y(), opt.background.z(), 0.85f));
        }
        break;
      }
    }

    // Title, top left: large, small, or the scene's name alone.
    PixelRect title_box{m, m, m, m};
    {
      const std::string frame = view == View::kInertial ? "inertial frame" : "relative-motion frame";
      const std::string full = run.scene + "  \xC2\xB7  " + frame;
      const float yl = m + atlas_large.ascender;
      const std::vector<Candidate> c{{full, m, yl, 0.0f, true}, {full, m, yl, 0.0f, false}, {run.scene, m, yl, 0.0f, false}};
      const int k = PlaceFirst(layout, c, &title_box);
      if (k >= 0) labels.push_back({OverlayKind::kTitle, c[k].text, m, yl, 0.0f, c[k].large, Ink()});
    }

    // w and the convergence line, right-aligned under the time; w as wide
    // as the run's widest, the convergence line long or short.
    float below = time_slot.shown ? time_slot.y - Atlas(time_slot.large).ascender + LineHeight(time_slot.large) : m;
    if (!run.w_t_s.empty()) {
      std::string widest;
      int widest_px = -1;
      for (const Vector3d& w : run.w_m2) {
        std::string s = WText(w);
        const int px = atlas_small.Measure(s);
        if (px > widest_px) widest_px = px, widest = std::move(s);
      }
      const float y = below + Pad() + 1 + atlas_small.ascender;
      if (PlaceFirst(layout, {{widest, W - m, y, 1.0f, false}}) == 0) {
        w_slot = {true, W - m, y, false};
        below = y - atlas_small.ascender + lh;
      }
    }

    // The closest pair's distance, under w, as wide as the largest it
    // reaches (red while it is below the conflict distance).
    if (run.uavs.size() >= 2) {
      double widest = 0;
      for (size_t k = 0; k < run.uavs.front().samples.size(); ++k) {
        std::vector<TrackSample> at;
        for (const auto& u : run.uavs) at.push_back(u.samples[k]);
        widest = std::max(widest, ClosestPair(at));
      }
      const float yc = below + Pad() + 1 + atlas_small.ascender;
      if (PlaceFirst(layout, {{SeparationText(widest), W - m, yc, 1.0f, false}}) == 0) {
        separation_slot = {true, W - m, yc, false};
        below = yc - atlas_small.ascender + lh;
      }
    }
    // The convergence line, once the run has converged.
    if (!run.w_t_s.empty() && run.t_converged_s) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "converged (max w <= %g m\xC2\xB2) at t = %.2f s", run.converged_w_m2, *run.t_converged_s);
      const std::string full = buf;
      std::snprintf(buf, sizeof buf, "converged at t = %.2f s", *run.t_converged_s);
      const std::string shrt = buf;
      const float yc = below + Pad() + 1 + atlas_small.ascender;
      const int k = PlaceFirst(layout, {{full, W - m, yc, 1.0f, false}, {shrt, W - m, yc, 1.0f, false}});
      if (k >= 0) {
        converged_slot = {true, W - m, yc, false};
        converged_text = k == 0 ? full : shrt;
        below = yc - atlas_small.ascender + lh;
      }
    }
    LayOutWind(layout);

    // Legend, top left under the title: swatch, id, role/slot, the leader
    // first. The rows are one block at a fixed pitch; a row that would touch
    // something else moves down; the rows that do not fit are summed up in
    // "... N UAVs in all".
    {
      const float top = std::max(title_box.y1, m + LineHeight(true)) + 10;
      const float box = 0.8f * lh, pitch = 1.05f * lh;
      const size_t all = legend_order.size();
      for (size_t rows = std::min<size_t>(all, 24);; --rows) {
        const bool more = rows < all;
        std::vector<Label> placed;
        std::vector<PixelRect> boxes, swatches;
        std::vector<size_t> swatch_uav;
        float y = top;
        bool ok = true;
        for (size_t r = 0; r < rows + (more ? 1 : 0) && ok; ++r) {
          const bool summary = r == rows;
          std::string text;
          if (summary) {
            text = "... " + std::to_string(all) + " UAVs in all";
          } else {
            const auto& u = run.uavs[legend_order[r]];
            text = u.id + "  " + (u.leader ? std::string("leader") : "slot " + std::to_string(u.slot));
          }
          const float tx = summary ? m : m + box + 8;
          // Rows are checked against what the legend must clear, not
          // against each other (the pitch keeps them apart).
          for (;; y += 0.5f * lh) {
            const PixelRect sw{m, y + 0.15f * lh, m + box, y + 0.15f * lh + box};
            const PixelRect tr = TextRect(atlas_small, text, tx, y + atlas_small.ascender, 0.0f);
            if (tr.y1 > H) {
              ok = false;
              break;
            }
            if (layout.Fits(tr) && (summary || layout.Fits(sw))) {
              boxes.push_back(tr);
              if (!summary) {
                boxes.push_back(sw);
                swatches.push_back(sw);
                swatch_uav.push_back(legend_order[r]);
              }
              placed.push_back({OverlayKind::kLegend, text, tx, y + atlas_small.ascender, 0.0f, false, summary ? Faint() : Ink()});
              break;
            }
          }
          y += pitch;
        }
        if (ok) {
          for (const PixelRect& b : boxes) layout.Reserve(b);
          for (size_t i = 0; i < swatches.size(); ++i) {
            const Vector3f& c = colors[swatch_uav[i]];
            quad(swatches[i], Vector4f(c.x(), c.y(), c.z(), 1.0f));
            legend_swatches.push_back(swatches[i]);
          }
          labels.insert(labels.end(), placed.begin(), placed.end());
          break;
        }
        if (rows == 0) break;
      }
    }

    overlay_quads.Upload(quads.v);
    layout_base = layout;
    if (opt.camera != CameraPreset::kChase) {
      const Camera cam = MakeCamera(run.t_end_s, SamplesAt(run.t_end_s));
      LabelLayout l = layout_base;
      LayOutAxes(l, cam, labels);
    }
  }

  // The wind's box, bottom left (an arrow, then "wind 5.0 m/s"), when the
  // run flew in any.
  void LayOutWind(LabelLayout& layout) {
    bool any = false;
    double fastest = 0;
    for (const auto& u : run.uavs) {
      for (const auto& s : u.samples) any = any || !s.wind_mps.isZero(0.0), fastest = std::max(fastest, s.wind_mps.norm());
    }
    if (!run.has_wind || !any) return;
    const float m = margin, lh = LineHeight(false);
    const float y = opt.height - m - (lh - atlas_small.ascender);
    const float arrow = 2.2f * lh;
    const PixelRect text = TextRect(atlas_small, WindText(fastest), m + arrow, y, 0.0f);
    const PixelRect box{m, std::min(text.y0, y - 1.6f * lh), text.x1, text.y1};
    if (!layout.TryPlace(box)) return;
    wind_slot = {true, m + arrow, y, false};
    wind_arrow_center = {m + 0.5f * arrow, 0.5f * (text.y0 + text.y1)};
  }

  // Axis names and tick labels (real metres) along the three axes: ticks
  // just outside each axis line on the side away from the box, the name
  // further out in a gap between two ticks near the middle (the vertical
  // axis' above its top), or beyond the axis' end. An axis seen end-on (the
  // vertical from the top camera) is left out.
  void LayOutAxes(LabelLayout& layout, const Camera& cam, std::vector<Label>& out) const {
    const int W = opt.width, H = opt.height;
    const float lh = LineHeight(false), gap = 0.35f * lh;
    const Vector3d& lo = real_lo;
    const Vector3d& hi = real_hi;
    auto floor_point = [&](double s, double n) {
      Vector3f p = DisplayTrack({s, n, 0});
      p.z() = floor_z;
      return p;
    };
    // Point on axis a at track value v.
    auto at = [&](int a, double v) {
      if (a == 0) return floor_point(v, lo.y());
      if (a == 1) return floor_point(lo.x(), v);
      Vector3f p = DisplayTrack({lo.x(), hi.y(), v});
      return p;
    };

    const Vector3f ends[3][2] = {{floor_point(lo.x(), lo.y()), floor_point(hi.x(), lo.y())},
                                 {floor_point(lo.x(), lo.y()), floor_point(lo.x(), hi.y())},
                                 {floor_point(lo.x(), hi.y()), DisplayTrack({lo.x(), hi.y(), hi.z()})}};
    // The labels go on the side away from the floor under the point looked at
    // (the floor's centre but for the chase camera).
    const Vector3f floor_centre(cam.target.x(), cam.target.y(), floor_z);
    const std::string names[3] = {cruise.name[0] + " (m)", cruise.name[1] + " (m)", "z (m)"};
    const double signs[3] = {cruise.sign[0], cruise.sign[1], 1.0};
    auto support = [](float w, float h, const Eigen::Vector2f& n) { return 0.5f * (w * std::abs(n.x()) + h * std::abs(n.y())); };
    struct AxisOnScreen {
      bool ok = false;
      Eigen::Vector2f s0, s1, d, n;
      std::vector<std::pair<Eigen::Vector2f, std::string>> ticks;
      float tick_support = 0;
    };
    // Pixel position of a point in front of the camera, on the image or not.
    auto in_front = [&](const Vector3f& p, Eigen::Vector2f& px) {
      const Vector4f c = cam.view_proj * Vector4f(p.x(), p.y(), p.z(), 1.0f);
      if (c.w() <= 0) return false;
      px = {(c.x() / c.w() * 0.5f + 0.5f) * W, (0.5f - c.y() / c.w() * 0.5f) * H};
      return true;
    };
    AxisOnScreen axes[3];
    for (int a = 0; a < 3; ++a) {
      AxisOnScreen& ax = axes[a];
      Eigen::Vector2f ref;
      if (!in_front(floor_centre, ref)) continue;
      // An end behind the camera (the chase camera inside the box): the
      // axis is clipped to the part in front of it.
      Vector3f e0 = ends[a][0], e1 = ends[a][1];
      const float w0 = (cam.view_proj.row(3) * Vector4f(e0.x(), e0.y(), e0.z(), 1.0f))(0);
      const float w1 = (cam.view_proj.row(3) * Vector4f(e1.x(), e1.y(), e1.z(), 1.0f))(0);
      const float w_min = 0.05f * std::max(w0, w1);
      if (w_min <= 0) continue;
      if (w0 < w_min) e0 = e0 + (w_min - w0) / (w1 - w0) * (e1 - e0);
      if (w1 < w_min) e1 = e1 + (w_min - w1) / (w0 - w1) * (e0 - e1);
      if (!in_front(e0, ax.s0) || !in_front(e1, ax.s1)) continue;
      if ((ax.s1 - ax.s0).norm() < 2 * lh) continue;  // seen end-on
      ax.ok = true;
      ax.d = (ax.s1 - ax.s0).normalized();
      ax.n = Eigen::Vector2f(-ax.d.y(), ax.d.x());
      // Floor axes: outward, away from the floor's centre. The vertical
      // axis stands at the box's left corner (back left, or left from the
      // side), often right above the floor's centre: its labels go left.
      if (a == 2 ? ax.n.x() > 0 : ax.n.dot(0.5f * (ax.s0 + ax.s1) - ref) < 0) ax.n = -ax.n;
      const double st = grid_step[a];
      for (double v = std::ceil(lo[a] / st) * st; v <= hi[a] + 1e-9; v += st) {
        Eigen::Vector2f px;
        if (!Project(cam.view_proj, at(a, v), W, H, px)) continue;
        std::string label = FormatTick(signs[a] * v, st);
        ax.tick_support = std::max(ax.tick_support, support(static_cast<float>(atlas_small.Measure(label)), lh, ax.n));
        ax.ticks.emplace_back(px, std::move(label));
      }
    }
    // A text of width w centred at c: its baseline-left corner.
    auto place = [&](LabelLayout& l, OverlayKind kind, const std::string& text, const Eigen::Vector2f& c) {
      const float w = static_cast<float>(atlas_small.Measure(text));
      const float x = c.x() - 0.5f * w, y = c.y() - 0.5f * lh + atlas_small.ascender;
      if (!l.TryPlace(TextRect(atlas_small, text, x, y, 0.0f))) return false;
      out.push_back({kind, text, x, y, 0.0f, false, kind == OverlayKind::kTick ? Faint() : Ink()});
      return true;
    };
    for (int a = 0; a < 3; ++a) {
      const AxisOnScreen& ax = axes[a];
      if (!ax.ok) continue;
      const float w = static_cast<float>(atlas_small.Measure(names[a]));
      const float out_n = ax.tick_support + 3 * gap + support(w, lh, ax.n);
      std::vector<Eigen::Vector2f> cands;
      const Eigen::Vector2f beyond = ax.s1 + (gap + support(w, lh, ax.d)) * ax.d;
      if (a == 2) cands.push_back(beyond);
      // Gaps between ticks, nearest the middle first.
      const double st = grid_step[a], mid = 0.5 * (lo[a] + hi[a]);
      std::vector<double> gaps;
      for (double v = (std::floor(lo[a] / st) + 0.5) * st; v <= hi[a]; v += st) {
        if (v >= lo[a]) gaps.push_back(v);
      }
      if (gaps.empty()) gaps.push_back(mid);
      std::stable_sort(gaps.begin(), gaps.end(), [&](double x, double y) { return std::abs(x - mid) < std::abs(y - mid); });
      for (double v : gaps) {
        Eigen::Vector2f px;
        if (Project(cam.view_proj, at(a, v), W, H, px)) cands.push_back(px + out_n * ax.n);
      }
      if (a != 2) cands.push_back(beyond);
      for (const auto& c : cands) {
        if (place(layout, OverlayKind::kAxisName, names[a], c)) break;
      }
    }
    for (int a = 0; a < 3; ++a) {
      const AxisOnScreen& ax = axes[a];
      if (!ax.ok) continue;
      for (const auto& [px, label] : ax.ticks) {
        const float w = static_cast<float>(atlas_small.Measure(label));
        place(layout, OverlayKind::kTick, label, px + (gap + support(w, lh, ax.n)) * ax.n);
      }
    }
  }

  static std::string SeparationText(double d) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "closest pair %.2f m", d);
    return buf;
  }
  static std::string WindText(double speed) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "wind %.1f m/s", speed);
    return buf;
  }
  static double ClosestPair(const std::vector<TrackSample>& now) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < now.size(); ++i) {
      for (size_t j = i + 1; j < now.size(); ++j) best = std::min(best, (now[i].position_m - now[j].position_m).norm());
    }
    return best;
  }

  // The distance of each conflict beside its segment, where it fits.
  void DrawConflictLabels(const Camera& cam, const std::function<void(const Label&)>& draw) const {
    LabelLayout l = layout_base;
    const Vector4f red(kConflictColor.x(), kConflictColor.y(), kConflictColor.z(), 1.0f);
    for (const Conflict& c : conflicts_now) {
      Eigen::Vector2f px;
      if (!Project(cam.view_proj, c.middle, opt.width, opt.height, px)) continue;
      char buf[48];
      std::snprintf(buf, sizeof buf, "%.1f m", c.distance_m);
      const float gap = Pad() + 4;
      const std::vector<Candidate> cands{{buf, px.x() + gap, px.y() - gap, 0.0f, false},
                                         {buf, px.x() - gap, px.y() - gap, 1.0f, false},
                                         {buf, px.x() + gap, px.y() + gap + atlas_small.ascender, 0.0f, false},
                                         {buf, px.x() - gap, px.y() + gap + atlas_small.ascender, 1.0f, false}};
      const int k = PlaceFirst(l, cands);
      if (k >= 0) draw({OverlayKind::kConflict, buf, cands[k].x, cands[k].y, cands[k].align, false, red});
    }
  }

  // The mean wind over the UAVs as an arrow (its direction on the screen)
  // and its speed, in the box reserved for it.
  void DrawWind(const Camera& cam, double t, const std::vector<TrackSample>& now, const std::function<void(const Label&)>& draw) {
    Vector3d w = Vector3d::Zero(), c = Vector3d::Zero();
    for (const TrackSample& s : now) w += s.wind_mps / static_cast<double>(now.size()), c += s.position_m / static_cast<double>(now.size());
    draw({OverlayKind::kWind, WindText(w.norm()), wind_slot.x, wind_slot.y, 0.0f, false, Ink()});
    const double speed = w.norm();
    if (speed < 1e-6) return;
    // The wind's horizontal direction as the camera shows it (a wind vane;
    // the vertical part, turbulence mostly, would point it at the sky): two
    // points of the scene 10 m apart along it, projected.
    const Vector3d horizontal(w.x(), w.y(), 0.0);
    const Vector3d along = horizontal.norm() > 1e-6 ? horizontal : w;
    Eigen::Vector2f p0, p1;
    const Vector3d step = 10.0 * along / along.norm();
    if (!Project(cam.view_proj, Display(Real(c, t)), opt.width, opt.height, p0) ||
        !Project(cam.view_proj, Display(Real(c, t) + step), opt.width, opt.height, p1) || (p1 - p0).norm() < 1e-3f) {
      return;
    }
    const Eigen::Vector2f dir = (p1 - p0).normalized(), side(-dir.y(), dir.x());
    const float lh = LineHeight(false), half = 0.9f * lh, width = 0.09f * lh;
    const Eigen::Vector2f mid(wind_arrow_center.x(), wind_arrow_center.y());
    const Eigen::Vector2f tail = mid - half * dir, neck = mid + 0.35f * half * dir, tip = mid + half * dir;
    Geometry g;
    const Vector4f ink = Ink();
    auto tri = [&](const Eigen::Vector2f& a, const Eigen::Vector2f& b, const Eigen::Vector2f& d) {
      for (const auto& q : {a, b, d}) g.Add(Vector3f(q.x(), q.y(), 0), Vector3f::Zero(), ink);
    };
    tri(tail + width * side, tail - width * side, neck - width * side);
    tri(tail + width * side, neck - width * side, neck + width * side);
    tri(neck + 3.5f * width * side, neck - 3.5f * width * side, tip);
    wind_arrow.Upload(g.v);
  }

  void DrawOverlay(const Camera& cam, double t, const std::vector<TrackSample>& now) {
    const GlApi& gl = Gl();
    gl.Disable(GL_DEPTH_TEST);
    const int W = opt.width, H = opt.height;
    overlay_items.clear();
    auto draw = [&](const Label& l) {
      (l.large ? *text_large : *text_small).Add(l.text, l.x, l.y, l.color, l.align);
      overlay_items.push_back({l.kind, l.text, TextRect(Atlas(l.large), l.text, l.x, l.y, l.align)});
    };
    for (const PixelRect& r : legend_swatches) overlay_items.push_back({OverlayKind::kSwatch, "", r});
    for (const Label& l : labels) draw(l);
    if (time_slot.shown) draw({OverlayKind::kTime, TimeText(t), time_slot.x, time_slot.y, 1.0f, time_slot.large, Ink()});
    if (w_slot.shown) draw({OverlayKind::kW, WText(WAt(run, t)), w_slot.x, w_slot.y, 1.0f, false, Ink()});
    if (converged_slot.shown && t >= *run.t_converged_s) {
      draw({OverlayKind::kConverged, converged_text, converged_slot.x, converged_slot.y, 1.0f, false, Faint()});
    }
    if (separation_slot.shown && now.size() >= 2) {
      const double d = ClosestPair(now);
      const Vector4f c = d < run.conflict_distance_m ? Vector4f(kConflictColor.x(), kConflictColor.y(), kConflictColor.z(), 1.0f) : Ink();
      draw({OverlayKind::kSeparation, SeparationText(d), separation_slot.x, separation_slot.y, 1.0f, false, c});
    }
    wind_arrow.Upload({});
    if (wind_slot.shown) DrawWind(cam, t, now, draw);
    DrawConflictLabels(cam, draw);
    if (opt.camera == CameraPreset::kChase) {
      // The chase camera moves: its axes are laid out anew in every frame.
      LabelLayout l = layout_base;
      std::vector<Label> axis_labels;
      LayOutAxes(l, cam, axis_labels);
      for (const Label& a : axis_labels) draw(a);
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
    overlay_quads.Draw(GL_TRIANGLES);
    wind_arrow.Draw(GL_TRIANGLES);
    text_small->Flush(W, H);
    text_large->Flush(W, H);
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
