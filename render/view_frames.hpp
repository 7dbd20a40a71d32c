#pragma once
/// @file view_frames.hpp
/// The frames a drawn point passes through, GL-free.
///  1. inertial: the run's x, y, z in metres (z up), as the run folder stores them;
///  2. view: inertial, or for View::kRelative the position relative to the
///     frame moving at the cruise velocity (run::RelativePosition), metres;
///  3. track: the view frame turned about z by the cruise heading h,
///       s = x cos h + y sin h   (along-track),
///       n = -x sin h + y cos h  (cross-track),   z unchanged, metres;
///  4. display: track minus the scene's centre, with n and z multiplied by
///     the stretch k (drawing units; along-track stays metres).
/// Cameras map display coordinates to pixels (x right, y down).

#include <Eigen/Core>
#include <string>

#include "run/run_data.hpp"

namespace uavform::render {

/// Which frame the positions are drawn in (frame 2 above).
enum class View { kInertial, kRelative };
const char* ToString(View v);

/// View to track coordinates. When h is within 5 deg of a multiple of 90 deg
/// it is snapped to it: s and n are then world x or y up to sign, and the axes
/// are named and labelled as such; otherwise they are "along-track" and
/// "cross-track" and the overlay's note states h.
struct CruiseFrame {
  double heading_rad = 0, cos_h = 1, sin_h = 0;
  bool aligned = true;               ///< h snapped to a multiple of 90 deg
  std::string name[2] = {"x", "y"};  ///< what track s and n are called on the axes
  double sign[2] = {1, 1};           ///< world value = sign * track value (aligned frames)

  Eigen::Vector3d TrackFromView(const Eigen::Vector3d& view_m) const {
    return {view_m.x() * cos_h + view_m.y() * sin_h, -view_m.x() * sin_h + view_m.y() * cos_h, view_m.z()};
  }
};

/// The cruise heading is that of the relative frame's velocity; for a frame
/// at rest, the leader's way from its first to its last sample.
CruiseFrame MakeCruiseFrame(const run::RunData& run);

/// Track to display coordinates.
struct DisplayMapping {
  Eigen::Vector3d center_track_m = Eigen::Vector3d::Zero();
  double stretch = 1;  ///< k: cross-track and vertical, against along-track

  Eigen::Vector3f DisplayFromTrack(const Eigen::Vector3d& track_m) const {
    const Eigen::Vector3d d = track_m - center_track_m;
    return {static_cast<float>(d.x()), static_cast<float>(stretch * d.y()), static_cast<float>(stretch * d.z())};
  }
};

/// A camera: display coordinates to clip space, with the eye and the point
/// looked at in display coordinates.
struct Camera {
  Eigen::Matrix4f view_proj;
  Eigen::Vector3f eye;
  Eigen::Vector3f target;
};

/// Pixel position (x right, y down) of display point p under view_proj, if it
/// lies in front of the camera and within 50 px of a w x h image.
bool ProjectToPixels(const Eigen::Matrix4f& view_proj, const Eigen::Vector3f& p, int w, int h, Eigen::Vector2f& px);

}  // namespace uavform::render
