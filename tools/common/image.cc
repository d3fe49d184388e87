// PNG output and simple raster drawing for the tools (tools/common/image.hpp).
#include "tools/common/image.hpp"

#include "tools/common/atomic_file.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace spot::tools {

Rgb heat_colour(double t) {
  if (!std::isfinite(t)) t = 0.0;
  t = std::clamp(t, 0.0, 1.0);
  // Five stops close to matplotlib's viridis.
  static const double stops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  const double s = t * 4.0;
  const int k = std::min(3, static_cast<int>(s));
  const double f = s - k;
  Rgb c;
  c.r = static_cast<std::uint8_t>(std::lround(stops[k][0] + f * (stops[k + 1][0] - stops[k][0])));
  c.g = static_cast<std::uint8_t>(std::lround(stops[k][1] + f * (stops[k + 1][1] - stops[k][1])));
  c.b = static_cast<std::uint8_t>(std::lround(stops[k][2] + f * (stops[k + 1][2] - stops[k][2])));
  return c;
}

Image::Image(int width, int height, Rgb background)
    : width_(std::max(1, width)),
      height_(std::max(1, height)),
      pixels_(static_cast<std::size_t>(width_) * height_ * 3) {
  fill_rect(0, 0, width_, height_, background);
}

void Image::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  std::uint8_t* p = &pixels_[(static_cast<std::size_t>(y) * width_ + x) * 3];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

Rgb Image::get(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return {};
  const std::uint8_t* p = &pixels_[(static_cast<std::size_t>(y) * width_ + x) * 3];
  return {p[0], p[1], p[2]};
}

void Image::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(height_, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(width_, x1); ++x) set(x, y, c);
}

void Image::line(double x0, double y0, double x1, double y1, Rgb c, int thickness) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    const double x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
    const int px = static_cast<int>(std::floor(x)), py = static_cast<int>(std::floor(y));
    const int h = thickness / 2;
    fill_rect(px - h, py - h, px - h + std::max(1, thickness), py - h + std::max(1, thickness), c);
  }
}

void Image::disk(double cx, double cy, double radius, Rgb c) {
  const int x0 = static_cast<int>(std::floor(cx - radius)),
            x1 = static_cast<int>(std::ceil(cx + radius));
  const int y0 = static_cast<int>(std::floor(cy - radius)),
            y1 = static_cast<int>(std::ceil(cy + radius));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius * radius) set(x, y, c);
}

void Image::circle(double cx, double cy, double radius, Rgb c) {
  const int steps = std::max(16, static_cast<int>(radius * 8));
  for (int s = 0; s < steps; ++s) {
    const double a = 2 * M_PI * s / steps;
    set(static_cast<int>(std::lround(cx + radius * std::cos(a))),
        static_cast<int>(std::lround(cy + radius * std::sin(a))), c);
  }
}

void Image::paste(const Image& other, int x, int y) {
  for (int j = 0; j < other.height(); ++j)
    for (int i = 0; i < other.width(); ++i) set(x + i, y + j, other.get(i, j));
}

void Image::write_png(const std::string& path) const {
  // Temporary file + rename (tools/common/atomic_file.hpp).
  const std::string temp = temp_path_for(path);
  FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error(path + ": cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, width_, height_, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height_; ++y) {
    png_write_row(png, const_cast<png_bytep>(&pixels_[static_cast<std::size_t>(y) * width_ * 3]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": write failed");
  }
  commit_temp_file(temp, path);
}

Image heat_map(ConstGridView grid, double lo, double hi, int scale) {
  scale = std::max(1, scale);
  Image img(grid.nx() * scale, grid.ny() * scale);
  const double span = hi > lo ? hi - lo : 1.0;
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) {
      const Rgb c = heat_colour((grid(i, j) - lo) / span);
      const int y = (grid.ny() - 1 - j) * scale;
      img.fill_rect(i * scale, y, (i + 1) * scale, y + scale, c);
    }
  }
  return img;
}

}  // namespace spot::tools
