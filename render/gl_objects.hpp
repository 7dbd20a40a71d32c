#pragma once
/// @file gl_objects.hpp
/// Move-only owners of GL objects (programs, buffers, vertex arrays,
/// textures) and the multisampled framebuffer the renderer draws into.
/// Use them only while the GlContext that made them is current.

#include <cstdint>
#include <string>
#include <vector>

#include "render/gl_api.hpp"

namespace uavform::render {

/// A linked vertex + fragment program. Throws with the driver's log on failure.
class ShaderProgram {
 public:
  ShaderProgram(const char* name, const char* vertex_src, const char* fragment_src);
  ~ShaderProgram();
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;
  void Use() const;
  GLint Uniform(const char* name) const;
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
};

/// A vertex array with one interleaved float buffer and optional indices.
class VertexBuffer {
 public:
  /// attribute_sizes: floats per attribute, in location order (e.g. {3, 3}).
  explicit VertexBuffer(std::vector<int> attribute_sizes);
  ~VertexBuffer();
  VertexBuffer(const VertexBuffer&) = delete;
  VertexBuffer& operator=(const VertexBuffer&) = delete;
  void Upload(const std::vector<float>& vertices, const std::vector<uint32_t>& indices = {});
  /// Draws everything uploaded (indexed if indices were given).
  void Draw(GLenum mode) const;
  int vertex_count() const { return vertex_count_; }

 private:
  GLuint vao_ = 0, vbo_ = 0, ebo_ = 0;
  int stride_floats_ = 0;
  int vertex_count_ = 0, index_count_ = 0;
};

/// A single-channel 8-bit texture (the glyph atlas).
class Texture2D {
 public:
  Texture2D(int width, int height, const std::vector<uint8_t>& r8);
  ~Texture2D();
  Texture2D(const Texture2D&) = delete;
  Texture2D& operator=(const Texture2D&) = delete;
  void Bind(int unit) const;

 private:
  GLuint id_ = 0;
};

/// Multisampled colour + depth renderbuffers (single-sample ones for 1
/// sample), resolved by a blit into a single-sample framebuffer and read back
/// as top-down RGB rows.
class Framebuffer {
 public:
  /// samples is clamped to 1..GL_MAX_SAMPLES (4 on llvmpipe); the driver may
  /// round a count it lacks up to one it has (llvmpipe: 2 -> 4).
  Framebuffer(int width, int height, int samples);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;
  void Bind() const;
  /// Resolves and reads the image: width*height*3 bytes, first row at the top
  /// (GL's rows come bottom-up; they are flipped here).
  void ReadRgb(std::vector<uint8_t>& rgb) const;
  int width() const { return width_; }
  int height() const { return height_; }
  /// Samples per pixel as allocated (1 for a single-sample framebuffer).
  int samples() const { return samples_; }

 private:
  void Release();
  int width_, height_, samples_;
  GLuint msaa_fbo_ = 0, msaa_color_ = 0, msaa_depth_ = 0;
  GLuint resolve_fbo_ = 0, resolve_color_ = 0;
  mutable std::vector<uint8_t> scratch_;
};

}  // namespace uavform::render
