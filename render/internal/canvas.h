#pragma once

// Internal to the render module (not installed): a batch of coloured triangles drawn with the
// fixed-function pipeline from client arrays. Geometry is given in clip coordinates, already
// projected by the caller's camera, so that the public project() and the pixels agree exactly;
// thick lines and discs are built in screen space (constant pixel width), and 2-D overlay
// items (text, legend, axes) in pixel coordinates with a top-left origin.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace uavrhc::render_detail {

struct Rgba {
  float r = 0.0f;
  float g = 0.0f;
  float b = 0.0f;
  float a = 1.0f;
};

inline Rgba rgba(const std::array<float, 3>& c, float a = 1.0f) { return {c[0], c[1], c[2], a}; }
inline Rgba grey(float v, float a = 1.0f) { return {v, v, v, a}; }

enum class HAlign { kLeft, kCenter, kRight };
enum class VAlign { kTop, kMiddle, kBottom };

/// Width in pixels of a one-line string at a scale (capital letters 7 * scale pixels tall):
/// DejaVu Sans through stb_truetype when the font file is installed, else stb_easy_font.
double text_width(const std::string& text, double scale);
/// Height of capital letters at a scale.
double text_height(double scale);

/// How a batch is drawn.
struct DrawState {
  bool depth_test = false;
  bool depth_write = false;
  bool blend = true;
  bool polygon_offset = false;  ///< push filled faces back so edges drawn on them win
  std::optional<std::array<double, 4>> scissor;  ///< pixel rect x0, y0, x1, y1 (top-left origin)
};

class Canvas {
 public:
  Canvas(int width, int height);
  /// Frees the glyph texture: the context it was drawn in must be current.
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  // Clip-space primitives.
  void triangle(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c,
                const Rgba& color);
  /// A screen-space ribbon of `width_px` from a to b (flat ends).
  void segment(const Eigen::Vector4d& a, const Eigen::Vector4d& b, double width_px,
               const Rgba& color);
  /// A polyline with round joins and caps.
  void polyline(const std::vector<Eigen::Vector4d>& points, double width_px, const Rgba& color);
  void disc(const Eigen::Vector4d& center, double radius_px, const Rgba& color);

  // Pixel-space primitives (top-left origin), at the near plane.
  Eigen::Vector4d at_pixel(double x, double y) const;
  void rect(double x0, double y0, double x1, double y1, const Rgba& color);
  void line(double x0, double y0, double x1, double y1, double width_px, const Rgba& color);
  void circle(double x, double y, double radius_px, const Rgba& color);
  void star(double x, double y, double outer_px, double inner_px, const Rgba& color);
  /// Text at (x, y) aligned as asked; `vertical` turns it 90 degrees counter-clockwise (reads
  /// bottom to top; alignment then refers to the turned box).
  void text(const std::string& text, double x, double y, double scale, const Rgba& color,
            HAlign h = HAlign::kLeft, VAlign v = VAlign::kTop, bool vertical = false);

  /// Draws what is queued with `state`, then empties the queue. The caller's context must be
  /// current.
  void flush(const DrawState& state);

 private:
  struct Vertex {
    float x, y, z, w;
    float r, g, b, a;
  };
  struct GlyphVertex {
    float x, y, z, w;
    float r, g, b, a;
    float s, t;
  };
  void push(const Eigen::Vector4d& p, const Rgba& c);
  void push_glyph(const Eigen::Vector4d& p, float s, float t, const Rgba& c);
  // Screen position in pixels (bottom-left origin, y up) of a clip-space point.
  Eigen::Vector2d screen(const Eigen::Vector4d& p) const;
  // The clip-space point at `p`'s depth displaced by `offset_px` on screen.
  Eigen::Vector4d displaced(const Eigen::Vector4d& p, const Eigen::Vector2d& offset_px) const;

  int width_;
  int height_;
  std::vector<Vertex> vertices_;
  std::vector<GlyphVertex> glyphs_;  // text, drawn after the triangles of the same batch
  unsigned int texture_ = 0;         // the glyph atlas (a GLuint), made on first use
};

}  // namespace uavrhc::render_detail
