#pragma once

#include <array>
#include <memory>
#include <string>

#include "render/image.h"

namespace uavrhc {

/// A headless OpenGL context (Mesa OSMesa, llvmpipe: no display, no GPU) with a multisample
/// framebuffer that every draw goes to. Move-only RAII: the context and its framebuffers are
/// freed by the destructor. Several contexts may live at once; each call makes its own
/// context current first.
/// @code
///   OffscreenContext context(1600, 1200);  // 4x multisampling
///   context.clear({1, 1, 1, 1});
///   ... draw ...
///   Image image = context.read_pixels();
/// @endcode
class OffscreenContext {
 public:
  /// @param samples multisample count (1 = none). @throws Error when OSMesa cannot create the
  ///        context, when the size is not positive or above the GL limits, when the samples
  ///        exceed GL_MAX_SAMPLES, or when the GL calls go nowhere (libGL linked by mistake).
  OffscreenContext(int width, int height, int samples = 4);
  ~OffscreenContext();
  OffscreenContext(OffscreenContext&& other) noexcept;
  OffscreenContext& operator=(OffscreenContext&& other) noexcept;
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  int width() const;
  int height() const;
  int samples() const;
  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Compatibility
  /// Profile) Mesa 22.3.6".
  std::string renderer() const;

  /// Makes this context current and binds its multisample framebuffer for drawing.
  /// @throws Error when the context was moved from or OSMesa refuses.
  void make_current();
  /// Makes the context current and clears colour and depth.
  void clear(const std::array<float, 4>& rgba);
  /// Resolves the multisample buffer and returns it with row 0 at the top.
  /// @throws Error on any pending GL error (named by its code).
  Image read_pixels();
  /// @throws Error naming `where` and the GL error code when glGetError reports one.
  void check_errors(const char* where);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavrhc
