#include "render/view_frames.hpp"

#include <cmath>

namespace uavform::render {
namespace {

constexpr double kAxisSnapRad = 5.0 * M_PI / 180;

}  // namespace

const char* ToString(View v) { return v == View::kInertial ? "inertial" : "relative"; }

CruiseFrame MakeCruiseFrame(const run::RunData& run) {
  Eigen::Vector2d v = run.relative_velocity_mps.head<2>();
  if (v.norm() < 1e-6) {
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

bool ProjectToPixels(const Eigen::Matrix4f& view_proj, const Eigen::Vector3f& p, int w, int h, Eigen::Vector2f& px) {
  const Eigen::Vector4f c = view_proj * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f);
  if (c.w() <= 0) return false;
  px = {(c.x() / c.w() * 0.5f + 0.5f) * w, (0.5f - c.y() / c.w() * 0.5f) * h};
  return px.x() > -50 && px.x() < w + 50 && px.y() > -50 && px.y() < h + 50;
}

}  // namespace uavform::render
