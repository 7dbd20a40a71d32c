#include "render/gl_objects.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace uavform::render {
namespace {

GLuint Compile(const char* name, GLenum type, const char* src) {
  const GlApi& gl = Gl();
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &src, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.DeleteShader(s);
    throw std::runtime_error(std::string("ShaderProgram(") + name + "): " +
                             (type == GL_VERTEX_SHADER ? "vertex" : "fragment") + " shader: " + log);
  }
  return s;
}

}  // namespace

ShaderProgram::ShaderProgram(const char* name, const char* vs, const char* fs) {
  const GlApi& gl = Gl();
  const GLuint v = Compile(name, GL_VERTEX_SHADER, vs);
  GLuint f = 0;
  try {
    f = Compile(name, GL_FRAGMENT_SHADER, fs);
  } catch (...) {
    gl.DeleteShader(v);
    throw;
  }
  id_ = gl.CreateProgram();
  gl.AttachShader(id_, v);
  gl.AttachShader(id_, f);
  gl.LinkProgram(id_);
  gl.DeleteShader(v);
  gl.DeleteShader(f);
  GLint ok = 0;
  gl.GetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl.GetProgramInfoLog(id_, sizeof log, nullptr, log);
    gl.DeleteProgram(id_);
    throw std::runtime_error(std::string("ShaderProgram(") + name + "): link: " + log);
  }
}

ShaderProgram::~ShaderProgram() {
  if (id_) Gl().DeleteProgram(id_);
}

void ShaderProgram::Use() const { Gl().UseProgram(id_); }

GLint ShaderProgram::Uniform(const char* name) const { return Gl().GetUniformLocation(id_, name); }

VertexBuffer::VertexBuffer(std::vector<int> sizes) {
  const GlApi& gl = Gl();
  gl.GenVertexArrays(1, &vao_);
  gl.GenBuffers(1, &vbo_);
  gl.GenBuffers(1, &ebo_);
  gl.BindVertexArray(vao_);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  stride_floats_ = std::accumulate(sizes.begin(), sizes.end(), 0);
  int offset = 0;
  for (size_t i = 0; i < sizes.size(); ++i) {
    gl.EnableVertexAttribArray(static_cast<GLuint>(i));
    gl.VertexAttribPointer(static_cast<GLuint>(i), sizes[i], GL_FLOAT, GL_FALSE, stride_floats_ * 4,
                           reinterpret_cast<const void*>(static_cast<uintptr_t>(offset * 4)));
    offset += sizes[i];
  }
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  gl.BindVertexArray(0);
}

VertexBuffer::~VertexBuffer() {
  const GlApi& gl = Gl();
  gl.DeleteBuffers(1, &ebo_);
  gl.DeleteBuffers(1, &vbo_);
  gl.DeleteVertexArrays(1, &vao_);
}

void VertexBuffer::Upload(const std::vector<float>& v, const std::vector<uint32_t>& idx) {
  const GlApi& gl = Gl();
  gl.BindVertexArray(vao_);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * 4), v.data(), GL_STREAM_DRAW);
  if (!idx.empty()) {
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 4), idx.data(), GL_STATIC_DRAW);
  }
  gl.BindVertexArray(0);
  vertex_count_ = static_cast<int>(v.size()) / stride_floats_;
  index_count_ = static_cast<int>(idx.size());
}

void VertexBuffer::Draw(GLenum mode) const {
  if (vertex_count_ == 0) return;
  const GlApi& gl = Gl();
  gl.BindVertexArray(vao_);
  if (index_count_ > 0) {
    gl.DrawElements(mode, index_count_, GL_UNSIGNED_INT, nullptr);
  } else {
    gl.DrawArrays(mode, 0, vertex_count_);
  }
  gl.BindVertexArray(0);
}

Texture2D::Texture2D(int w, int h, const std::vector<uint8_t>& r8) {
  const GlApi& gl = Gl();
  gl.GenTextures(1, &id_);
  gl.BindTexture(GL_TEXTURE_2D, id_);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, w, h, 0, GL_RED, GL_UNSIGNED_BYTE, r8.data());
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

Texture2D::~Texture2D() { Gl().DeleteTextures(1, &id_); }

void Texture2D::Bind(int unit) const {
  Gl().ActiveTexture(GL_TEXTURE0 + unit);
  Gl().BindTexture(GL_TEXTURE_2D, id_);
}

Framebuffer::Framebuffer(int width, int height, int samples) : width_(width), height_(height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    throw std::invalid_argument("Framebuffer: size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is outside 16..8192");
  }
  const GlApi& gl = Gl();
  GLint max_samples = 1;
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  // One sample means a plain renderbuffer: asked for 1 sample, Mesa rounds
  // up to the smallest multisample count it supports (4 on llvmpipe), which
  // is still anti-aliased. Counts it lacks are rounded up likewise (2 -> 4).
  const int asked = std::clamp(samples, 1, static_cast<int>(max_samples));
  const int storage_samples = asked > 1 ? asked : 0;
  gl.GenRenderbuffers(1, &msaa_color_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, msaa_color_);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, storage_samples, GL_RGBA8, width, height);
  gl.GenRenderbuffers(1, &msaa_depth_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, msaa_depth_);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, storage_samples, GL_DEPTH_COMPONENT24, width, height);
  gl.GenFramebuffers(1, &msaa_fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth_);
  const GLenum s1 = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  // What the driver allocated (GL_SAMPLES of the bound framebuffer: 0 when single-sample).
  GLint allocated = 0;
  gl.GetIntegerv(GL_SAMPLES, &allocated);
  samples_ = std::max(1, static_cast<int>(allocated));
  gl.GenRenderbuffers(1, &resolve_color_);
  gl.BindRenderbuffer(GL_RENDERBUFFER, resolve_color_);
  gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width, height);
  gl.GenFramebuffers(1, &resolve_fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
  const GLenum s2 = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (s1 != GL_FRAMEBUFFER_COMPLETE || s2 != GL_FRAMEBUFFER_COMPLETE) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "Framebuffer: incomplete (status 0x%04x, 0x%04x)", s1, s2);
    Release();
    throw std::runtime_error(buf);
  }
}

Framebuffer::~Framebuffer() { Release(); }

void Framebuffer::Release() {
  const GlApi& gl = Gl();
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  if (msaa_fbo_) gl.DeleteFramebuffers(1, &msaa_fbo_);
  if (resolve_fbo_) gl.DeleteFramebuffers(1, &resolve_fbo_);
  GLuint rbs[] = {msaa_color_, msaa_depth_, resolve_color_};
  gl.DeleteRenderbuffers(3, rbs);
  msaa_fbo_ = resolve_fbo_ = msaa_color_ = msaa_depth_ = resolve_color_ = 0;
}

void Framebuffer::Bind() const {
  const GlApi& gl = Gl();
  gl.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
  gl.Viewport(0, 0, width_, height_);
}

void Framebuffer::ReadRgb(std::vector<uint8_t>& rgb) const {
  const GlApi& gl = Gl();
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo_);
  gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  gl.BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  // RGBA is the renderbuffer's own layout, so Mesa copies rows as they are;
  // asking for GL_RGB instead runs its per-pixel format conversion (about
  // 10 M instructions a 1280 x 720 frame against 0.4 M). Dropping alpha and
  // flipping the rows here is one pass.
  const size_t w = static_cast<size_t>(width_);
  scratch_.resize(w * 4 * height_);
  gl.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, scratch_.data());
  rgb.resize(w * 3 * height_);
  for (int y = 0; y < height_; ++y) {
    const uint8_t* src = scratch_.data() + w * 4 * (height_ - 1 - y);
    uint8_t* dst = rgb.data() + w * 3 * y;
    for (size_t x = 0; x < w; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, msaa_fbo_);
}

}  // namespace uavform::render
