// RGB images for the tools' pictures: a small canvas with heat-map colouring,
// lines, disks and rectangles, written as PNG through libpng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spot/grid.hpp"

namespace spot::tools {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

// Perceptually ordered colour map (dark blue → teal → yellow) for t ∈ [0, 1].
Rgb heat_colour(double t);

class Image {
 public:
  Image(int width, int height, Rgb background = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  void set(int x, int y, Rgb c);
  Rgb get(int x, int y) const;
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c);
  void line(double x0, double y0, double x1, double y1, Rgb c, int thickness = 1);
  void disk(double cx, double cy, double radius, Rgb c);
  void circle(double cx, double cy, double radius, Rgb c);
  // Pastes `other` with its top-left corner at (x, y).
  void paste(const Image& other, int x, int y);
  // Throws std::runtime_error naming the path when it cannot be written.
  void write_png(const std::string& path) const;

 private:
  int width_, height_;
  std::vector<std::uint8_t> pixels_;  // RGB, row-major, top row first
};

// A grid drawn as a heat map, `scale` pixels per cell, y up (row ny−1 on
// top). Values are mapped linearly from [lo, hi] to the colour map.
Image heat_map(ConstGridView grid, double lo, double hi, int scale = 1);

}  // namespace spot::tools
