// Pictures of the evaluation drawn with cairo (tools/sim/plot.hpp): the map
// of one scenario and method with every trial, and the Table II bar chart.
#include "tools/sim/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "tools/common/atomic_file.hpp"

namespace spot::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Colour {
  double r, g, b;
};
constexpr Colour kBlack{0.0, 0.0, 0.0};
constexpr Colour kText{0.15, 0.15, 0.15};
constexpr Colour kGrid{0.90, 0.90, 0.90};
constexpr Colour kStatic{0.62, 0.62, 0.62};
constexpr Colour kSuccess{0.10, 0.62, 0.25};
constexpr Colour kCollision{0.86, 0.10, 0.10};
constexpr Colour kTimeout{1.00, 0.55, 0.00};
constexpr Colour kPedestrian{0.20, 0.40, 0.90};
constexpr Colour kDetection{0.05, 0.25, 0.75};
constexpr Colour kOurs{0.16, 0.44, 0.75};
constexpr Colour kPaper{0.68, 0.68, 0.68};

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

// One picture: an ARGB surface, its context and the drawing helpers.
class Canvas {
 public:
  Canvas(int width, int height, const std::string& path)
      : path_(path), surface_(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height)) {
    if (cairo_surface_status(surface_.get()) != CAIRO_STATUS_SUCCESS)
      throw std::runtime_error("cannot create a " + std::to_string(width) + "x" +
                               std::to_string(height) + " picture for " + path);
    cr_.reset(cairo_create(surface_.get()));
    cairo_set_source_rgb(cr(), 1.0, 1.0, 1.0);
    cairo_paint(cr());
    cairo_set_line_join(cr(), CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr(), CAIRO_LINE_CAP_ROUND);
    cairo_select_font_face(cr(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }

  cairo_t* cr() const { return cr_.get(); }

  void colour(Colour c, double alpha = 1.0) const {
    cairo_set_source_rgba(cr(), c.r, c.g, c.b, alpha);
  }

  // Text anchored at (x, y): align 0 left, 0.5 centred, 1 right; y is the
  // vertical middle of the text.
  void text(const std::string& s, double x, double y, double size, double align = 0.0,
            Colour c = kText, bool bold = false) const {
    cairo_select_font_face(cr(), "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr(), size);
    cairo_text_extents_t e;
    cairo_text_extents(cr(), s.c_str(), &e);
    colour(c);
    cairo_move_to(cr(), x - align * e.x_advance, y + 0.35 * size);
    cairo_show_text(cr(), s.c_str());
  }

  double text_width(const std::string& s, double size) const {
    cairo_set_font_size(cr(), size);
    cairo_text_extents_t e;
    cairo_text_extents(cr(), s.c_str(), &e);
    return e.x_advance;
  }

  void line(double x0, double y0, double x1, double y1, Colour c, double width,
            double alpha = 1.0) const {
    colour(c, alpha);
    cairo_set_line_width(cr(), width);
    cairo_move_to(cr(), x0, y0);
    cairo_line_to(cr(), x1, y1);
    cairo_stroke(cr());
  }

  void dashed_line(double x0, double y0, double x1, double y1, Colour c, double width) const {
    const double dash[] = {4.0, 3.0};
    cairo_set_dash(cr(), dash, 2, 0.0);
    line(x0, y0, x1, y1, c, width);
    cairo_set_dash(cr(), nullptr, 0, 0.0);
  }

  void disk(double x, double y, double radius, Colour fill, Colour outline,
            double outline_width = 1.0) const {
    cairo_new_sub_path(cr());
    cairo_arc(cr(), x, y, radius, 0.0, 2.0 * kPi);
    colour(fill);
    cairo_fill_preserve(cr());
    colour(outline);
    cairo_set_line_width(cr(), outline_width);
    cairo_stroke(cr());
  }

  void cross(double x, double y, double half, Colour c, double width) const {
    line(x - half, y - half, x + half, y + half, c, width);
    line(x - half, y + half, x + half, y - half, c, width);
  }

  void square(double x, double y, double half, Colour fill, Colour outline) const {
    cairo_rectangle(cr(), x - half, y - half, 2 * half, 2 * half);
    colour(fill);
    cairo_fill_preserve(cr());
    colour(outline);
    cairo_set_line_width(cr(), 1.5);
    cairo_stroke(cr());
  }

  void write_png() const {
    cairo_surface_flush(surface_.get());
    // Temporary file + rename: an earlier picture survives a failed write.
    const std::string temp = tools::temp_path_for(path_);
    const cairo_status_t status = cairo_surface_write_to_png(surface_.get(), temp.c_str());
    if (status != CAIRO_STATUS_SUCCESS) {
      std::remove(temp.c_str());
      throw std::runtime_error("cannot write PNG " + path_ + ": " + cairo_status_to_string(status));
    }
    tools::commit_temp_file(temp, path_);
  }

 private:
  std::string path_;
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface_;
  std::unique_ptr<cairo_t, ContextDeleter> cr_;
};

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `target` ticks over span.
double tick_step(double span, double target) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double nice = norm < 1.5 ? 1.0 : norm < 3.5 ? 2.0 : norm < 7.5 ? 5.0 : 10.0;
  return nice * magnitude;
}

std::string tick_label(double value, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(value) < 1e-9 ? 0.0 : value);
  return buf;
}

Colour outcome_colour(TrialOutcome outcome) {
  switch (outcome) {
    case TrialOutcome::success:
      return kSuccess;
    case TrialOutcome::collision:
      return kCollision;
    case TrialOutcome::timeout:
      return kTimeout;
  }
  return kBlack;
}

// Layout of the map picture (px).
constexpr int kMapWidth = 1000;
constexpr double kMapLeft = 70, kMapRight = 30, kMapTop = 64, kMapBottom = 116;
constexpr double kMapMaxHeight = 1200;

struct MapFrame {
  double xmin, ymin, xmax, ymax;  // m
  double scale;                   // px per m
  double left, top, width, height;

  double px(double x) const { return left + (x - xmin) * scale; }
  double py(double y) const { return top + height - (y - ymin) * scale; }
};

MapFrame map_frame(const std::array<double, 4>& bounds) {
  MapFrame f{};
  f.xmin = bounds[0];
  f.ymin = bounds[1];
  f.xmax = bounds[2] > bounds[0] ? bounds[2] : bounds[0] + 1.0;
  f.ymax = bounds[3] > bounds[1] ? bounds[3] : bounds[1] + 1.0;
  const double span_x = f.xmax - f.xmin, span_y = f.ymax - f.ymin;
  f.scale = (kMapWidth - kMapLeft - kMapRight) / span_x;
  if (span_y * f.scale > kMapMaxHeight) f.scale = kMapMaxHeight / span_y;
  f.width = span_x * f.scale;
  f.height = span_y * f.scale;
  // A very tall map is narrower than the picture: centre it.
  f.left = kMapLeft + 0.5 * ((kMapWidth - kMapLeft - kMapRight) - f.width);
  f.top = kMapTop;
  return f;
}

void draw_axes(const Canvas& c, const MapFrame& f) {
  const double step = tick_step(std::max(f.xmax - f.xmin, f.ymax - f.ymin), 10.0);
  for (double x = std::ceil(f.xmin / step - 1e-9) * step; x <= f.xmax + 1e-9; x += step) {
    c.line(f.px(x), f.top, f.px(x), f.top + f.height, kGrid, 1.0);
    c.line(f.px(x), f.top + f.height, f.px(x), f.top + f.height + 5, kBlack, 1.0);
    c.text(tick_label(x, step), f.px(x), f.top + f.height + 15, 11, 0.5);
  }
  for (double y = std::ceil(f.ymin / step - 1e-9) * step; y <= f.ymax + 1e-9; y += step) {
    c.line(f.left, f.py(y), f.left + f.width, f.py(y), kGrid, 1.0);
    c.line(f.left - 5, f.py(y), f.left, f.py(y), kBlack, 1.0);
    c.text(tick_label(y, step), f.left - 8, f.py(y), 11, 1.0);
  }
  c.text("x (m)", f.left + 0.5 * f.width, f.top + f.height + 33, 12, 0.5);
  cairo_save(c.cr());
  cairo_translate(c.cr(), f.left - 48, f.top + 0.5 * f.height);
  cairo_rotate(c.cr(), -0.5 * kPi);
  c.text("y (m)", 0, 0, 12, 0.5);
  cairo_restore(c.cr());
}

// A legend row by row from the left, wrapping at the picture's width.
class Legend {
 public:
  Legend(const Canvas& c, double left, double top, double right)
      : c_(c), left_(left), right_(right), x_(left), y_(top) {}

  // `swatch` draws the symbol centred at (x, y).
  template <typename Swatch>
  void item(const std::string& label, Swatch&& swatch) {
    const double w = 30 + c_.text_width(label, 12) + 18;
    if (x_ + w > right_ && x_ > left_) {
      x_ = left_;
      y_ += 20;
    }
    swatch(x_ + 11, y_);
    c_.text(label, x_ + 26, y_, 12);
    x_ += w;
  }

 private:
  const Canvas& c_;
  double left_, right_, x_, y_;
};

}  // namespace

PictureSize trials_picture_size(const std::array<double, 4>& bounds) {
  const MapFrame f = map_frame(bounds);
  return {kMapWidth, static_cast<int>(std::lround(kMapTop + f.height + kMapBottom))};
}

void plot_trials(const Scenario& scenario, const std::vector<const TrialLog*>& logs, double d_f,
                 const std::string& title, const std::string& png_path) {
  const PictureSize size = trials_picture_size(scenario.bounds);
  const MapFrame f = map_frame(scenario.bounds);
  const Canvas c(size.width, size.height, png_path);
  cairo_t* cr = c.cr();

  draw_axes(c, f);

  // Static obstacles (footprints).
  c.colour(kStatic);
  for (const StaticBox& box : scenario.boxes) {
    const double x0 = std::max(box.min.x(), f.xmin), x1 = std::min(box.max.x(), f.xmax);
    const double y0 = std::max(box.min.y(), f.ymin), y1 = std::min(box.max.y(), f.ymax);
    if (x1 <= x0 || y1 <= y0) continue;
    cairo_rectangle(cr, f.px(x0), f.py(y1), (x1 - x0) * f.scale, (y1 - y0) * f.scale);
  }
  cairo_fill(cr);
  for (const StaticCylinder& cyl : scenario.cylinders) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, f.px(cyl.center.x()), f.py(cyl.center.y()), cyl.radius * f.scale, 0.0, 2.0 * kPi);
  }
  c.colour(kStatic);
  cairo_fill(cr);

  // Everything inside the map is clipped to the bounds.
  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_clip(cr);

  // The pedestrians' true paths during each trial.
  for (const TrialLog* log : logs) {
    for (const ObstacleTrace& obstacle : log->obstacles) {
      if (obstacle.position.empty()) continue;
      cairo_move_to(cr, f.px(obstacle.position[0].x()), f.py(obstacle.position[0].y()));
      for (const Eigen::Vector2d& p : obstacle.position)
        cairo_line_to(cr, f.px(p.x()), f.py(p.y()));
      c.colour(kPedestrian, 0.45);
      cairo_set_line_width(cr, 1.0);
      cairo_stroke(cr);
    }
  }

  // The UAV's trajectories, coloured by outcome.
  int count[3] = {0, 0, 0};
  for (const TrialLog* log : logs) {
    ++count[static_cast<int>(log->outcome)];
    if (log->position.empty()) continue;
    cairo_move_to(cr, f.px(log->position[0].x()), f.py(log->position[0].y()));
    for (const Eigen::Vector3d& p : log->position) cairo_line_to(cr, f.px(p.x()), f.py(p.y()));
    c.colour(outcome_colour(log->outcome), 0.85);
    cairo_set_line_width(cr, 2.0);
    cairo_stroke(cr);
    if (log->outcome == TrialOutcome::collision) {
      const Eigen::Vector3d& end = log->position.back();
      c.cross(f.px(end.x()), f.py(end.y()), 7.0, kCollision, 3.0);
    }
  }

  // Where each pedestrian was first detected, and the UAV at that moment.
  for (const TrialLog* log : logs) {
    const TrialMetrics metrics = compute_metrics(*log, d_f);
    for (std::size_t o = 0; o < log->obstacles.size(); ++o) {
      const int k = metrics.first_detection_sample[o];
      const ObstacleTrace& obstacle = log->obstacles[o];
      if (k < 0 || static_cast<std::size_t>(k) >= obstacle.position.size() ||
          static_cast<std::size_t>(k) >= log->position.size())
        continue;
      const Eigen::Vector2d& p = obstacle.position[static_cast<std::size_t>(k)];
      const Eigen::Vector3d& u = log->position[static_cast<std::size_t>(k)];
      c.dashed_line(f.px(u.x()), f.py(u.y()), f.px(p.x()), f.py(p.y()), {0.25, 0.25, 0.25}, 1.0);
      c.disk(f.px(p.x()), f.py(p.y()), std::max(4.0, obstacle.radius * f.scale), kDetection,
             {1, 1, 1}, 1.0);
      c.disk(f.px(u.x()), f.py(u.y()), 3.0, kBlack, kBlack, 0.5);
    }
  }

  // Start and goal.
  c.disk(f.px(scenario.start.x()), f.py(scenario.start.y()), 7.0, {1, 1, 1}, kBlack, 2.0);
  c.square(f.px(scenario.goal.x()), f.py(scenario.goal.y()), 6.0, {0.45, 0.1, 0.6}, kBlack);
  cairo_restore(cr);

  // Bounds frame.
  c.colour(kBlack);
  cairo_set_line_width(cr, 1.5);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_stroke(cr);

  // Title and subtitle.
  c.text(title, 0.5 * size.width, 20, 17, 0.5, kText, true);
  char subtitle[200];
  std::snprintf(
      subtitle, sizeof subtitle,
      "%zu trials: %d success, %d collision, %d timeout; first detections shown (d_f = %.1f m)",
      logs.size(), count[0], count[1], count[2], d_f);
  c.text(subtitle, 0.5 * size.width, 44, 12, 0.5);

  // Legend below the axes.
  Legend legend(c, kMapLeft, f.top + f.height + 62, size.width - 10.0);
  legend.item("success (" + std::to_string(count[0]) + ")",
              [&](double x, double y) { c.line(x - 10, y, x + 10, y, kSuccess, 2.5); });
  legend.item("collision (" + std::to_string(count[1]) + ")", [&](double x, double y) {
    c.line(x - 10, y, x + 4, y, kCollision, 2.5);
    c.cross(x + 5, y, 4.0, kCollision, 2.0);
  });
  legend.item("timeout (" + std::to_string(count[2]) + ")",
              [&](double x, double y) { c.line(x - 10, y, x + 10, y, kTimeout, 2.5); });
  legend.item("pedestrian path",
              [&](double x, double y) { c.line(x - 10, y, x + 10, y, kPedestrian, 1.0); });
  legend.item("pedestrian at first detection", [&](double x, double y) {
    c.disk(x + 5, y, 5.0, kDetection, {1, 1, 1});
    c.dashed_line(x - 10, y, x + 1, y, {0.25, 0.25, 0.25}, 1.0);
  });
  legend.item("UAV at that moment",
              [&](double x, double y) { c.disk(x, y, 3.0, kBlack, kBlack, 0.5); });
  legend.item("start", [&](double x, double y) { c.disk(x, y, 6.0, {1, 1, 1}, kBlack, 2.0); });
  legend.item("goal", [&](double x, double y) { c.square(x, y, 5.0, {0.45, 0.1, 0.6}, kBlack); });
  legend.item("static obstacle", [&](double x, double y) {
    cairo_rectangle(c.cr(), x - 8, y - 6, 16, 12);
    c.colour(kStatic);
    cairo_fill(c.cr());
  });

  c.write_png();
}

// ------------------------------------------------------------ Table II bars

PictureSize table2_picture_size() { return {1200, 500}; }

void plot_table2(const Results& results, const std::string& png_path) {
  const PictureSize size = table2_picture_size();
  const Canvas c(size.width, size.height, png_path);
  cairo_t* cr = c.cr();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();

  std::vector<std::string> methods;
  for (const std::string& m : results.method_order)
    if (results.average.count(m)) methods.push_back(m);

  std::string over;
  for (std::size_t i = 0; i < results.average_over.size(); ++i)
    over += (i ? ", " : "") + results.average_over[i];
  c.text("Table II: ours (mean over " + (over.empty() ? std::string("no scenario") : over) +
             ") against the paper",
         0.5 * size.width, 22, 17, 0.5, kText, true);

  struct Panel {
    const char* title;
    const char* format;
    double (*ours)(const MethodSummary&);
    double (*paper)(const PaperRow&);
  };
  const Panel panels[3] = {
      {"success %", "%.0f", [](const MethodSummary& s) { return 100.0 * s.success_ratio; },
       [](const PaperRow& p) { return 100.0 * p.success; }},
      {"lead time s", "%.2f", [](const MethodSummary& s) { return s.lead_time_s; },
       [](const PaperRow& p) { return p.lead_time_s; }},
      {"coverage %", "%.1f", [](const MethodSummary& s) { return 100.0 * s.coverage_ratio; },
       [](const PaperRow& p) { return 100.0 * p.coverage; }},
  };

  const double panel_width = size.width / 3.0;
  const double top = 80, bottom = size.height - 90.0;
  for (int k = 0; k < 3; ++k) {
    const Panel& panel = panels[k];
    const double left = k * panel_width + 60, right = (k + 1) * panel_width - 15;
    std::vector<double> ours, paper;
    double vmax = 0.0;
    for (const std::string& m : methods) {
      ours.push_back(panel.ours(results.average.at(m)));
      const auto it = paper_table2().find(m);
      paper.push_back(it == paper_table2().end() ? nan : panel.paper(it->second));
      if (std::isfinite(ours.back())) vmax = std::max(vmax, ours.back());
      if (std::isfinite(paper.back())) vmax = std::max(vmax, paper.back());
    }
    if (!(vmax > 0.0)) vmax = 1.0;
    const double step = tick_step(vmax * 1.15, 5.0);
    const double ymax = std::ceil(vmax * 1.15 / step) * step;
    auto py = [&](double v) { return bottom - (v / ymax) * (bottom - top); };

    c.text(panel.title, 0.5 * (left + right), 55, 14, 0.5, kText, true);
    for (double v = 0.0; v <= ymax + 1e-9; v += step) {
      c.line(left, py(v), right, py(v), kGrid, 1.0);
      c.line(left - 5, py(v), left, py(v), kBlack, 1.0);
      c.text(tick_label(v, step), left - 8, py(v), 11, 1.0);
    }
    c.line(left, top, left, bottom, kBlack, 1.0);
    c.line(left, bottom, right, bottom, kBlack, 1.0);

    if (methods.empty()) c.text("no results", 0.5 * (left + right), 0.5 * (top + bottom), 13, 0.5);
    const double group = (right - left) / std::max<std::size_t>(1, methods.size());
    const double bar = 0.34 * group;
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const double centre = left + (i + 0.5) * group;
      const double values[2] = {ours[i], paper[i]};
      const Colour colours[2] = {kOurs, kPaper};
      for (int b = 0; b < 2; ++b) {
        const double x = centre + (b == 0 ? -bar - 1 : 1);
        char label[32];
        if (std::isfinite(values[b])) {
          cairo_rectangle(cr, x, py(values[b]), bar, bottom - py(values[b]));
          c.colour(colours[b]);
          cairo_fill(cr);
          std::snprintf(label, sizeof label, panel.format, values[b]);
        } else {
          std::snprintf(label, sizeof label, "n/a");
        }
        c.text(label, x + 0.5 * bar, (std::isfinite(values[b]) ? py(values[b]) : bottom) - 9, 10,
               0.5);
      }
      c.text(method_display_name(methods[i]), centre, bottom + 16, 12, 0.5);
    }
  }

  // Legend.
  const double y = size.height - 35.0;
  const std::string ours_label = "ours (this run)";
  const double w1 = 24 + c.text_width(ours_label, 12),
               w2 = 24 + c.text_width("paper (Table II)", 12);
  double x = 0.5 * (size.width - (w1 + 30 + w2));
  cairo_rectangle(cr, x, y - 7, 16, 14);
  c.colour(kOurs);
  cairo_fill(cr);
  c.text(ours_label, x + 22, y, 12);
  x += w1 + 30;
  cairo_rectangle(cr, x, y - 7, 16, 14);
  c.colour(kPaper);
  cairo_fill(cr);
  c.text("paper (Table II)", x + 22, y, 12);

  c.write_png();
}

PictureSize bound_picture_size(std::size_t methods) {
  return {static_cast<int>(40 + 260 * std::max<std::size_t>(1, methods)), 330};
}

void plot_bound(const Results& results, const std::string& scenario, const std::string& png_path) {
  std::vector<std::string> methods;
  const auto sit = results.scenarios.find(scenario);
  if (sit != results.scenarios.end())
    for (const std::string& m : results.method_order)
      if (sit->second.count(m)) methods.push_back(m);
  const PictureSize size = bound_picture_size(methods.size());
  const Canvas c(size.width, size.height, png_path);
  c.text(
      scenario +
          ": lead time achieved against possible (360° camera from the flown path), per encounter",
      0.5 * size.width, 20, 14, 0.5, kText, true);
  double vmax = 0.5;
  for (const TrialRecord& r : results.trials)
    if (r.scenario == scenario)
      for (const Encounter& e : r.metrics.encounter_list)
        if (std::isfinite(e.lead_possible)) vmax = std::max(vmax, e.lead_possible);
  const double step = tick_step(vmax * 1.05, 4.0);
  const double vtop = std::ceil(vmax * 1.05 / step) * step;
  if (methods.empty()) c.text("no trials", 0.5 * size.width, 0.5 * size.height, 13, 0.5);
  for (std::size_t k = 0; k < methods.size(); ++k) {
    const double left = 60 + 260.0 * k, right = left + 200, top = 60, bottom = 260;
    const auto px = [&](double v) { return left + v / vtop * (right - left); };
    const auto py = [&](double v) { return bottom - v / vtop * (bottom - top); };
    for (double v = 0.0; v <= vtop + 1e-9; v += step) {
      c.line(px(v), top, px(v), bottom, kGrid, 1.0);
      c.line(left, py(v), right, py(v), kGrid, 1.0);
      c.text(tick_label(v, step), left - 6, py(v), 10, 1.0);
      c.text(tick_label(v, step), px(v), bottom + 12, 10, 0.5);
    }
    c.line(left, bottom, right, bottom, kBlack, 1.0);
    c.line(left, top, left, bottom, kBlack, 1.0);
    c.line(px(0), py(0), px(vtop), py(vtop), kPaper, 1.5);  // achieved = possible
    const MethodSummary& s = sit->second.at(methods[k]);
    char title[96];
    if (std::isfinite(s.camera_efficiency.value)) {
      std::snprintf(title, sizeof title, "%s: efficiency %.2f",
                    method_display_name(methods[k]).c_str(), s.camera_efficiency.value);
    } else {
      std::snprintf(title, sizeof title, "%s: efficiency n/a",
                    method_display_name(methods[k]).c_str());
    }
    c.text(title, 0.5 * (left + right), top - 14, 12, 0.5, kText, true);
    c.text("possible lead s", 0.5 * (left + right), bottom + 30, 11, 0.5);
    c.text("achieved s", left + 4, top + 8, 10, 0.0);
    for (const TrialRecord& r : results.trials) {
      if (r.scenario != scenario || r.method != methods[k]) continue;
      for (const Encounter& e : r.metrics.encounter_list) {
        if (!std::isfinite(e.lead_possible)) continue;
        cairo_arc(c.cr(), px(e.lead_possible), py(e.lead), 3.0, 0.0, 2.0 * M_PI);
        c.colour(kOurs, 0.6);
        cairo_fill(c.cr());
      }
    }
  }
  c.write_png();
}

}  // namespace spot::sim
