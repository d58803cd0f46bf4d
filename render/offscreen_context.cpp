#include "render/offscreen_context.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "world/error.h"

namespace uavrhc {

struct OffscreenContext::Impl {
  OSMesaContext context = nullptr;
  // OSMesa needs a client buffer for its default framebuffer; all drawing goes to the FBOs.
  std::vector<unsigned char> buffer;
  int width = 0;
  int height = 0;
  int samples = 1;
  GLuint draw_fbo = 0;
  GLuint draw_color = 0;
  GLuint draw_depth = 0;
  GLuint resolve_fbo = 0;
  GLuint resolve_color = 0;

  void make_current() {
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
      throw Error("OSMesaMakeCurrent failed");
    }
  }

  ~Impl() {
    if (context == nullptr) return;
    if (OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      const GLuint fbos[] = {draw_fbo, resolve_fbo};
      glDeleteFramebuffers(2, fbos);
      const GLuint rbs[] = {draw_color, draw_depth, resolve_color};
      glDeleteRenderbuffers(3, rbs);
    }
    OSMesaDestroyContext(context);
  }
};

namespace {

std::string gl_error_name(GLenum code) {
  switch (code) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    default:
      return fmt::format("0x{:04x}", code);
  }
}

void check_gl(const char* where) {
  const GLenum code = glGetError();
  if (code != GL_NO_ERROR) {
    while (glGetError() != GL_NO_ERROR) {
    }
    throw Error(fmt::format("OpenGL error {} after {}", gl_error_name(code), where));
  }
}

GLuint make_renderbuffer(int samples, GLenum format, int width, int height) {
  GLuint rb = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  if (samples > 1) {
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, width, height);
  } else {
    glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
  }
  return rb;
}

}  // namespace

OffscreenContext::OffscreenContext(int width, int height, int samples)
    : impl_(std::make_unique<Impl>()) {
  if (width <= 0 || height <= 0) {
    throw Error(fmt::format("offscreen context: size {}x{}: expected positive width and height",
                            width, height));
  }
  if (samples < 1) {
    throw Error(fmt::format("offscreen context: samples {}: expected >= 1", samples));
  }
  Impl& d = *impl_;
  d.width = width;
  d.height = height;
  d.samples = samples;
  d.context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (d.context == nullptr) throw Error("OSMesaCreateContextExt failed (out of memory?)");
  // A context at its maximum size would still fail below with a clear message; this guards
  // the buffer allocation.
  GLint max_size = 0;
  d.buffer.assign(4, 0);
  if (!OSMesaMakeCurrent(d.context, d.buffer.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    throw Error("OSMesaMakeCurrent failed");
  }
  const GLubyte* renderer = glGetString(GL_RENDERER);
  if (renderer == nullptr) {
    throw Error(
        "OpenGL calls go nowhere (glGetString returned NULL): is libGL linked next to libOSMesa? "
        "Link only OSMesa");
  }
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (width > max_size || height > max_size) {
    throw Error(fmt::format("offscreen context: size {}x{}: expected at most {} on each side",
                            width, height, max_size));
  }
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (samples > max_samples) {
    throw Error(fmt::format("offscreen context: samples {}: this OpenGL allows at most {}", samples,
                            max_samples));
  }
  d.buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  d.make_current();

  glGenFramebuffers(1, &d.draw_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, d.draw_fbo);
  d.draw_color = make_renderbuffer(samples, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, d.draw_color);
  d.draw_depth = make_renderbuffer(samples, GL_DEPTH24_STENCIL8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                            d.draw_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Error(fmt::format("offscreen context: {}x{} framebuffer with {} samples is incomplete",
                            width, height, samples));
  }
  if (samples > 1) {
    glGenFramebuffers(1, &d.resolve_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, d.resolve_fbo);
    d.resolve_color = make_renderbuffer(1, GL_RGBA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              d.resolve_color);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw Error("offscreen context: resolve framebuffer is incomplete");
    }
  }
  check_gl("creating the framebuffers");
  glBindFramebuffer(GL_FRAMEBUFFER, d.draw_fbo);
  glViewport(0, 0, width, height);
}

OffscreenContext::~OffscreenContext() = default;
OffscreenContext::OffscreenContext(OffscreenContext&& other) noexcept = default;
OffscreenContext& OffscreenContext::operator=(OffscreenContext&& other) noexcept = default;

int OffscreenContext::width() const { return impl_ ? impl_->width : 0; }
int OffscreenContext::height() const { return impl_ ? impl_->height : 0; }
int OffscreenContext::samples() const { return impl_ ? impl_->samples : 0; }

std::string OffscreenContext::renderer() const {
  if (!impl_) return {};
  impl_->make_current();
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return fmt::format("{}, {}", renderer ? renderer : "?", version ? version : "?");
}

void OffscreenContext::make_current() {
  if (!impl_) throw Error("offscreen context: used after it was moved from");
  impl_->make_current();
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->draw_fbo);
  glViewport(0, 0, impl_->width, impl_->height);
}

void OffscreenContext::clear(const std::array<float, 4>& rgba) {
  make_current();
  glDisable(GL_SCISSOR_TEST);
  glDepthMask(GL_TRUE);
  glClearColor(rgba[0], rgba[1], rgba[2], rgba[3]);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  check_gl("clear");
}

void OffscreenContext::check_errors(const char* where) {
  if (!impl_) throw Error("offscreen context: used after it was moved from");
  impl_->make_current();
  check_gl(where);
}

Image OffscreenContext::read_pixels() {
  make_current();
  Impl& d = *impl_;
  check_gl("drawing");
  glDisable(GL_SCISSOR_TEST);
  GLuint read_fbo = d.draw_fbo;
  if (d.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, d.draw_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, d.resolve_fbo);
    glBlitFramebuffer(0, 0, d.width, d.height, 0, 0, d.width, d.height, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    read_fbo = d.resolve_fbo;
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, read_fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<std::uint8_t> bottom_up(static_cast<std::size_t>(d.width) * d.height * 4);
  glReadPixels(0, 0, d.width, d.height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  glBindFramebuffer(GL_FRAMEBUFFER, d.draw_fbo);
  check_gl("reading the pixels");
  // GL's row 0 is the bottom row; images and PNG start at the top.
  Image image;
  image.width = d.width;
  image.height = d.height;
  image.rgba.resize(bottom_up.size());
  const std::size_t row = static_cast<std::size_t>(d.width) * 4;
  for (int y = 0; y < d.height; ++y) {
    std::copy_n(bottom_up.data() + (d.height - 1 - y) * row, row, image.rgba.data() + y * row);
  }
  return image;
}

}  // namespace uavrhc
