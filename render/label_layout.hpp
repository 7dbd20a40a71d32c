#pragma once
/// @file label_layout.hpp
/// Where the overlay's text goes. Required text (title, time, w, legend,
/// scale note, axis names) is reserved first; optional labels (axis ticks)
/// are then placed only where they stay inside the image and clear of
/// everything already placed, so that at small sizes or with crowded axes a
/// tick label is left out rather than drawn over another label. GL-free.

#include <string>
#include <vector>

#include "render/text.hpp"

namespace uavform::render {

/// Axis-aligned pixel rectangle, y down, [x0, x1) x [y0, y1).
struct PixelRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  /// True if the rectangles, each grown by pad on every side, intersect.
  bool Overlaps(const PixelRect& o, float pad) const;
};

/// The box TextRenderer::Add(s, x, y, ..., align) covers: the string's
/// advance width, from the ascender above the baseline to the line's bottom.
PixelRect TextRect(const GlyphAtlas& atlas, const std::string& s, float x, float y, float align);

class LabelLayout {
 public:
  /// pad_px: the clearance kept between an optional label and anything else.
  LabelLayout(int width_px, int height_px, float pad_px);
  /// Records r as occupied, whatever it overlaps.
  void Reserve(const PixelRect& r);
  /// Records r and returns true if it lies inside the image and clear of
  /// every recorded rectangle; otherwise returns false and records nothing.
  bool TryPlace(const PixelRect& r);
  const std::vector<PixelRect>& placed() const { return placed_; }

 private:
  int width_ = 0, height_ = 0;
  float pad_ = 0;
  std::vector<PixelRect> placed_;
};

}  // namespace uavform::render
