#pragma once
/// @file overlay_layout.hpp
/// What the overlay says and where each text and box goes, GL-free (pixels,
/// x right, y down). Every element is placed by label_layout.hpp's rule, in
/// order of importance: the time, the scale note, the title, w, the closest
/// pair's distance and the convergence line, the wind box, the legend, the
/// axis names, the tick labels. Texts that change with time get a box as
/// wide as the run needs (a Slot), so nothing moves between frames; the
/// renderer fills the slots per frame with TimeText, WText, SeparationText
/// and WindText.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "render/label_layout.hpp"
#include "render/text.hpp"
#include "render/view_frames.hpp"
#include "run/run_data.hpp"

namespace uavform::render {

/// One element of the overlay as drawn: a text or a legend swatch and the
/// pixel box it covers.
enum class OverlayKind { kTitle, kTime, kW, kConverged, kLegend, kSwatch, kNote, kAxisName, kTick, kSeparation, kWind, kConflict };
struct OverlayItem {
  OverlayKind kind;
  std::string text;  ///< empty for a swatch
  PixelRect box;
  int axis = -1;     ///< a tick's or axis name's axis: 0 along-track, 1 cross-track, 2 vertical
};

/// A text at a fixed place: baseline at y; x is its left end, centre or
/// right end for align 0, 0.5, 1; in the large or the small font.
struct OverlayLabel {
  OverlayKind kind;
  std::string text;
  float x, y, align;
  bool large;
  Eigen::Vector4f color;
  int axis = -1;  ///< a tick's or axis name's axis (OverlayItem::axis)
};

/// Where a text that changes from frame to frame goes: right-aligned at x
/// (the wind's: left-aligned), baseline y.
struct OverlaySlot {
  bool shown = false;
  float x = 0, y = 0;
  bool large = false;
};

/// A filled rectangle drawn under the text: the note's backing, a swatch.
struct OverlayQuad {
  PixelRect box;
  Eigen::Vector4f color;
};

/// Fonts, margin and colours of the overlay.
struct OverlayStyle {
  const GlyphAtlas* small_font = nullptr;
  const GlyphAtlas* large_font = nullptr;
  float margin_px = 4;
  Eigen::Vector4f ink{0, 0, 0, 1}, faint{0, 0, 0, 1};
  Eigen::Vector4f conflict{0.86f, 0.10f, 0.12f, 1};  ///< text of pairs closer than D (OverlayColors::conflict_text)
  Eigen::Vector3f background{1, 1, 1};

  const GlyphAtlas& Font(bool large) const { return large ? *large_font : *small_font; }
  float LineHeight(bool large) const { return static_cast<float>(Font(large).line_height); }
  /// The clearance kept around every box.
  float Pad() const { return 0.3f * LineHeight(false); }
};

/// What the note and the legend describe besides the run.
struct OverlayScene {
  View view = View::kInertial;
  CruiseFrame cruise;
  double stretch = 1;                     ///< k of the display mapping
  double mesh_scale = 1;                  ///< the aircraft's visibility scale
  std::vector<Eigen::Vector3f> uav_colors;  ///< per run.uavs entry
};

/// The overlay laid out once per run: fixed texts, boxes, and the slots.
struct OverlayPlan {
  std::vector<OverlayLabel> labels;  ///< note, title, legend rows
  std::vector<OverlayQuad> quads;    ///< note backings, then swatches
  std::vector<PixelRect> legend_swatches;
  OverlaySlot time, w, separation, converged, wind;
  std::string converged_text;
  Eigen::Vector2f wind_arrow_center_px = Eigen::Vector2f::Zero();
  LabelLayout taken{1, 1, 0};  ///< every box above: what the axes' and conflicts' labels must clear
};

OverlayPlan LayOutOverlay(const run::RunData& run, const OverlayScene& scene, const OverlayStyle& style, int width_px,
                          int height_px);

/// The box the grid spans and its axes, in track and display coordinates:
/// along-track on the floor's front edge (n = lo), cross-track on its left
/// edge (s = lo), vertical up the back-left corner (s = lo, n = hi).
struct AxesBox {
  Eigen::Vector3d lo_track_m = Eigen::Vector3d::Zero(), hi_track_m = Eigen::Vector3d::Zero();
  DisplayMapping display;
  float floor_z = 0;                   ///< display z of the floor (below the box)
  double grid_step_m[3] = {1, 1, 1};   ///< along-track, cross-track, vertical
  CruiseFrame cruise;

  Eigen::Vector3f FloorPoint(double s_m, double n_m) const;
  /// The point of axis a (0, 1, 2) at track value v_m.
  Eigen::Vector3f OnAxis(int a, double v_m) const;
  /// Axis a's two ends, display coordinates.
  Eigen::Vector3f AxisEnd(int a, int end) const;
};

/// Axis names and tick labels (real metres) along the three axes as the
/// camera shows them, axis by axis, each clear of everything layout holds
/// (the caller reserves the aircraft and rings of the frame there):
///  - ticks just outside each axis line, on the side away from the floor
///    under the camera's target (the vertical axis': the other side when
///    nothing fits there; a floor axis' other side is under the flight);
///  - no tick near a corner the axis shares with another drawn axis: 1.5
///    line heights from the floor's corner, 1.5 line heights and the axis'
///    widest label from the vertical axis' foot (for both floor axes), so
///    that no floor tick is read as a height;
///  - the ticks drawn are an unbroken, evenly spaced run of grid lines, at
///    least two: the longest run that fits; when none does, every 2nd,
///    5th, 10th, ... grid line is labelled instead (from whichever of the
///    first ones fits: 490, 510 if 500 alone is a multiple of 20), never a
///    sequence with a hole;
///  - the name further out in a gap between two ticks near the middle on
///    the outward side (the vertical axis' above its top), or beyond the
///    axis' end; left out when the ticks fit only without it.
/// An axis seen end-on is left out. Appends to out.
void LayOutAxes(const AxesBox& box, const Camera& camera, const OverlayStyle& style, int width_px, int height_px,
                LabelLayout& layout, std::vector<OverlayLabel>& out);

/// A conflicting pair's distance beside the middle of its segment (pixels),
/// right-above, left-above, right-below or left-below, where it fits.
struct ConflictOnScreen {
  Eigen::Vector2f middle_px;
  double distance_m;
};
std::vector<OverlayLabel> LayOutConflictLabels(const std::vector<ConflictOnScreen>& conflicts, const OverlayStyle& style,
                                               LabelLayout layout);

std::string TimeText(double t_s);                ///< "t =  12.34 s"
std::string WText(const Eigen::Vector3d& w_m2);  ///< "w = [1.00, 2.00, 3.00] m²"
/// The closest pair of samples: their indices and distance (m); a = b = -1
/// and infinity for fewer than two.
struct ClosestPair {
  int a = -1, b = -1;
  double distance_m = 0;
};
ClosestPair ClosestPairOf(const std::vector<run::TrackSample>& now);
double ClosestPairDistance(const std::vector<run::TrackSample>& now);  ///< ClosestPairOf(now).distance_m
/// "closest pair 5.12 m (s3, s5)", the ids of run.uavs[a] and [b].
std::string SeparationText(const run::RunData& run, const ClosestPair& p);
std::string WindText(double speed_mps);          ///< "wind 5.0 m/s"

}  // namespace uavform::render
