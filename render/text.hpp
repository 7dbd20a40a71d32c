#pragma once
/// @file text.hpp
/// Screen-space text through FreeType: printable Latin-1 (UTF-8 input; the
/// degree sign, superscript two and the multiplication sign are in it)
/// rasterised once into a glyph atlas at a given pixel size, drawn as
/// textured quads. Other code points draw as '?'.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace uavform::render {

/// The font the renderer uses: DejaVu Sans from fonts-dejavu-core.
std::filesystem::path DefaultFontPath();

/// The FreeType library's version at run time, "2.12.1" (its rasteriser
/// shapes every glyph, so another version can change the text's pixels).
std::string FreeTypeVersion();

/// Glyph metrics and coverage for one pixel size (GL-free; testable alone).
/// Decodes UTF-8 into Latin-1 code points ('?' for anything else).
std::vector<unsigned> DecodeLatin1(const std::string& utf8);

struct GlyphAtlas {
  struct Glyph {
    int x = 0, y = 0, w = 0, h = 0;  ///< rectangle in the atlas
    int bearing_x = 0, bearing_y = 0, advance = 0;
  };
  int width = 0, height = 0;
  int ascender = 0, line_height = 0;
  std::vector<uint8_t> coverage;  ///< width * height, top-down
  std::array<Glyph, 256> glyphs{};
  /// Width in pixels of the UTF-8 string s.
  int Measure(const std::string& s) const;
};

/// Throws std::runtime_error with FreeType's error code if the font cannot be read.
GlyphAtlas BuildGlyphAtlas(const std::filesystem::path& font, int pixel_size);

class TextRenderer {
 public:
  TextRenderer(const GlyphAtlas& atlas);
  ~TextRenderer();
  TextRenderer(const TextRenderer&) = delete;
  TextRenderer& operator=(const TextRenderer&) = delete;

  /// Queues s with its baseline-left (or, with align = 0.5 / 1, centre / right)
  /// at pixel (x, y) from the top-left, in colour rgba.
  void Add(const std::string& s, float x, float y, const Eigen::Vector4f& rgba, float align = 0.0f);
  /// Draws and clears the queue for a viewport of w x h pixels.
  void Flush(int w, int h);
  const GlyphAtlas& atlas() const { return atlas_; }

 private:
  struct Impl;
  GlyphAtlas atlas_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavform::render
