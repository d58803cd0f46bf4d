#include "render/internal/canvas.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <stb_easy_font.h>
#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#include <stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

namespace uavrhc::render_detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
// stb_easy_font's capital letters are 7 units tall; a little letter spacing reads better when
// the font is scaled up.
constexpr double kCapHeight = 7.0;
constexpr float kLetterSpacing = 0.5f;

int disc_segments(double radius_px) {
  return std::clamp(static_cast<int>(std::ceil(radius_px * 1.5)), 8, 48);
}

// DejaVu Sans (Debian's fonts-dejavu-core) baked once into an alpha atlas; without it, text
// falls back to stb_easy_font's segment font. The atlas is immutable once built.
constexpr int kAtlasWidth = 1024;
constexpr int kAtlasHeight = 512;
constexpr float kBakePixels = 64.0f;
constexpr int kFirstChar = 32;
constexpr int kNumChars = 95;

struct FontAtlas {
  bool ok = false;
  std::vector<unsigned char> pixels;
  stbtt_bakedchar chars[kNumChars];
  float cap_height = 0.0f;  // of 'H', in baked pixels
};

const FontAtlas& font_atlas() {
  static const FontAtlas atlas = [] {
    FontAtlas a;
    const char* candidates[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                "/usr/share/fonts/TTF/DejaVuSans.ttf",
                                "/usr/share/fonts/dejavu/DejaVuSans.ttf"};
    for (const char* path : candidates) {
      std::ifstream in(path, std::ios::binary);
      if (!in) continue;
      const std::vector<unsigned char> ttf((std::istreambuf_iterator<char>(in)),
                                           std::istreambuf_iterator<char>());
      stbtt_fontinfo info;
      if (ttf.empty() || !stbtt_InitFont(&info, ttf.data(), 0)) continue;
      a.pixels.assign(static_cast<std::size_t>(kAtlasWidth) * kAtlasHeight, 0);
      if (stbtt_BakeFontBitmap(ttf.data(), 0, kBakePixels, a.pixels.data(), kAtlasWidth,
                               kAtlasHeight, kFirstChar, kNumChars, a.chars) <= 0) {
        continue;
      }
      int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
      stbtt_GetCodepointBox(&info, 'H', &x0, &y0, &x1, &y1);
      a.cap_height = static_cast<float>(y1) * stbtt_ScaleForPixelHeight(&info, kBakePixels);
      a.ok = a.cap_height > 0.0f;
      if (a.ok) break;
    }
    return a;
  }();
  return atlas;
}

int glyph_index(char c) {
  const int i = static_cast<unsigned char>(c) - kFirstChar;
  return (i >= 0 && i < kNumChars) ? i : '?' - kFirstChar;
}

}  // namespace

double text_width(const std::string& text, double scale) {
  const FontAtlas& font = font_atlas();
  if (font.ok) {
    double w = 0.0;
    for (char c : text) w += font.chars[glyph_index(c)].xadvance;
    return w * kCapHeight * scale / font.cap_height;
  }
  std::vector<char> chars(text.begin(), text.end());
  chars.push_back('\0');
  stb_easy_font_spacing(kLetterSpacing);
  return stb_easy_font_width(chars.data()) * scale;
}

double text_height(double scale) { return kCapHeight * scale; }

Canvas::~Canvas() {
  if (texture_ != 0) {
    GLuint t = texture_;
    glDeleteTextures(1, &t);
  }
}

Canvas::Canvas(int width, int height) : width_(width), height_(height) {}

void Canvas::push(const Eigen::Vector4d& p, const Rgba& c) {
  vertices_.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()), static_cast<float>(p.w()), c.r, c.g, c.b, c.a});
}

void Canvas::triangle(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c,
                      const Rgba& color) {
  push(a, color);
  push(b, color);
  push(c, color);
}

Eigen::Vector2d Canvas::screen(const Eigen::Vector4d& p) const {
  return {(p.x() / p.w() + 1.0) * 0.5 * width_, (p.y() / p.w() + 1.0) * 0.5 * height_};
}

Eigen::Vector4d Canvas::displaced(const Eigen::Vector4d& p,
                                  const Eigen::Vector2d& offset_px) const {
  Eigen::Vector4d q = p;
  q.x() += 2.0 * offset_px.x() / width_ * p.w();
  q.y() += 2.0 * offset_px.y() / height_ * p.w();
  return q;
}

void Canvas::segment(const Eigen::Vector4d& a, const Eigen::Vector4d& b, double width_px,
                     const Rgba& color) {
  const Eigen::Vector2d d = screen(b) - screen(a);
  const double length = d.norm();
  if (length < 1e-9) return;
  const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()) * (0.5 * width_px / length);
  const Eigen::Vector4d a0 = displaced(a, n), a1 = displaced(a, -n);
  const Eigen::Vector4d b0 = displaced(b, n), b1 = displaced(b, -n);
  triangle(a0, a1, b1, color);
  triangle(a0, b1, b0, color);
}

void Canvas::polyline(const std::vector<Eigen::Vector4d>& points, double width_px,
                      const Rgba& color) {
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    segment(points[i], points[i + 1], width_px, color);
  }
  for (const auto& p : points) disc(p, 0.5 * width_px, color);
}

void Canvas::disc(const Eigen::Vector4d& center, double radius_px, const Rgba& color) {
  const int n = disc_segments(radius_px);
  Eigen::Vector4d previous = displaced(center, {radius_px, 0.0});
  for (int i = 1; i <= n; ++i) {
    const double angle = 2.0 * kPi * i / n;
    const Eigen::Vector4d next =
        displaced(center, {radius_px * std::cos(angle), radius_px * std::sin(angle)});
    triangle(center, previous, next, color);
    previous = next;
  }
}

Eigen::Vector4d Canvas::at_pixel(double x, double y) const {
  return {2.0 * x / width_ - 1.0, 1.0 - 2.0 * y / height_, -1.0, 1.0};
}

void Canvas::rect(double x0, double y0, double x1, double y1, const Rgba& color) {
  const auto a = at_pixel(x0, y0), b = at_pixel(x1, y0), c = at_pixel(x1, y1), d = at_pixel(x0, y1);
  triangle(a, b, c, color);
  triangle(a, c, d, color);
}

void Canvas::line(double x0, double y0, double x1, double y1, double width_px, const Rgba& color) {
  segment(at_pixel(x0, y0), at_pixel(x1, y1), width_px, color);
}

void Canvas::circle(double x, double y, double radius_px, const Rgba& color) {
  disc(at_pixel(x, y), radius_px, color);
}

void Canvas::star(double x, double y, double outer_px, double inner_px, const Rgba& color) {
  const Eigen::Vector4d center = at_pixel(x, y);
  auto corner = [&](int i) {
    const double r = (i % 2 == 0) ? outer_px : inner_px;
    const double angle = kPi / 2.0 + kPi * i / 5.0;  // first point up
    return displaced(center, {r * std::cos(angle), r * std::sin(angle)});
  };
  for (int i = 0; i < 10; ++i) triangle(center, corner(i), corner(i + 1), color);
}

void Canvas::text(const std::string& text, double x, double y, double scale, const Rgba& color,
                  HAlign h, VAlign v, bool vertical) {
  if (text.empty()) return;
  const double w = text_width(text, scale);
  const double cap = kCapHeight * scale;
  // Offsets of the box's top-left corner from the anchor, in pixels along the text (u) and
  // down it (v).
  const double u0 = h == HAlign::kLeft ? 0.0 : (h == HAlign::kCenter ? -0.5 * w : -w);
  const double v0 = v == VAlign::kTop ? 0.0 : (v == VAlign::kMiddle ? -0.5 * cap : -cap);
  auto place = [&](double u, double vv) {
    return vertical ? at_pixel(x + vv + v0, y - u - u0) : at_pixel(x + u + u0, y + vv + v0);
  };
  const FontAtlas& font = font_atlas();
  if (font.ok) {
    const double f = cap / font.cap_height;  // baked pixels to image pixels
    float pen_x = 0.0f, pen_y = 0.0f;
    for (char c : text) {
      stbtt_aligned_quad q;
      stbtt_GetBakedQuad(font.chars, kAtlasWidth, kAtlasHeight, glyph_index(c), &pen_x, &pen_y, &q,
                         1);
      // Baseline at pen_y = 0; v measured down from the top of the capitals.
      const auto p0 = place(q.x0 * f, (q.y0 + font.cap_height) * f);
      const auto p1 = place(q.x1 * f, (q.y0 + font.cap_height) * f);
      const auto p2 = place(q.x1 * f, (q.y1 + font.cap_height) * f);
      const auto p3 = place(q.x0 * f, (q.y1 + font.cap_height) * f);
      push_glyph(p0, q.s0, q.t0, color);
      push_glyph(p1, q.s1, q.t0, color);
      push_glyph(p2, q.s1, q.t1, color);
      push_glyph(p0, q.s0, q.t0, color);
      push_glyph(p2, q.s1, q.t1, color);
      push_glyph(p3, q.s0, q.t1, color);
    }
    return;
  }
  std::vector<char> chars(text.begin(), text.end());
  chars.push_back('\0');
  std::vector<unsigned char> buffer(chars.size() * 1200);
  unsigned char unused_color[4] = {0, 0, 0, 255};
  stb_easy_font_spacing(kLetterSpacing);
  const int quads = stb_easy_font_print(0.0f, 0.0f, chars.data(), unused_color, buffer.data(),
                                        static_cast<int>(buffer.size()));
  for (int i = 0; i < quads; ++i) {
    // Each vertex: x, y, z (floats) and 4 colour bytes: 16 bytes.
    const float* q = reinterpret_cast<const float*>(buffer.data() + i * 64);
    const auto p0 = place(q[0] * scale, q[1] * scale), p1 = place(q[4] * scale, q[5] * scale),
               p2 = place(q[8] * scale, q[9] * scale), p3 = place(q[12] * scale, q[13] * scale);
    triangle(p0, p1, p2, color);
    triangle(p0, p2, p3, color);
  }
}

void Canvas::push_glyph(const Eigen::Vector4d& p, float s, float t, const Rgba& c) {
  glyphs_.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z()), static_cast<float>(p.w()), c.r, c.g, c.b, c.a, s,
                     t});
}

namespace {

// The fixed-function state of a flush: identity matrices, no lighting or culling, and the
// depth, blend, polygon offset and scissor `state` asks for (the scissor in pixels from the
// top-left of a `height` pixels high canvas).
void apply_draw_state(const DrawState& state, int height) {
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_LIGHTING);
  glDisable(GL_CULL_FACE);
  if (state.depth_test) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
  } else {
    glDisable(GL_DEPTH_TEST);
  }
  glDepthMask(state.depth_write ? GL_TRUE : GL_FALSE);
  if (state.blend) {
    glEnable(GL_BLEND);
    // Keep destination alpha at 1 over the opaque background.
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  } else {
    glDisable(GL_BLEND);
  }
  if (state.polygon_offset) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 2.0f);
  } else {
    glDisable(GL_POLYGON_OFFSET_FILL);
  }
  if (state.scissor) {
    const auto& s = *state.scissor;
    glEnable(GL_SCISSOR_TEST);
    const int x0 = static_cast<int>(std::floor(s[0]));
    const int y0 = static_cast<int>(std::floor(height - s[3]));
    glScissor(x0, y0, static_cast<int>(std::ceil(s[2])) - x0,
              static_cast<int>(std::ceil(height - s[1])) - y0);
  } else {
    glDisable(GL_SCISSOR_TEST);
  }
}

// The glyph atlas as a texture (alpha only, mipmapped); its name.
unsigned int make_atlas_texture() {
  const FontAtlas& font = font_atlas();
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_ALPHA, kAtlasWidth, kAtlasHeight, 0, GL_ALPHA, GL_UNSIGNED_BYTE,
               font.pixels.data());
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

}  // namespace

void Canvas::flush(const DrawState& state) {
  if (vertices_.empty() && glyphs_.empty()) return;
  apply_draw_state(state, height_);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  if (!vertices_.empty()) {
    glVertexPointer(4, GL_FLOAT, sizeof(Vertex), &vertices_[0].x);
    glColorPointer(4, GL_FLOAT, sizeof(Vertex), &vertices_[0].r);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices_.size()));
  }
  if (!glyphs_.empty()) {
    if (texture_ == 0) texture_ = make_atlas_texture();
    glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(texture_));
    glEnable(GL_TEXTURE_2D);
    // Colour from the vertex, coverage from the glyph atlas.
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glVertexPointer(4, GL_FLOAT, sizeof(GlyphVertex), &glyphs_[0].x);
    glColorPointer(4, GL_FLOAT, sizeof(GlyphVertex), &glyphs_[0].r);
    glTexCoordPointer(2, GL_FLOAT, sizeof(GlyphVertex), &glyphs_[0].s);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(glyphs_.size()));
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisable(GL_TEXTURE_2D);
    glyphs_.clear();
  }
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisable(GL_SCISSOR_TEST);
  vertices_.clear();
}

}  // namespace uavrhc::render_detail
