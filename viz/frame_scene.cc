#include "viz/frame_scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/input_file.h"
#include "render/camera.h"

namespace qocsim::viz {
namespace {

using render::Anchor;
using render::Rgb;

// Every colour a frame uses, named once: the legend explains each.
constexpr Rgb kMet{0.15f, 0.65f, 0.3f}, kFar{0.85f, 0.2f, 0.2f};  // disagreement ramp ends
constexpr Rgb kLostFlash{1.0f, 0.85f, 0.1f};
// The safety layer holding a robot, holding it deadlocked, and a body touching another.
constexpr Rgb kHeld{0.1f, 0.7f, 0.85f}, kDeadlocked{0.8f, 0.15f, 0.7f},
    kContact{0.08f, 0.08f, 0.1f};
constexpr Rgb kWheel{0.16f, 0.16f, 0.18f};
constexpr Rgb kMarker{0.05f, 0.05f, 0.05f};
constexpr Rgb kTrail{0.3f, 0.4f, 0.6f};
constexpr Rgb kMeeting{0.85f, 0.1f, 0.1f}, kSlotRing{0.92f, 0.55f, 0.55f};
constexpr Rgb kUplink{0.2f, 0.45f, 0.8f}, kLate{0.55f, 0.3f, 0.7f}, kDownlink{0.95f, 0.55f, 0.15f};
constexpr Rgb kInk{0.1f, 0.1f, 0.12f}, kGrey{0.45f, 0.45f, 0.5f}, kPaper{1, 1, 1};

Rgb Ramp(float k) {
  return {kMet.r + (kFar.r - kMet.r) * k, kMet.g + (kFar.g - kMet.g) * k,
          kMet.b + (kFar.b - kMet.b) * k};
}

// 1, 2 or 5 times a power of ten, the largest not above v.
double NiceBelow(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  return v >= 5 * p ? 5 * p : v >= 2 * p ? 2 * p : p;
}

void Ring(render::RenderScene& s, double x, double y, double radius, Rgb c, int segments = 32) {
  for (int k = 0; k < segments; ++k) {
    const double a0 = 2 * M_PI * k / segments, a1 = 2 * M_PI * (k + 1) / segments;
    s.lines.push_back({static_cast<float>(x + radius * std::cos(a0)),
                       static_cast<float>(y + radius * std::sin(a0)), 0.01f,
                       static_cast<float>(x + radius * std::cos(a1)),
                       static_cast<float>(y + radius * std::sin(a1)), 0.01f, c});
  }
}

std::string Seconds(double t) { return fmt::format("{:.3g} s", t); }

}  // namespace

core::Result<std::vector<CameraKey>> LoadCameraPath(const std::string& path) {
  auto text = core::ReadInputFile(path, 16 * core::kMiB, "--camera-path");
  if (!text.ok()) return text.error();
  std::istringstream in(*text);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  constexpr const char* kHeader = "t_s,x_m,y_m,distance_m,azimuth_deg,elevation_deg";
  if (line != kHeader) {
    return core::BadInput(fmt::format("the header must be {}", kHeader), core::AtFile(path + ":1"));
  }
  std::vector<CameraKey> keys;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty() || line == "\r") continue;
    const auto row = core::ParseCsvNumbers(line, 6);
    const core::Where where = core::AtFile(fmt::format("{}:{}", path, line_no));
    if (!row) return core::BadInput(fmt::format("expected {} (six numbers)", kHeader), where);
    const CameraKey k{(*row)[0], (*row)[1], (*row)[2], (*row)[3], (*row)[4], (*row)[5]};
    if (k.t < 0 || (!keys.empty() && k.t <= keys.back().t)) {
      return core::BadInput("t_s must be >= 0 and increase from row to row", where);
    }
    if (!(k.distance > 0.1 && k.distance < 1e5)) {
      return core::BadInput("distance_m must be in (0.1, 100000)", where);
    }
    if (!(k.elevation_deg >= 1 && k.elevation_deg <= 90)) {
      return core::BadInput("elevation_deg must be in [1, 90]", where);
    }
    keys.push_back(k);
  }
  if (keys.empty()) return core::BadInput("no keyframes", core::AtFile(path));
  return keys;
}

FrameComposer::FrameComposer(const sim::Recording& r, const FrameOptions& o, int width, int height,
                             TextWidthFn text_width)
    : r_(r),
      o_(o),
      w_(width),
      h_(height),
      ui_(std::min(static_cast<float>(height) / 720.0f, static_cast<float>(width) / 1000.0f)),
      text_width_(std::move(text_width)) {
  for (int i = 0; i < r.robots; ++i) {
    const auto& p = r.frames.front().points[i];
    extent_ =
        std::max(extent_, std::hypot(p.x - r.consensus_point.x, p.y - r.consensus_point.y) + 1.0);
    d0_.push_back(std::max(Disagreement(r, 0, i), 1e-9));
  }
  double d0_sq = 0;
  for (const double d : d0_) d0_sq += d * d;
  double auc = 0, prev_t = 0, prev_sq = 0;
  for (std::size_t f = 0; f < r.frames.size(); ++f) {
    double sum = 0, sq = 0;
    for (int i = 0; i < r.robots; ++i) {
      const double d = Disagreement(r, f, i);
      sum += d, sq += d * d;
    }
    mean_delta_.push_back(sum / r.robots);
    // The run's own integrals where the recording has them; else the frames' trapezoid, which
    // depends on the frame rate.
    if (f > 0) auc += 0.5 * (sq + prev_sq) * (r.frames[f].t - prev_t) / d0_sq;
    fleet_auc_.push_back(r.fleet_auc_so_far.size() == r.frames.size() ? r.fleet_auc_so_far[f]
                                                                      : auc);
    prev_t = r.frames[f].t, prev_sq = sq;
  }
  // Losses of the periods started by each frame's time.
  SoFar sum;
  for (const sim::Frame& frame : r.frames) {
    while (sum.periods < r.period_losses.size() &&
           core::ToSeconds(r.sample_offset_ns +
                           static_cast<core::TimeNs>(sum.periods) * r.period_ns) <= frame.t) {
      const sim::PeriodLosses& p = r.period_losses[sum.periods++];
      sum.uplink += p.uplink, sum.late += p.late, sum.downlink += p.downlink;
    }
    so_far_.push_back(sum);
  }
  // The inset goes to the corner that hides the fewest robots over the run.
  legend_rows_ = LegendItems().size();
  if (o_.overlay) {
    const int order[] = {2, 3, 1, 0};  // preferred first on a tie
    long hidden[4] = {0, 0, 0, 0};
    const std::size_t every = std::max<std::size_t>(1, r.frames.size() / 50);
    for (std::size_t f = 0; f < r.frames.size(); f += every) {
      const Eigen::Matrix4f vp = render::ViewProjection(CameraAt(f), w_, h_);
      for (const core::Pose3& p : r.frames[f].bodies) {
        float px, py;
        if (!render::ProjectToPixel(vp, w_, h_, p.x, p.y, p.z, px, py)) continue;
        for (const int corner : order) {
          const Box box = InsetBox(corner);
          hidden[corner] += px >= box.x0 && px <= box.x1 && py >= box.y0 && py <= box.y1;
        }
      }
    }
    inset_corner_ = order[0];
    for (const int corner : order) {
      if (hidden[corner] < hidden[inset_corner_]) inset_corner_ = corner;
    }
  }
}

render::Camera FrameComposer::CameraAt(std::size_t f) const {
  render::Camera c;
  c.target_x = r_.consensus_point.x;
  c.target_y = r_.consensus_point.y;
  if (!o_.path.empty()) {
    const double t = r_.frames[f].t;
    std::size_t k = 0;
    while (k + 1 < o_.path.size() && o_.path[k + 1].t <= t) ++k;
    const CameraKey& a = o_.path[k];
    const CameraKey& b = o_.path[std::min(k + 1, o_.path.size() - 1)];
    const double u = b.t > a.t ? std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0) : 0.0;
    auto mix = [u](double p, double q) { return p + (q - p) * u; };
    c.target_x = mix(a.x, b.x);
    c.target_y = mix(a.y, b.y);
    c.distance = mix(a.distance, b.distance);
    c.azimuth_deg = mix(a.azimuth_deg, b.azimuth_deg);
    c.elevation_deg = mix(a.elevation_deg, b.elevation_deg);
    return c;
  }
  switch (o_.camera) {
    case CameraMode::kTop:
      c.orthographic = true;
      c.half_height = extent_;
      break;
    case CameraMode::kPerspective:
      c.distance = 2.18 * extent_;
      c.azimuth_deg = -101;
      c.elevation_deg = 41;
      break;
    case CameraMode::kFollow: {
      const core::Pose3& b = r_.frames[f].bodies[o_.follow];
      c.target_x = b.x, c.target_y = b.y, c.target_z = b.z;
      c.distance = std::max(6.0, 8.0 * r_.length);
      c.azimuth_deg = -101;
      c.elevation_deg = 35;
      break;
    }
  }
  return c;
}

render::RenderScene FrameComposer::Compose(std::size_t f) const {
  render::RenderScene s;
  s.camera = CameraAt(f);
  s.floor_centre = {s.camera.target_x, s.camera.target_y};
  s.floor_extent = std::max(extent_, s.camera.distance);
  AddWorld(s, f);
  if (o_.overlay) AddOverlay(s, f);
  return s;
}

void FrameComposer::AddWorld(render::RenderScene& s, std::size_t f) const {
  const sim::Frame& fr = r_.frames[f];
  // Targets, faint: the formation's slots, or the meeting point.
  if (r_.offsets.empty()) {
    Ring(s, r_.consensus_point.x, r_.consensus_point.y, 0.6, kMeeting);
  } else {
    for (const core::Point2& o : r_.offsets) {
      Ring(s, r_.consensus_point.x + o.x, r_.consensus_point.y + o.y, 0.5 * r_.width, kSlotRing,
           16);
    }
  }
  for (int i = 0; i < r_.robots; ++i) {
    const float k = static_cast<float>(std::clamp(Disagreement(r_, f, i) / d0_[i], 0.0, 1.0));
    const char safety = fr.safety.empty() ? 0 : fr.safety[i];
    const bool touching = !fr.contact.empty() && fr.contact[i] != 0;
    const Rgb colour = touching                                        ? kContact
                       : safety == char(agv::SafetyState::kDeadlocked) ? kDeadlocked
                       : safety == char(agv::SafetyState::kStopped)    ? kHeld
                       : fr.lost[i]                                    ? kLostFlash
                                                                       : Ramp(k);
    if (r_.ideal()) {  // a point robot: a disc of its own size
      render::MeshInstance disc;
      disc.pose = {fr.points[i].x, fr.points[i].y, 0, 0, 0, 0};
      disc.sx = disc.sy = static_cast<float>(o_.ideal_size);
      disc.sz = 0.03f;
      disc.colour = colour;
      s.discs.push_back(disc);
      if (i == o_.follow) Ring(s, fr.points[i].x, fr.points[i].y, o_.ideal_size, kInk);
      continue;
    }
    const core::Pose3& body = fr.bodies[i];
    s.bodies.push_back({body, 1, 1, 1, colour});
    if (i == o_.follow) Ring(s, body.x, body.y, 0.75 * r_.length, kInk);
    for (const agv::Wheel& w : r_.wheels) {
      s.wheels.push_back({render::InBodyFrame(body, w.x, w.y, w.z), static_cast<float>(w.radius),
                          static_cast<float>(w.width), static_cast<float>(w.radius), kWheel});
    }
    if (o_.show_lookahead) {  // on top of the body, above the controlled point
      render::MeshInstance m;
      m.pose = {fr.points[i].x, fr.points[i].y, body.z + r_.height + 0.005, 0, 0, 0};
      m.sx = m.sy = 0.08f;
      m.sz = 0.01f;
      m.colour = kMarker;
      s.discs.push_back(m);
    }
  }
  if (r_.robots <= 200 && f > 0) {  // trails of the last second of simulated time
    const double interval = r_.frames[1].t - r_.frames[0].t;
    const auto per_second = static_cast<std::size_t>(std::lround(1.0 / interval));
    const std::size_t from = f >= per_second ? f - per_second : 0;
    for (int i = 0; i < r_.robots; ++i) {
      for (std::size_t g = from + 1; g <= f; ++g) {
        const core::Point2 a = r_.frames[g - 1].points[i], b = r_.frames[g].points[i];
        s.lines.push_back({static_cast<float>(a.x), static_cast<float>(a.y), 0.02f,
                           static_cast<float>(b.x), static_cast<float>(b.y), 0.02f, kTrail});
      }
    }
  }
}

FrameComposer::Box FrameComposer::InsetBox(int corner) const {
  const float u = ui_, bw = 300 * u, bh = 170 * u, m = 14 * u;
  const float top = 118 * u, bottom = h_ - 92 * u;  // below the title and legend, above the strip
  const bool right = corner == 1 || corner == 3, lower = corner >= 2;
  // Top right: below the legend, whose height is its rows' (AddLegend).
  const float legend_bottom = 16 * u + 20 * u * static_cast<float>(legend_rows_);
  const float upper = right ? std::max(top + 20 * u, legend_bottom + m) : top + 20 * u;
  const float x0 = right ? w_ - m - bw : m, y0 = lower ? bottom - bh : upper;
  return {x0, y0, x0 + bw, y0 + bh};
}

// Draws the overlay's primitives into a frame's scene, in units of its scale.
struct FrameComposer::Pen {
  render::RenderScene& s;
  float u;
  int body, small, title;
  void Text(std::string str, float x, float y, int size, Rgb c = kInk,
            Anchor a = Anchor::kLeft) const {
    s.texts.push_back({std::move(str), x, y, size, c, a});
  }
  void Panel(float x0, float y0, float x1, float y1) const {
    s.rects.push_back({x0, y0, x1, y1, kPaper, 0.82f});
  }
  void Line(float x0, float y0, float x1, float y1, Rgb c, float width = 1) const {
    s.overlay_lines.push_back({x0, y0, x1, y1, c, width * u});
  }
};

FrameComposer::Strip FrameComposer::StripBox() const {
  const float u = ui_;
  const float y0 = h_ - 82 * u, y1 = h_ - 8 * u, x0 = 8 * u, x1 = w_ - 8 * u;
  return {x0, y0, x1, y1, std::min(360 * u, 0.35f * w_), y0 + 22 * u, y1 - 18 * u};
}

void FrameComposer::AddOverlay(render::RenderScene& s, std::size_t f) const {
  const float u = ui_;
  const Pen pen{s, u, static_cast<int>(std::lround(14 * u)), static_cast<int>(std::lround(12 * u)),
                static_cast<int>(std::lround(18 * u))};
  AddTitle(pen, f);
  AddLegend(pen);
  AddInset(pen, f);
  AddLossStrip(pen, f);
  AddSlotBar(pen);
  AddScaleBar(pen);
}

void FrameComposer::AddTitle(const Pen& pen, std::size_t f) const {
  const int body = pen.body, title = pen.title;
  const float u = pen.u;
  const double t = r_.frames[f].t;
  // Title block, top left: what, when, how it is going.
  const SoFar& so_far = so_far_[f];
  const double interval = r_.frames.size() > 1 ? r_.frames[1].t - r_.frames[0].t : 0;
  std::vector<std::string> lines;
  lines.push_back(o_.label.empty() ? (r_.scene.empty() ? "recorded run" : r_.scene) : o_.label);
  const bool slots = r_.link == sim::RecordedLink::kSlots;
  if (r_.format >= 2 && !slots) {
    lines.push_back(fmt::format("{} robots, model {}, {} link, late commands: {}", r_.robots,
                                r_.model_name(), sim::ToString(r_.link), r_.late_command));
  } else if (r_.format >= 2) {
    lines.push_back(fmt::format("{} robots, model {}, scheme {} ({} rule), slots {}", r_.robots,
                                r_.model_name(), r_.scheme, r_.rule, r_.pattern));
  } else {
    lines.push_back(fmt::format("{} robots, slots {}", r_.robots, r_.pattern));
  }
  // The video's speed against simulated time (not the computation's real-time factor).
  lines.push_back(
      fmt::format("t = {:.2f} s   (video at {:.2g}x simulated time)", t, interval * o_.fps));
  std::string status = fmt::format("fleet AUC so far {:.3g} s", fleet_auc_[f]);
  if (!r_.period_losses.empty()) {
    status += fmt::format(", loops lost {}/{} (UL {}, late {}, DL {})",
                          so_far.uplink + so_far.late + so_far.downlink, so_far.periods * r_.robots,
                          so_far.uplink, so_far.late, so_far.downlink);
  }
  lines.push_back(status);
  float title_w = 0;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    title_w = std::max(title_w, text_width_(lines[k], k == 0 ? title : body));
  }
  pen.Panel(8 * u, 8 * u, 24 * u + title_w, 16 * u + 22 * u * lines.size());
  for (std::size_t k = 0; k < lines.size(); ++k) {
    pen.Text(lines[k], 16 * u, 30 * u + 22 * u * k, k == 0 ? title : body);
  }
}

std::vector<FrameComposer::LegendItem> FrameComposer::LegendItems() const {
  std::vector<LegendItem> items = {{kMet, "disagreement |d|/|d(0)|: 0 ... 1", true},
                                   {kLostFlash, "its loop failed this period"},
                                   {r_.offsets.empty() ? kMeeting : kSlotRing,
                                    r_.offsets.empty() ? "meeting point" : "formation slots"}};
  if (!r_.frames.empty() && !r_.frames.front().safety.empty()) {
    items.push_back({kHeld, "held by its safety layer"});
    items.push_back({kDeadlocked, "held, deadlocked"});
  }
  if (!r_.ideal() && !r_.frames.empty() && !r_.frames.front().contact.empty()) {
    items.push_back({kContact, "touching another robot"});
  }
  if (r_.robots <= 200) items.push_back({kTrail, "path of the last 1 s"});
  if (!r_.ideal() && !r_.wheels.empty()) items.push_back({kWheel, "wheels"});
  if (o_.follow >= 0) items.push_back({kInk, fmt::format("robot {} (followed)", o_.follow)});
  if (o_.show_lookahead || r_.ideal()) {
    items.push_back({r_.ideal() ? kMet : kMarker,
                     r_.ideal() ? "ideal robot (disc, not to scale)" : "controlled point"});
  }
  return items;
}

void FrameComposer::AddLegend(const Pen& pen) const {
  const float u = pen.u;
  const int small = pen.small;
  // Legend, top right: every colour of the frame.
  const std::vector<LegendItem> items = LegendItems();
  float legend_w = 0;
  for (const LegendItem& it : items) legend_w = std::max(legend_w, text_width_(it.what, small));
  const float lx1 = w_ - 8 * u, lx0 = lx1 - legend_w - 62 * u;
  pen.Panel(lx0, 8 * u, lx1, 16 * u + 20 * u * items.size());
  for (std::size_t k = 0; k < items.size(); ++k) {
    const float y = 16 * u + 20 * u * k, sx = lx0 + 8 * u;
    if (items[k].ramp) {
      for (int j = 0; j < 10; ++j) {
        pen.s.rects.push_back(
            {sx + 4 * u * j, y + 3 * u, sx + 4 * u * (j + 1), y + 15 * u, Ramp(j / 9.0f)});
      }
    } else {
      pen.s.rects.push_back({sx, y + 3 * u, sx + 40 * u, y + 15 * u, items[k].colour});
    }
    pen.Text(items[k].what, sx + 50 * u, y + 14 * u, small);
  }
}

void FrameComposer::AddInset(const Pen& pen, std::size_t f) const {
  const float u = pen.u;
  const int small = pen.small;
  const double t = r_.frames[f].t;
  // Disagreement inset: log scale, axes with units, the current time marked.
  const Box b = InsetBox(inset_corner_);
  pen.Panel(b.x0, b.y0, b.x1, b.y1);
  const float px0 = b.x0 + 46 * u, px1 = b.x1 - 10 * u, py0 = b.y0 + 24 * u, py1 = b.y1 - 26 * u;
  pen.Text("mean |d| [m] (log scale) against t [s]", b.x0 + 8 * u, b.y0 + 16 * u, small);
  double lo = 1e300, hi = 0;
  for (const double d : mean_delta_) {
    if (d > 0) lo = std::min(lo, d), hi = std::max(hi, d);
  }
  if (hi > 0) {
    const double dec_lo = std::floor(std::log10(lo)), dec_hi = std::ceil(std::log10(hi));
    const double top_dec = std::max(dec_hi, dec_lo + 1);
    const double bottom_dec = std::max(dec_lo, top_dec - 6);  // at most 6 decades shown
    const double t_max = std::max(r_.frames.back().t, 1e-9);
    auto X = [&](double tt) { return px0 + static_cast<float>(tt / t_max) * (px1 - px0); };
    auto Y = [&](double d) {
      const double v = std::clamp(std::log10(std::max(d, 1e-300)), bottom_dec, top_dec);
      return py1 - static_cast<float>((v - bottom_dec) / (top_dec - bottom_dec)) * (py1 - py0);
    };
    const int step = top_dec - bottom_dec > 3 ? 2 : 1;
    for (double dec = bottom_dec; dec <= top_dec; dec += step) {
      const float y = Y(std::pow(10.0, dec));
      pen.Line(px0, y, px1, y, {0.85f, 0.85f, 0.88f});
      pen.Text(fmt::format("1e{}", static_cast<int>(dec)), px0 - 4 * u, y + 4 * u, small - 1, kGrey,
               Anchor::kRight);
    }
    const double t_step = NiceBelow(t_max / 3);
    for (double tt = 0; tt <= t_max * 1.0001; tt += t_step) {
      pen.Line(X(tt), py1, X(tt), py1 + 4 * u, kGrey);
      pen.Text(fmt::format("{:g}", tt), X(tt), py1 + 16 * u, small - 1, kGrey, Anchor::kCentre);
    }
    pen.Line(px0, py0, px0, py1, kGrey);
    pen.Line(px0, py1, px1, py1, kGrey);
    for (std::size_t g = 1; g <= f; ++g) {
      pen.Line(X(r_.frames[g - 1].t), Y(mean_delta_[g - 1]), X(r_.frames[g].t), Y(mean_delta_[g]),
               kUplink, 2);
    }
    pen.Line(X(t), py0, X(t), py1, kInk);
  }
}

void FrameComposer::AddLossStrip(const Pen& pen, std::size_t f) const {
  const float u = pen.u;
  const int small = pen.small;
  const double t = r_.frames[f].t;
  // Network strip, bottom: per period the share of robots whose UL, backhaul or DL failed, over
  // the whole run, the current period marked; beside it the period's slots (AddSlotBar).
  const Strip g = StripBox();
  const float sy0 = g.y0, sy1 = g.y1, by0 = g.by0, by1 = g.by1;
  const float bx0 = g.x0 + 10 * u, bx1 = g.x1 - g.slots_w - 20 * u;
  pen.Panel(g.x0, g.y0, g.x1, g.y1);
  if (!r_.period_losses.empty()) {
    double worst = 0;
    for (const auto& p : r_.period_losses) {
      worst = std::max(worst, static_cast<double>(p.uplink + p.late + p.downlink) / r_.robots);
    }
    const double scale = std::max(worst, 0.05);
    const std::string heading =
        fmt::format("loops failed per period, share of robots (top {:.0f}%): UL", 100 * scale);
    pen.Text(heading, bx0, sy0 + 15 * u, small);
    float lx = bx0 + text_width_(heading, small);
    const std::pair<Rgb, const char*> keys[] = {
        {kUplink, ""},
        {kLate, r_.link == sim::RecordedLink::kSlots ? " late (backhaul)" : " late (loop)"},
        {kDownlink, " DL"}};
    for (const auto& [c, name] : keys) {
      if (*name)
        pen.Text(name, lx + 4 * u, sy0 + 15 * u, small), lx += text_width_(name, small) + 4 * u;
      pen.s.rects.push_back({lx + 4 * u, sy0 + 6 * u, lx + 16 * u, sy0 + 16 * u, c});
      lx += 16 * u;
    }
    const std::size_t n = r_.period_losses.size();
    const float bar = (bx1 - bx0) / static_cast<float>(n);
    for (std::size_t k = 0; k < n; ++k) {
      const sim::PeriodLosses& v = r_.period_losses[k];
      float y = by1;
      const std::pair<int, Rgb> parts[] = {
          {v.uplink, kUplink}, {v.late, kLate}, {v.downlink, kDownlink}};
      for (const auto& [count, c] : parts) {
        if (count == 0) continue;
        const float hgt = static_cast<float>(count / (r_.robots * scale)) * (by1 - by0);
        pen.s.rects.push_back({bx0 + bar * k, y - hgt, bx0 + bar * (k + 1), y, c});
        y -= hgt;
      }
    }
    pen.Line(bx0, by1, bx1, by1, kGrey);
    const double t_max = std::max(r_.frames.back().t, 1e-9);
    const float cx = bx0 + static_cast<float>(t / t_max) * (bx1 - bx0);
    pen.Line(cx, by0 - 2 * u, cx, by1 + 2 * u, kInk, 1.5f);
    pen.Text("0", bx0, sy1 - 4 * u, small - 1, kGrey);
    pen.Text(Seconds(t_max), bx1, sy1 - 4 * u, small - 1, kGrey, Anchor::kRight);
  } else {
    pen.Text("no per-period losses in this recording (format 1)", bx0, sy0 + 15 * u, small, kGrey);
  }
}

void FrameComposer::AddSlotBar(const Pen& pen) const {
  const float u = pen.u;
  const int small = pen.small;
  const Strip g = StripBox();
  const float sy0 = g.y0, sy1 = g.y1, sx1 = g.x1, slots_w = g.slots_w, by0 = g.by0, by1 = g.by1;
  const bool slots = r_.link == sim::RecordedLink::kSlots;
  // The period's slots: U and D; the followed robot's planned slots drawn dark.
  const float gx0 = sx1 - slots_w - 6 * u, gx1 = sx1 - 10 * u;
  if (!slots) {  // per-packet delays: no slot plan to show
    pen.Text(fmt::format("{} link: delays drawn per packet, no slot plan", sim::ToString(r_.link)),
             gx0, sy0 + 15 * u, small);
    pen.Text(fmt::format("period {:g} ms", core::ToSeconds(r_.period_ns) * 1e3), gx1, sy1 - 4 * u,
             small - 1, kGrey, Anchor::kRight);
  } else {
    const bool has_plan = o_.follow >= 0 && o_.follow < static_cast<int>(r_.ul_slots.size());
    pen.Text(has_plan ? fmt::format("slots of a period, robot {}'s UL/DL dark", o_.follow)
                      : std::string("slots of a period: U uplink, D downlink"),
             gx0, sy0 + 15 * u, small);
    const float slot_w = (gx1 - gx0) / static_cast<float>(r_.pattern.size());
    auto mine = [&](const std::vector<std::vector<int>>& plan, int j) {
      return has_plan && std::count(plan[o_.follow].begin(), plan[o_.follow].end(), j) > 0;
    };
    for (std::size_t j = 0; j < r_.pattern.size(); ++j) {
      const bool up = r_.pattern[j] == 'U';
      Rgb c = up ? kUplink : kDownlink;
      const bool used = mine(up ? r_.ul_slots : r_.dl_slots, static_cast<int>(j));
      if (has_plan && !used) c = {0.5f + 0.5f * c.r, 0.5f + 0.5f * c.g, 0.5f + 0.5f * c.b};
      if (used) c = {0.6f * c.r, 0.6f * c.g, 0.6f * c.b};
      const float x0 = gx0 + slot_w * j + 1, x1 = gx0 + slot_w * (j + 1) - 1;
      pen.s.rects.push_back({x0, by0, x1, by1, c});
      if (slot_w > 9 * u) {
        pen.Text(up ? "U" : "D", (x0 + x1) / 2, by1 - 6 * u, small - 1, kPaper, Anchor::kCentre);
      }
    }
    pen.Text(fmt::format("{:g} ms", core::ToSeconds(r_.period_ns) * 1e3), gx1, sy1 - 4 * u,
             small - 1, kGrey, Anchor::kRight);
  }
}

void FrameComposer::AddScaleBar(const Pen& pen) const {
  const float u = pen.u;
  const int body = pen.body;
  const float sy0 = StripBox().y0;
  // Scale bar on the floor, in front of the view's target; `view` is the half-height the camera
  // shows there [m].
  const double view = render::MetresPerPixel(pen.s.camera, h_) * h_ / 2;
  const double len = NiceBelow(view / 2.5);
  const double bxw = pen.s.camera.target_x - len / 2, byw = pen.s.camera.target_y - 0.75 * view;
  const Eigen::Matrix4f vp = render::ViewProjection(pen.s.camera, w_, h_);
  float ax, ay, bxp, byp;
  if (render::ProjectToPixel(vp, w_, h_, bxw, byw, 0, ax, ay) &&
      render::ProjectToPixel(vp, w_, h_, bxw + len, byw, 0, bxp, byp) && ay < sy0 && byp < sy0) {
    pen.Line(ax, ay, bxp, byp, kInk, 3);
    pen.Line(ax, ay - 5 * u, ax, ay + 5 * u, kInk, 2);
    pen.Line(bxp, byp - 5 * u, bxp, byp + 5 * u, kInk, 2);
    pen.Text(fmt::format("{:g} m", len), (ax + bxp) / 2, std::min(ay, byp) - 8 * u, body, kInk,
             Anchor::kCentre);
  }
}

}  // namespace qocsim::viz
