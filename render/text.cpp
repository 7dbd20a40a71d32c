#include "render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <stdexcept>

#include "render/gl_objects.hpp"

namespace uavform::render {
namespace {

const char* kTextVs = R"(#version 450 core
layout(location = 0) in vec2 pos_px;
layout(location = 1) in vec2 uv;
layout(location = 2) in vec4 color;
uniform vec2 viewport;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = uv;
  v_color = color;
  gl_Position = vec4(pos_px.x / viewport.x * 2.0 - 1.0, 1.0 - pos_px.y / viewport.y * 2.0, 0.0, 1.0);
})";

const char* kTextFs = R"(#version 450 core
in vec2 v_uv;
in vec4 v_color;
uniform sampler2D atlas;
out vec4 frag;
void main() {
  float a = texture(atlas, v_uv).r;
  frag = vec4(v_color.rgb, v_color.a * a);
})";

struct FtLibrary {
  FT_Library lib = nullptr;
  FtLibrary() {
    if (FT_Init_FreeType(&lib)) throw std::runtime_error("BuildGlyphAtlas(): FT_Init_FreeType failed");
  }
  ~FtLibrary() { FT_Done_FreeType(lib); }
};
struct FtFace {
  FT_Face face = nullptr;
  ~FtFace() {
    if (face) FT_Done_Face(face);
  }
};

}  // namespace

std::filesystem::path DefaultFontPath() { return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"; }

std::string FreeTypeVersion() {
  FtLibrary ft;
  FT_Int major = 0, minor = 0, patch = 0;
  FT_Library_Version(ft.lib, &major, &minor, &patch);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}

std::vector<unsigned> DecodeLatin1(const std::string& s) {
  std::vector<unsigned> out;
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out.push_back(c);
    } else if ((c & 0xE0) == 0xC0 && i + 1 < s.size()) {
      const unsigned cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[++i]) & 0x3Fu);
      out.push_back(cp >= 0xA0 && cp < 0x100 ? cp : '?');
    } else {
      while (i + 1 < s.size() && (static_cast<unsigned char>(s[i + 1]) & 0xC0) == 0x80) ++i;
      out.push_back('?');
    }
  }
  return out;
}

int GlyphAtlas::Measure(const std::string& s) const {
  int w = 0;
  for (unsigned c : DecodeLatin1(s)) w += glyphs[c].advance;
  return w;
}

GlyphAtlas BuildGlyphAtlas(const std::filesystem::path& font, int pixel_size) {
  FtLibrary ft;
  FtFace f;
  if (const FT_Error e = FT_New_Face(ft.lib, font.c_str(), 0, &f.face)) {
    throw std::runtime_error("BuildGlyphAtlas(): cannot load font " + font.string() + " (FreeType error " +
                             std::to_string(e) + ")");
  }
  FT_Set_Pixel_Sizes(f.face, 0, pixel_size);
  GlyphAtlas a;
  a.ascender = static_cast<int>(f.face->size->metrics.ascender >> 6);
  a.line_height = static_cast<int>(f.face->size->metrics.height >> 6);
  // Shelf packing into a 512-pixel-wide atlas.
  a.width = 512;
  const int pad = 1;
  int x = pad, y = pad, shelf = 0;
  struct Bitmap {
    int w, h;
    std::vector<uint8_t> px;
  };
  std::array<Bitmap, 256> bitmaps{};
  for (int c = 32; c < 256; ++c) {
    if (c >= 127 && c < 0xA0) continue;
    if (FT_Load_Char(f.face, c, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = f.face->glyph;
    Bitmap& b = bitmaps[c];
    b.w = static_cast<int>(g->bitmap.width);
    b.h = static_cast<int>(g->bitmap.rows);
    b.px.resize(static_cast<size_t>(b.w) * b.h);
    for (int r = 0; r < b.h; ++r) {
      std::copy_n(g->bitmap.buffer + r * g->bitmap.pitch, b.w, b.px.data() + r * b.w);
    }
    if (x + b.w + pad > a.width) {
      x = pad;
      y += shelf + pad;
      shelf = 0;
    }
    GlyphAtlas::Glyph& gl = a.glyphs[c];
    gl = {x, y, b.w, b.h, g->bitmap_left, g->bitmap_top, static_cast<int>(g->advance.x >> 6)};
    x += b.w + pad;
    shelf = std::max(shelf, b.h);
  }
  a.height = y + shelf + pad;
  a.coverage.assign(static_cast<size_t>(a.width) * a.height, 0);
  for (int c = 32; c < 256; ++c) {
    const auto& g = a.glyphs[c];
    for (int r = 0; r < g.h; ++r) {
      std::copy_n(bitmaps[c].px.data() + r * g.w, g.w, a.coverage.data() + (g.y + r) * a.width + g.x);
    }
  }
  return a;
}

struct TextRenderer::Impl {
  ShaderProgram program{"text", kTextVs, kTextFs};
  VertexBuffer quads{{2, 2, 4}};
  Texture2D texture;
  std::vector<float> verts;
  Impl(const GlyphAtlas& a) : texture(a.width, a.height, a.coverage) {}
};

TextRenderer::TextRenderer(const GlyphAtlas& atlas) : atlas_(atlas), impl_(std::make_unique<Impl>(atlas_)) {}
TextRenderer::~TextRenderer() = default;

void TextRenderer::Add(const std::string& s, float x, float y, const Eigen::Vector4f& c, float align) {
  float pen = x - align * static_cast<float>(atlas_.Measure(s));
  pen = std::round(pen);
  y = std::round(y);
  const float iw = 1.0f / atlas_.width, ih = 1.0f / atlas_.height;
  for (unsigned ch : DecodeLatin1(s)) {
    const auto& g = atlas_.glyphs[ch];
    const float x0 = pen + g.bearing_x, y0 = y - g.bearing_y, x1 = x0 + g.w, y1 = y0 + g.h;
    const float u0 = g.x * iw, v0 = g.y * ih, u1 = (g.x + g.w) * iw, v1 = (g.y + g.h) * ih;
    const float q[6][4] = {{x0, y0, u0, v0}, {x1, y0, u1, v0}, {x1, y1, u1, v1},
                           {x0, y0, u0, v0}, {x1, y1, u1, v1}, {x0, y1, u0, v1}};
    for (const auto& v : q) impl_->verts.insert(impl_->verts.end(), {v[0], v[1], v[2], v[3], c[0], c[1], c[2], c[3]});
    pen += g.advance;
  }
}

void TextRenderer::Flush(int w, int h) {
  if (impl_->verts.empty()) return;
  const GlApi& gl = Gl();
  impl_->program.Use();
  gl.Uniform2f(impl_->program.Uniform("viewport"), static_cast<float>(w), static_cast<float>(h));
  gl.Uniform1i(impl_->program.Uniform("atlas"), 0);
  impl_->texture.Bind(0);
  impl_->quads.Upload(impl_->verts);
  impl_->quads.Draw(GL_TRIANGLES);
  impl_->verts.clear();
}

}  // namespace uavform::render
