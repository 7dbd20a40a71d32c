#pragma once
/// @file frame_renderer.hpp
/// Draws one frame of a run: each UAV as the aircraft mesh posed by its
/// heading psi, pitch attitude gamma + alpha and bank sigma (pose.hpp:
/// positive sigma rolls the lift toward +y, the centre of the turn it
/// causes), a fading trail tube, a ground shadow and drop line, a ground
/// grid, axes with tick labels in metres, a red segment between a pair
/// closer than the conflict distance, and the overlay (overlay_layout.hpp).
///
/// Views, both drawn in track coordinates (view_frames.hpp: display x along
/// the heading of the relative frame's velocity, y to its left, z up), so a
/// flight in any direction is framed as one along +x:
///  - kInertial: the whole flight in the inertial frame. Cross-track and
///    vertical are stretched by a common factor (shown on the image) so that
///    a 30 m formation is visible along a 1.2 km flight, as in the paper's
///    Fig. 4. The aircraft are posed along their drawn (stretched) paths.
///  - kRelative: positions relative to the frame moving at the cruise
///    velocity (origin from summary.json), true aspect unless a stretch is
///    asked for (then shown), with the target slots drawn as rings around
///    the leader (Fig. 5).
/// Cameras: auto and chase are perspective; top and side orthographic. The
/// auto camera is framed to the image's aspect and, where the legend would
/// cover the flight, beside it; the top camera turns a long flight up a
/// portrait image (docs/rendering.md, "Framing").
/// The aircraft is drawn larger than life by a visibility scale, shown on the
/// image: at true scale a 3 m aircraft over a 1.2 km flight is one pixel.
/// The automatic scale keeps neighbours apart unless that would make them
/// too small to see (docs/rendering.md, "Aircraft scale").
/// The overlay's text is laid out by overlay_layout.hpp with
/// label_layout.hpp's rule: nothing overlaps other text or leaves the image.

#include <memory>
#include <string>
#include <vector>

#include "image/rgb_image.hpp"
#include "render/label_layout.hpp"
#include "render/mesh.hpp"
#include "render/overlay_layout.hpp"
#include "render/view_frames.hpp"
#include "run/run_data.hpp"

namespace uavform::render {

// A run as the renderer sees it: read from a run folder by run/ (the
// renderer never runs physics).
using run::LoadRunFolder;
using run::RunData;
using run::TrackSample;
using run::UavTrack;

enum class CameraPreset { kAuto, kChase, kTop, kSide };
CameraPreset ParseCamera(const std::string& s);  ///< auto|chase|top|side; throws otherwise

struct RenderOptions {
  int width = 1280, height = 720;
  int msaa_samples = 4;              ///< clamped to GL_MAX_SAMPLES
  double trail_s = 0;                ///< trail length; 0 = the whole flight so far
  Eigen::Vector3f background{1.0f, 1.0f, 1.0f};
  CameraPreset camera = CameraPreset::kAuto;
  double mesh_scale = 0;             ///< visibility scale; 0 = automatic (printed on the image)
  double stretch = 0;                ///< cross-track and vertical stretch, either view; 0 = automatic, 1 = true aspect
  bool overlay = true;               ///< legend, time, w, axes labels
};

/// Time spent per stage, accumulated over Render() calls (seconds).
struct RenderTimings {
  double draw_s = 0, readback_s = 0;
  int frames = 0;
};

class FrameRenderer {
 public:
  /// Needs a current GlContext. mesh must already be normalised (NormalizeMesh).
  FrameRenderer(const RunData& run, const MeshData& mesh, View view, const RenderOptions& options);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  /// Renders the state at time t into img (top-down RGB).
  void Render(double t_s, image::RgbImage& img);
  const RenderTimings& timings() const { return timings_; }
  double mesh_scale() const;
  double stretch() const;
  /// Samples per pixel of the framebuffer as allocated by the driver.
  int msaa_samples() const;
  /// The overlay of the last Render() (empty before the first, or without overlay).
  const std::vector<OverlayItem>& overlay_items() const;
  /// The aircraft's and slot rings' boxes on the image in the last Render(),
  /// which the axes' labels keep clear of.
  const std::vector<PixelRect>& scene_boxes() const;
  /// The grid's box and its axes (for checks of where the axes are drawn).
  const AxesBox& axes_box() const;
  /// The camera of the last Render().
  const Camera& camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderTimings timings_;
};

}  // namespace uavform::render
