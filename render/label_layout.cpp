#include "render/label_layout.hpp"

namespace uavform::render {

bool PixelRect::Overlaps(const PixelRect& o, float pad) const {
  return x0 - pad < o.x1 + pad && o.x0 - pad < x1 + pad && y0 - pad < o.y1 + pad && o.y0 - pad < y1 + pad;
}

PixelRect TextRect(const GlyphAtlas& atlas, const std::string& s, float x, float y, float align) {
  const float w = static_cast<float>(atlas.Measure(s));
  const float left = x - align * w;
  const float top = y - static_cast<float>(atlas.ascender);
  return {left, top, left + w, top + static_cast<float>(atlas.line_height)};
}

LabelLayout::LabelLayout(int width_px, int height_px, float pad_px) : width_(width_px), height_(height_px), pad_(pad_px) {}

void LabelLayout::Reserve(const PixelRect& r) { placed_.push_back(r); }

bool LabelLayout::Fits(const PixelRect& r) const {
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > static_cast<float>(width_) || r.y1 > static_cast<float>(height_)) return false;
  for (const PixelRect& p : placed_) {
    // Each side keeps half the clearance, so two rectangles end up pad apart.
    if (r.Overlaps(p, 0.5f * pad_)) return false;
  }
  return true;
}

bool LabelLayout::TryPlace(const PixelRect& r) {
  if (!Fits(r)) return false;
  placed_.push_back(r);
  return true;
}

}  // namespace uavform::render
