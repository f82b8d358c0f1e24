// The confusion matrix as a PNG (libpng): one cell per (truth, prediction), shaded by the
// share of the truth row, with the count written in it. Text uses a built-in 5x7 font so the
// picture needs no font library.
#include <png.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "lidarwx/train/training.hpp"

namespace lidarwx::train {
namespace {

// Rows of 5 bits, top first. Only the glyphs the picture uses.
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
    {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {31, 2, 4, 2, 1, 17, 14}},
    {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
    {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
    {'.', {0, 0, 0, 0, 0, 12, 12}},      {'%', {24, 25, 2, 4, 8, 19, 3}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},        {':', {0, 12, 12, 0, 12, 12, 0}},
    {'a', {0, 0, 14, 1, 15, 17, 15}},    {'c', {0, 0, 14, 16, 16, 17, 14}},
    {'d', {1, 1, 13, 19, 17, 17, 15}},   {'e', {0, 0, 14, 17, 31, 16, 14}},
    {'f', {6, 9, 8, 28, 8, 8, 8}},       {'g', {0, 15, 17, 17, 15, 1, 14}},
    {'h', {16, 16, 22, 25, 17, 17, 17}}, {'i', {4, 0, 12, 4, 4, 4, 14}},
    {'l', {12, 4, 4, 4, 4, 4, 14}},      {'m', {0, 0, 26, 21, 21, 17, 17}},
    {'n', {0, 0, 22, 25, 17, 17, 17}},   {'o', {0, 0, 14, 17, 17, 17, 14}},
    {'p', {0, 0, 30, 17, 30, 16, 16}},   {'r', {0, 0, 22, 25, 16, 16, 16}},
    {'s', {0, 0, 14, 16, 14, 1, 30}},    {'t', {8, 8, 28, 8, 8, 9, 6}},
    {'u', {0, 0, 17, 17, 17, 19, 13}},   {'v', {0, 0, 17, 17, 17, 10, 4}},
    {'w', {0, 0, 17, 17, 21, 21, 10}},   {'x', {0, 0, 17, 10, 4, 10, 17}},
    {'y', {0, 0, 17, 17, 15, 1, 14}},    {'k', {16, 16, 18, 20, 24, 20, 18}},
    {'b', {16, 16, 22, 25, 17, 17, 30}}, {'(', {2, 4, 8, 8, 8, 4, 2}},
    {')', {8, 4, 2, 2, 2, 4, 8}},        {'-', {0, 0, 0, 31, 0, 0, 0}},
    {'I', {14, 4, 4, 4, 4, 4, 14}},      {'U', {17, 17, 17, 17, 17, 17, 14}},
    {'N', {17, 25, 21, 19, 17, 17, 17}}, {'S', {15, 16, 16, 14, 1, 1, 30}},
    {'V', {17, 17, 17, 17, 17, 10, 4}},  {'M', {17, 27, 21, 21, 17, 17, 17}},
};

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), rgb_(static_cast<std::size_t>(w * h * 3), 255) {}
  void fill(int x0, int y0, int x1, int y1, std::array<std::uint8_t, 3> c) {
    for (int y = std::max(0, y0); y < std::min(h_, y1); ++y) {
      for (int x = std::max(0, x0); x < std::min(w_, x1); ++x) {
        std::memcpy(&rgb_[static_cast<std::size_t>((y * w_ + x) * 3)], c.data(), 3);
      }
    }
  }
  /// Text of height 7 * scale with its top-left corner at (x, y).
  void text(int x, int y, const std::string& s, int scale, std::array<std::uint8_t, 3> c) {
    for (const char ch : s) {
      for (const Glyph& g : kFont) {
        if (g.c != ch) continue;
        for (int r = 0; r < 7; ++r) {
          for (int b = 0; b < 5; ++b) {
            if ((g.rows[static_cast<std::size_t>(r)] >> (4 - b)) & 1U) {
              fill(x + b * scale, y + r * scale, x + (b + 1) * scale, y + (r + 1) * scale, c);
            }
          }
        }
      }
      x += 6 * scale;
    }
  }
  static int text_width(const std::string& s, int scale) {
    return static_cast<int>(s.size()) * 6 * scale;
  }
  bool write(const std::string& path) const {
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (file == nullptr) return false;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png == nullptr ? nullptr : png_create_info_struct(png);
    if (info == nullptr || setjmp(png_jmpbuf(png))) {  // libpng reports errors by longjmp
      png_destroy_write_struct(&png, &info);
      std::fclose(file);
      return false;
    }
    png_init_io(png, file);
    png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h_; ++y) {
      png_write_row(png, &rgb_[static_cast<std::size_t>(y * w_ * 3)]);
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return std::fclose(file) == 0;
  }

 private:
  int w_, h_;
  std::vector<std::uint8_t> rgb_;
};

}  // namespace

bool write_confusion_png(const std::string& path, const Confusion& confusion,
                         const std::string& title, std::string* error) {
  constexpr int kCell = 110, kLeft = 120, kTop = 90, kScale = 2;
  const int n = static_cast<int>(kClassCount);
  Canvas canvas(kLeft + n * kCell + 30, kTop + n * kCell + 60);
  const std::array<std::uint8_t, 3> black{0, 0, 0};
  canvas.text(10, 10, title, kScale, black);
  canvas.text(kLeft, 40, "predicted", kScale, black);
  for (int p = 0; p < n; ++p) {
    const std::string name = to_string(static_cast<WeatherClass>(p));
    canvas.text(kLeft + p * kCell + (kCell - Canvas::text_width(name, kScale)) / 2, 65, name,
                kScale, black);
  }
  canvas.text(10, kTop + n * kCell + 20, "rows: truth", kScale, black);
  for (int t = 0; t < n; ++t) {
    const std::string name = to_string(static_cast<WeatherClass>(t));
    canvas.text(10, kTop + t * kCell + kCell / 2 - 7, name, kScale, black);
    const double row = static_cast<double>(confusion.samples(static_cast<std::size_t>(t)));
    for (int p = 0; p < n; ++p) {
      const std::size_t count = confusion.count[static_cast<std::size_t>(t)][static_cast<std::size_t>(p)];
      const double share = row > 0.0 ? static_cast<double>(count) / row : 0.0;
      // White to dark blue by the share of the truth row.
      const auto shade = [share](double full) {
        return static_cast<std::uint8_t>(255.0 - share * (255.0 - full));
      };
      const std::array<std::uint8_t, 3> colour{shade(20.0), shade(60.0), shade(140.0)};
      const int x0 = kLeft + p * kCell, y0 = kTop + t * kCell;
      canvas.fill(x0, y0, x0 + kCell, y0 + kCell, {120, 120, 120});
      canvas.fill(x0 + 1, y0 + 1, x0 + kCell - 1, y0 + kCell - 1, colour);
      const std::array<std::uint8_t, 3> ink = share > 0.5 ? std::array<std::uint8_t, 3>{255, 255, 255} : black;
      const std::string number = std::to_string(count);
      canvas.text(x0 + (kCell - Canvas::text_width(number, 3)) / 2, y0 + kCell / 2 - 18, number, 3, ink);
      char pct[16];
      std::snprintf(pct, sizeof pct, "%.1f%%", 100.0 * share);
      canvas.text(x0 + (kCell - Canvas::text_width(pct, kScale)) / 2, y0 + kCell / 2 + 12, pct,
                  kScale, ink);
    }
  }
  if (!canvas.write(path)) {
    *error = path + ": cannot write the PNG";
    return false;
  }
  return true;
}

}  // namespace lidarwx::train
