// Animated GIF of a trial (tools/sim/animation.hpp).
#include "tools/sim/animation.hpp"

#include <cstdio>
#include <gif_lib.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "tools/common/atomic_file.hpp"
#include "tools/common/image.hpp"

namespace spot::sim {

struct Animation::Impl {
  Scenario scenario;
  std::string path;
  int every, scale, count = 0;
  int width = 0, height = 0;
  std::vector<std::vector<GifByteType>> frames;  // palette indices
};

namespace {

// 6×6×6 colour cube: index = 36 r + 6 g + b, levels 0, 51, …, 255.
GifByteType quantise(tools::Rgb c) {
  const auto q = [](std::uint8_t v) { return static_cast<int>((v + 25) / 51); };
  return static_cast<GifByteType>(36 * q(c.r) + 6 * q(c.g) + q(c.b));
}

void overlay(tools::Image& img, const ReplanView& v, int scale) {
  const GridGeometry g = v.planner->inflated_occupancy().geometry();
  const auto px = [&](double x, double y) {
    return std::pair<double, double>((x - g.origin_x) / g.resolution * scale,
                                     (g.ny - (y - g.origin_y) / g.resolution) * scale);
  };
  const ConstGridView inflated = v.planner->inflated_occupancy();
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      if (inflated.row(j)[i] >= 0.5f)
        img.fill_rect(i * scale, (g.ny - 1 - j) * scale, (i + 1) * scale, (g.ny - j) * scale,
                      {128, 128, 128});
  const UniformBSpline* traj = v.output->trajectory;
  if (traj != nullptr) {
    const double t0 = v.time - v.output->trajectory_start;
    for (double t = std::max(0.0, t0); t + 0.05 <= traj->duration(); t += 0.05) {
      const auto a = px(traj->position(t).x(), traj->position(t).y());
      const auto b = px(traj->position(t + 0.05).x(), traj->position(t + 0.05).y());
      img.line(a.first, a.second, b.first, b.second, {255, 255, 255}, 2);
    }
  }
  const double range = v.planner->params().fov.range_max;
  const double half = 0.5 * v.planner->params().fov.hfov_deg * M_PI / 180.0;
  const auto c = px(v.position.x(), v.position.y());
  for (double s : {-half, half}) {
    const auto e = px(v.position.x() + range * std::cos(v.camera_yaw + s),
                      v.position.y() + range * std::sin(v.camera_yaw + s));
    img.line(c.first, c.second, e.first, e.second, {255, 255, 0}, 1);
  }
  const auto target = px(v.position.x() + range * std::cos(v.output->camera_yaw_target),
                         v.position.y() + range * std::sin(v.output->camera_yaw_target));
  img.line(c.first, c.second, target.first, target.second, {255, 153, 0}, 1);
  img.disk(c.first, c.second, 4 * scale, {255, 0, 255});
  for (const Eigen::Vector2d& o : v.obstacles) {
    const auto p = px(o.x(), o.y());
    img.disk(p.first, p.second, 3 * scale, {255, 0, 0});
  }
  for (const RecognizedObstacle& o : v.output->obstacles) {
    const auto p = px(o.x, o.y);
    img.circle(p.first, p.second, 5 * scale, {0, 255, 255});
  }
  // Where each pedestrian was when it first became detectable (the
  // opportunity bound's 360° camera: green ring) and when the camera first
  // detected it (yellow ring), with the UAV's position then (small dot).
  if (v.log == nullptr) return;
  for (const ObstacleTrace& o : v.log->obstacles) {
    const auto mark = [&](const std::vector<std::uint8_t>& flags, tools::Rgb colour, int radius) {
      const auto it = std::find(flags.begin(), flags.end(), std::uint8_t{1});
      if (it == flags.end()) return;
      const auto k = static_cast<std::size_t>(it - flags.begin());
      if (k >= o.position.size() || k >= v.log->position.size()) return;
      const auto p = px(o.position[k].x(), o.position[k].y());
      img.circle(p.first, p.second, radius * scale, colour);
      const auto u = px(v.log->position[k].x(), v.log->position[k].y());
      img.disk(u.first, u.second, 1.5 * scale, colour);
    };
    mark(o.detectable, {0, 255, 0}, 8);
    mark(o.detected, {255, 255, 0}, 6);
  }
}

}  // namespace

Animation::Animation(const Scenario& scenario, std::string path, int every, int scale)
    : impl_(std::make_unique<Impl>()) {
  impl_->scenario = scenario;
  impl_->path = std::move(path);
  impl_->every = std::max(1, every);
  impl_->scale = std::max(1, scale);
}

Animation::~Animation() = default;

int Animation::frames() const { return static_cast<int>(impl_->frames.size()); }

void Animation::add(const ReplanView& v) {
  if (impl_->count++ % impl_->every != 0) return;
  const int s = impl_->scale;
  tools::Image belief = tools::heat_map(v.planner->potential_belief(), 0.0, 1.0, s);
  ConstGridView urgency = v.planner->potential_urgency();
  float hi = 1e-6f;
  for (int j = 0; j < urgency.geometry().ny; ++j)
    for (int i = 0; i < urgency.geometry().nx; ++i) hi = std::max(hi, urgency.row(j)[i]);
  tools::Image urg = tools::heat_map(urgency, 0.0, hi, s);
  overlay(belief, v, s);
  overlay(urg, v, s);
  tools::Image both(belief.width() + urg.width() + 4, belief.height(), {0, 0, 0});
  both.paste(belief, 0, 0);
  both.paste(urg, belief.width() + 4, 0);
  impl_->width = both.width();
  impl_->height = both.height();
  std::vector<GifByteType> idx(static_cast<std::size_t>(both.width()) * both.height());
  for (int y = 0; y < both.height(); ++y)
    for (int x = 0; x < both.width(); ++x)
      idx[static_cast<std::size_t>(y) * both.width() + x] = quantise(both.get(x, y));
  impl_->frames.push_back(std::move(idx));
}

void Animation::finish() {
  const std::string& path = impl_->path;
  if (impl_->frames.empty()) throw std::runtime_error(path + ": no frames to write");
  int err = 0;
  // Temporary file + rename (tools/common/atomic_file.hpp).
  const std::string temp = tools::temp_path_for(path);
  GifFileType* gif = EGifOpenFileName(temp.c_str(), false, &err);
  if (gif == nullptr)
    throw std::runtime_error(path + ": cannot write (" + std::string(GifErrorString(err)) + ")");
  std::vector<GifColorType> colours(256);
  for (int r = 0; r < 6; ++r)
    for (int g = 0; g < 6; ++g)
      for (int b = 0; b < 6; ++b)
        colours[static_cast<std::size_t>(36 * r + 6 * g + b)] = {static_cast<GifByteType>(51 * r),
                                                                 static_cast<GifByteType>(51 * g),
                                                                 static_cast<GifByteType>(51 * b)};
  ColorMapObject* map = GifMakeMapObject(256, colours.data());
  EGifSetGifVersion(gif, true);  // GIF89a: frame delays and looping
  bool ok = EGifPutScreenDesc(gif, impl_->width, impl_->height, 8, 0, map) == GIF_OK;
  // Loop forever (NETSCAPE2.0 application extension).
  const GifByteType netscape[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  const GifByteType loop[] = {1, 0, 0};
  ok = ok && EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_OK &&
       EGifPutExtensionBlock(gif, sizeof netscape, netscape) == GIF_OK &&
       EGifPutExtensionBlock(gif, sizeof loop, loop) == GIF_OK &&
       EGifPutExtensionTrailer(gif) == GIF_OK;
  const int delay_cs = 10 * impl_->every;  // replans are 0.1 s apart at 30 Hz frames
  for (const auto& frame : impl_->frames) {
    GraphicsControlBlock gcb{};
    gcb.DisposalMode = DISPOSAL_UNSPECIFIED;
    gcb.DelayTime = delay_cs;
    gcb.TransparentColor = NO_TRANSPARENT_COLOR;
    GifByteType ext[4];
    EGifGCBToExtension(&gcb, ext);
    ok = ok && EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, 4, ext) == GIF_OK;
    ok = ok && EGifPutImageDesc(gif, 0, 0, impl_->width, impl_->height, false, nullptr) == GIF_OK;
    for (int y = 0; ok && y < impl_->height; ++y)
      ok = EGifPutLine(
               gif,
               const_cast<GifByteType*>(frame.data() + static_cast<std::size_t>(y) * impl_->width),
               impl_->width) == GIF_OK;
  }
  GifFreeMapObject(map);
  const int close = EGifCloseFile(gif, &err);
  if (!ok || close != GIF_OK) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": GIF encoding failed");
  }
  tools::commit_temp_file(temp, path);
}

}  // namespace spot::sim
