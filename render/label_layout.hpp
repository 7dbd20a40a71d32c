#pragma once
/// @file label_layout.hpp
/// Where the overlay's text goes. Every element (time, scale note, title, w,
/// convergence line, legend rows and swatches, axis names, tick labels) is
/// placed by the same rule, most important first: a box is taken only if it
/// lies inside the image and keeps a clearance from every box taken before;
/// otherwise the element tries its next place or form, and is left out when
/// none fits. So text never overlaps other text or leaves the image, and
/// small frames show fewer elements. GL-free.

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
  /// pad_px: the clearance kept between a placed box and anything else.
  LabelLayout(int width_px, int height_px, float pad_px);
  /// Records r as occupied, whatever it overlaps.
  void Reserve(const PixelRect& r);
  /// True if r lies inside the image and clear of every recorded rectangle.
  bool Fits(const PixelRect& r) const;
  /// Records r and returns true if it Fits; otherwise returns false and
  /// records nothing.
  bool TryPlace(const PixelRect& r);
  const std::vector<PixelRect>& placed() const { return placed_; }

 private:
  int width_ = 0, height_ = 0;
  float pad_ = 0;
  std::vector<PixelRect> placed_;
};

}  // namespace uavform::render
