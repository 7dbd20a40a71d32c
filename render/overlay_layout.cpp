#include "render/overlay_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "render/overlay_colors.hpp"

namespace uavform::render {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3d;
using Eigen::Vector3f;
using Eigen::Vector4f;

std::string FormatTick(double v, double step) {
  char buf[32];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-9 ? 0.0 : v);
  return buf;
}

// A text to try at one place: baseline-left (align 0), centre or right end at
// (x, y), in the large or small font.
struct Candidate {
  std::string text;
  float x, y, align;
  bool large;
};

// Places the first candidate that fits; returns its index or -1.
int PlaceFirst(const OverlayStyle& style, LabelLayout& layout, const std::vector<Candidate>& cands,
               PixelRect* box = nullptr) {
  for (size_t i = 0; i < cands.size(); ++i) {
    const Candidate& c = cands[i];
    const PixelRect r = TextRect(style.Font(c.large), c.text, c.x, c.y, c.align);
    if (layout.TryPlace(r)) {
      if (box) *box = r;
      return static_cast<int>(i);
    }
  }
  return -1;
}

// Lays out one run's overlay, element by element, most important first.
class OverlayLayouter {
 public:
  OverlayLayouter(const run::RunData& run, const OverlayScene& scene, const OverlayStyle& style, int width_px,
                  int height_px)
      : run_(run), scene_(scene), style_(style), W_(width_px), H_(height_px), m_(style.margin_px),
        lh_(style.LineHeight(false)), small_(style.Font(false)), large_(style.Font(true)),
        layout_(width_px, height_px, style.Pad()) {}

  OverlayPlan Build() {
    LayOutTime();
    LayOutNote();
    LayOutTitle();
    below_ = plan_.time.shown ? plan_.time.y - style_.Font(plan_.time.large).ascender + style_.LineHeight(plan_.time.large)
                              : m_;
    LayOutW();
    LayOutSeparation();
    LayOutConverged();
    LayOutWind();
    LayOutLegend();
    plan_.taken = layout_;
    return std::move(plan_);
  }

 private:
  void Quad(const PixelRect& r, const Vector4f& c) { plan_.quads.push_back({r, c}); }

  // Time, top right: its box as wide as the run's widest time.
  void LayOutTime() {
    const std::string widest = TimeText(std::abs(run_.t_end_s) >= std::abs(run_.t_begin_s) ? run_.t_end_s : run_.t_begin_s);
    PixelRect r;
    const int k = PlaceFirst(style_, layout_,
                             {{widest, W_ - m_, m_ + large_.ascender, 1.0f, true},
                              {widest, W_ - m_, m_ + small_.ascender, 1.0f, false}},
                             &r);
    if (k >= 0) plan_.time = {true, W_ - m_, k == 0 ? m_ + large_.ascender : m_ + small_.ascender, k == 0};
  }

  // The note's parts, each in a long and a short form: the frame's velocity
  // (relative view), the heading, the stretch, the aircraft's scale.
  std::vector<std::pair<std::string, std::string>> NoteParts() const {
    char buf[160];
    std::vector<std::pair<std::string, std::string>> parts;
    const CruiseFrame& cruise = scene_.cruise;
    if (scene_.view == View::kRelative) {
      const Vector3d& v = run_.relative_velocity_mps;
      std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f] m/s", v.x(), v.y(), v.z());
      parts.emplace_back(std::string("frame moves at ") + buf, std::string("frame at ") + buf);
    }
    if (!cruise.aligned) {
      std::snprintf(buf, sizeof buf, "%.0f\xC2\xB0", cruise.heading_rad * 180 / M_PI);
      parts.emplace_back(std::string("along-track: heading ") + buf, std::string("heading ") + buf);
    }
    if (scene_.stretch != 1.0) {
      std::snprintf(buf, sizeof buf, "%s and z stretched \xC3\x97%g", cruise.name[1].c_str(), scene_.stretch);
      std::string l = buf;
      std::snprintf(buf, sizeof buf, "%s, z \xC3\x97%g", cruise.name[1].c_str(), scene_.stretch);
      parts.emplace_back(l, buf);
    }
    std::snprintf(buf, sizeof buf, "\xC3\x97%g", scene_.mesh_scale);
    parts.emplace_back(std::string("aircraft drawn ") + buf, std::string("aircraft ") + buf);
    return parts;
  }

  // Scale note, bottom right, on a backing in the background colour (axes
  // and grid lines pass there): one line, or one line per part, long or
  // short forms; the frame's velocity is dropped last.
  void LayOutNote() {
    const auto parts = NoteParts();
    auto join = [&](bool shrt, size_t from) {
      std::string s;
      for (size_t i = from; i < parts.size(); ++i) s += (s.empty() ? "" : ";  ") + (shrt ? parts[i].second : parts[i].first);
      return std::vector<std::string>{s};
    };
    auto stack = [&](bool shrt, size_t from) {
      std::vector<std::string> v;
      for (size_t i = from; i < parts.size(); ++i) v.push_back(shrt ? parts[i].second : parts[i].first);
      return v;
    };
    const size_t essential = scene_.view == View::kRelative ? 1 : 0;  // the frame's velocity can go
    const std::vector<std::vector<std::string>> forms{join(false, 0), join(true, 0), stack(false, 0), stack(true, 0),
                                                      stack(true, essential)};
    for (const auto& lines : forms) {
      if (TryNoteForm(lines)) break;
    }
  }

  // One form of the note: its lines are one block, checked against the rest
  // but not against each other.
  bool TryNoteForm(const std::vector<std::string>& lines) {
    const float pitch = 1.05f * lh_;
    // The bottom line's baseline: the margin above the edge, or less where
    // the margin is too thin for the descenders and the backing.
    const float bottom = std::min(H_ - m_, H_ - 3 - (lh_ - small_.ascender));
    std::vector<PixelRect> backs;
    for (size_t i = 0; i < lines.size(); ++i) {
      // Bottom line first, upward.
      const std::string& s = lines[lines.size() - 1 - i];
      const float y = bottom - static_cast<float>(i) * pitch;
      const PixelRect r = TextRect(small_, s, W_ - m_, y, 1.0f);
      const PixelRect back{std::max(0.0f, r.x0 - 4), std::max(0.0f, r.y0 - 2), std::min<float>(W_, r.x1 + 4),
                           std::min<float>(H_, r.y1 + 2)};
      if (!layout_.Fits(r) || !layout_.Fits(back)) return false;
      backs.push_back(back);
    }
    for (const PixelRect& b : backs) layout_.Reserve(b);
    for (size_t i = 0; i < lines.size(); ++i) {
      const float y = bottom - static_cast<float>(i) * pitch;
      plan_.labels.push_back({OverlayKind::kNote, lines[lines.size() - 1 - i], W_ - m_, y, 1.0f, false, style_.faint});
      Quad(backs[i], Vector4f(style_.background.x(), style_.background.y(), style_.background.z(), 0.85f));
    }
    return true;
  }

  // Title, top left: large, small, or the scene's name alone.
  void LayOutTitle() {
    const std::string frame = scene_.view == View::kInertial ? "inertial frame" : "relative-motion frame";
    const std::string full = run_.scene + "  \xC2\xB7  " + frame;
    const float yl = m_ + large_.ascender;
    const std::vector<Candidate> c{{full, m_, yl, 0.0f, true}, {full, m_, yl, 0.0f, false}, {run_.scene, m_, yl, 0.0f, false}};
    const int k = PlaceFirst(style_, layout_, c, &title_box_);
    if (k >= 0) plan_.labels.push_back({OverlayKind::kTitle, c[k].text, m_, yl, 0.0f, c[k].large, style_.ink});
  }

  // The next right-aligned row under the time: placed if it fits, and then
  // the rows after it go under it.
  int PlaceRow(const std::vector<std::string>& forms, OverlaySlot& slot) {
    const float y = below_ + style_.Pad() + 1 + small_.ascender;
    std::vector<Candidate> cands;
    for (const std::string& f : forms) cands.push_back({f, W_ - m_, y, 1.0f, false});
    const int k = PlaceFirst(style_, layout_, cands);
    if (k < 0) return k;
    slot = {true, W_ - m_, y, false};
    below_ = y - small_.ascender + lh_;
    return k;
  }

  // w, as wide as the run's widest.
  void LayOutW() {
    if (run_.w_t_s.empty()) return;
    std::string widest;
    int widest_px = -1;
    for (const Vector3d& w : run_.w_m2) {
      std::string s = WText(w);
      const int px = small_.Measure(s);
      if (px > widest_px) widest_px = px, widest = std::move(s);
    }
    PlaceRow({widest}, plan_.w);
  }

  // The closest pair's distance and ids, as wide as the widest it reaches.
  void LayOutSeparation() {
    if (run_.uavs.size() < 2) return;
    std::string widest;
    int widest_px = -1;
    for (size_t k = 0; k < run_.uavs.front().samples.size(); ++k) {
      std::vector<run::TrackSample> at;
      for (const auto& u : run_.uavs) at.push_back(u.samples[k]);
      std::string s = SeparationText(run_, ClosestPairOf(at));
      const int px = small_.Measure(s);
      if (px > widest_px) widest_px = px, widest = std::move(s);
    }
    PlaceRow({widest}, plan_.separation);
  }

  // The convergence line, long or short, once the run has converged.
  void LayOutConverged() {
    if (run_.w_t_s.empty() || !run_.t_converged_s) return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "converged (max w <= %g m\xC2\xB2) at t = %.2f s", run_.converged_w_m2, *run_.t_converged_s);
    const std::string full = buf;
    std::snprintf(buf, sizeof buf, "converged at t = %.2f s", *run_.t_converged_s);
    const std::string shrt = buf;
    const int k = PlaceRow({full, shrt}, plan_.converged);
    if (k >= 0) plan_.converged_text = k == 0 ? full : shrt;
  }

  // The wind's box, bottom left (an arrow, then "wind 5.0 m/s"), when the
  // run flew in any.
  void LayOutWind() {
    bool any = false;
    double fastest = 0;
    for (const auto& u : run_.uavs) {
      for (const auto& s : u.samples) any = any || !s.wind_mps.isZero(0.0), fastest = std::max(fastest, s.wind_mps.norm());
    }
    if (!run_.has_wind || !any) return;
    const float y = H_ - m_ - (lh_ - small_.ascender);
    const float arrow = 2.2f * lh_;
    const PixelRect text = TextRect(small_, WindText(fastest), m_ + arrow, y, 0.0f);
    const PixelRect box{m_, std::min(text.y0, y - 1.6f * lh_), text.x1, text.y1};
    if (!layout_.TryPlace(box)) return;
    plan_.wind = {true, m_ + arrow, y, false};
    plan_.wind_arrow_center_px = {m_ + 0.5f * arrow, 0.5f * (text.y0 + text.y1)};
  }

  // The legend's rows: swatch, id, role/slot, the leader first, then the
  // followers in file order.
  std::vector<std::string> LegendTexts() const {
    std::vector<std::string> texts;
    for (size_t i : LegendOrder()) {
      const auto& u = run_.uavs[i];
      texts.push_back(u.id + "  " + (u.leader ? std::string("leader") : "slot " + std::to_string(u.slot)));
    }
    return texts;
  }
  std::vector<size_t> LegendOrder() const {
    std::vector<size_t> order{static_cast<size_t>(run_.leader_index())};
    for (size_t i = 0; i < run_.uavs.size(); ++i) {
      if (i != order.front()) order.push_back(i);
    }
    return order;
  }

  // Legend, top left under the title. The rows are one block at a fixed
  // pitch; a row that would touch something else moves down; the rows that
  // do not fit are summed up in "... N UAVs in all".
  void LayOutLegend() {
    const size_t all = run_.uavs.size();
    for (size_t rows = std::min<size_t>(all, 24);; --rows) {
      if (TryLegend(rows) || rows == 0) break;
    }
  }

  // The legend with its first `rows` rows (and the summary row when that is
  // not all of them); false, with nothing placed, when it does not fit.
  bool TryLegend(size_t rows) {
    const std::vector<size_t> order = LegendOrder();
    const std::vector<std::string> texts = LegendTexts();
    const size_t all = order.size();
    const bool more = rows < all;
    const float box = 0.8f * lh_, pitch = 1.05f * lh_;
    std::vector<OverlayLabel> placed;
    std::vector<PixelRect> boxes, swatches;
    std::vector<size_t> swatch_uav;
    float y = std::max(title_box_.y1, m_ + style_.LineHeight(true)) + 10;
    for (size_t r = 0; r < rows + (more ? 1 : 0); ++r) {
      const bool summary = r == rows;
      const std::string text = summary ? "... " + std::to_string(all) + " UAVs in all" : texts[r];
      const float tx = summary ? m_ : m_ + box + 8;
      // Rows are checked against what the legend must clear, not against
      // each other (the pitch keeps them apart).
      for (;; y += 0.5f * lh_) {
        const PixelRect sw{m_, y + 0.15f * lh_, m_ + box, y + 0.15f * lh_ + box};
        const PixelRect tr = TextRect(small_, text, tx, y + small_.ascender, 0.0f);
        if (tr.y1 > H_) return false;
        if (layout_.Fits(tr) && (summary || layout_.Fits(sw))) {
          boxes.push_back(tr);
          if (!summary) {
            boxes.push_back(sw);
            swatches.push_back(sw);
            swatch_uav.push_back(order[r]);
          }
          placed.push_back({OverlayKind::kLegend, text, tx, y + small_.ascender, 0.0f, false, summary ? style_.faint : style_.ink});
          break;
        }
      }
      y += pitch;
    }
    for (const PixelRect& b : boxes) layout_.Reserve(b);
    for (size_t i = 0; i < swatches.size(); ++i) {
      const Vector3f& c = scene_.uav_colors[swatch_uav[i]];
      Quad(swatches[i], Vector4f(c.x(), c.y(), c.z(), 1.0f));
      plan_.legend_swatches.push_back(swatches[i]);
    }
    plan_.labels.insert(plan_.labels.end(), placed.begin(), placed.end());
    return true;
  }

  const run::RunData& run_;
  const OverlayScene& scene_;
  const OverlayStyle& style_;
  const int W_, H_;
  const float m_, lh_;
  const GlyphAtlas& small_;
  const GlyphAtlas& large_;
  LabelLayout layout_;
  OverlayPlan plan_;
  PixelRect title_box_{m_, m_, m_, m_};
  float below_ = 0;  // the bottom of the right-aligned rows under the time
};

// One tick of an axis: its value (track metres), where it is on the image,
// its label.
struct AxisTick {
  double v_m;
  Vector2f px;
  std::string label;
};

// An axis as the camera shows it: its ends and direction on the image, the
// side its labels go (n, outward), its ticks and how far their labels reach
// along n.
struct AxisOnScreen {
  bool ok = false;
  Vector2f s0, s1, d, n;
  std::vector<AxisTick> ticks;
  float tick_support = 0;
};

// Half the extent of a w x h box along the unit direction n.
float Support(float w, float h, const Vector2f& n) { return 0.5f * (w * std::abs(n.x()) + h * std::abs(n.y())); }

// Pixel position of a point in front of the camera, on the image or not.
bool InFront(const Camera& cam, const Vector3f& p, int W, int H, Vector2f& px) {
  const Vector4f c = cam.view_proj * Vector4f(p.x(), p.y(), p.z(), 1.0f);
  if (c.w() <= 0) return false;
  px = {(c.x() / c.w() * 0.5f + 0.5f) * W, (0.5f - c.y() / c.w() * 0.5f) * H};
  return true;
}

AxisOnScreen ProjectAxis(const AxesBox& box, int a, const Camera& cam, const OverlayStyle& style, int W, int H) {
  AxisOnScreen ax;
  const float lh = style.LineHeight(false);
  // The labels go on the side away from the box's middle under the point
  // looked at (the box's centre but for the chase camera): halfway up from
  // the floor, so that a floor seen edge-on (the side camera) has an inside too.
  const float top_z = box.display.DisplayFromTrack(box.hi_track_m).z();
  const Vector3f middle(cam.target.x(), cam.target.y(), 0.5f * (box.floor_z + top_z));
  Vector2f ref;
  if (!InFront(cam, middle, W, H, ref)) return ax;
  // An end behind the camera (the chase camera inside the box): the axis is
  // clipped to the part in front of it.
  Vector3f e0 = box.AxisEnd(a, 0), e1 = box.AxisEnd(a, 1);
  const float w0 = (cam.view_proj.row(3) * Vector4f(e0.x(), e0.y(), e0.z(), 1.0f))(0);
  const float w1 = (cam.view_proj.row(3) * Vector4f(e1.x(), e1.y(), e1.z(), 1.0f))(0);
  const float w_min = 0.05f * std::max(w0, w1);
  if (w_min <= 0) return ax;
  if (w0 < w_min) e0 = e0 + (w_min - w0) / (w1 - w0) * (e1 - e0);
  if (w1 < w_min) e1 = e1 + (w_min - w1) / (w0 - w1) * (e0 - e1);
  if (!InFront(cam, e0, W, H, ax.s0) || !InFront(cam, e1, W, H, ax.s1)) return ax;
  if ((ax.s1 - ax.s0).norm() < 2 * lh) return ax;  // seen end-on
  ax.ok = true;
  ax.d = (ax.s1 - ax.s0).normalized();
  ax.n = Vector2f(-ax.d.y(), ax.d.x());
  // Floor axes: outward, away from the floor's centre. The vertical axis
  // stands at the box's left corner (back left, or left from the side),
  // often right above the floor's centre: its labels go left.
  if (a == 2 ? ax.n.x() > 0 : ax.n.dot(0.5f * (ax.s0 + ax.s1) - ref) < 0) ax.n = -ax.n;
  const double signs[3] = {box.cruise.sign[0], box.cruise.sign[1], 1.0};
  const double st = box.grid_step_m[a];
  const GlyphAtlas& font = style.Font(false);
  for (double v = std::ceil(box.lo_track_m[a] / st) * st; v <= box.hi_track_m[a] + 1e-9; v += st) {
    Vector2f px;
    if (!InFront(cam, box.OnAxis(a, v), W, H, px) || px.x() < 0 || px.y() < 0 || px.x() > W || px.y() > H) continue;
    std::string label = FormatTick(signs[a] * v, st);
    ax.tick_support = std::max(ax.tick_support, Support(static_cast<float>(font.Measure(label)), lh, ax.n));
    ax.ticks.push_back({v, px, std::move(label)});
  }
  return ax;
}

// A text centred at c: its label (not yet placed).
OverlayLabel CentredLabel(const OverlayStyle& style, OverlayKind kind, int axis, const std::string& text, const Vector2f& c) {
  const GlyphAtlas& font = style.Font(false);
  const float w = static_cast<float>(font.Measure(text)), lh = style.LineHeight(false);
  const float x = c.x() - 0.5f * w, y = c.y() - 0.5f * lh + font.ascender;
  return {kind, text, x, y, 0.0f, false, kind == OverlayKind::kTick ? style.faint : style.ink, axis};
}

PixelRect BoxOf(const OverlayStyle& style, const OverlayLabel& l) { return TextRect(style.Font(l.large), l.text, l.x, l.y, l.align); }

// Where axis a's name may go with its labels on side n, in order: beyond the
// end (first for the vertical axis), then in the gaps between ticks nearest
// the middle.
std::vector<Vector2f> AxisNamePlaces(const AxesBox& box, int a, const AxisOnScreen& ax, const Vector2f& n,
                                     const std::string& name, const Camera& cam, const OverlayStyle& style, int W, int H) {
  const float lh = style.LineHeight(false), gap = 0.35f * lh;
  const float w = static_cast<float>(style.Font(false).Measure(name));
  // Beyond the tick labels (each spans gap .. gap + 2 tick_support from its tick), two gaps clear.
  const float out_n = 2 * ax.tick_support + 3 * gap + Support(w, lh, n);
  std::vector<Vector2f> cands;
  const Vector2f beyond = ax.s1 + (gap + Support(w, lh, ax.d)) * ax.d;
  if (a == 2) cands.push_back(beyond);
  const double st = box.grid_step_m[a], lo = box.lo_track_m[a], hi = box.hi_track_m[a], mid = 0.5 * (lo + hi);
  std::vector<double> gaps;
  for (double v = (std::floor(lo / st) + 0.5) * st; v <= hi; v += st) {
    if (v >= lo) gaps.push_back(v);
  }
  if (gaps.empty()) gaps.push_back(mid);
  std::stable_sort(gaps.begin(), gaps.end(), [&](double x, double y) { return std::abs(x - mid) < std::abs(y - mid); });
  for (double v : gaps) {
    Vector2f px;
    if (ProjectToPixels(cam.view_proj, box.OnAxis(a, v), W, H, px)) cands.push_back(px + out_n * n);
  }
  if (a != 2) cands.push_back(beyond);
  return cands;
}

// A corner an axis shares with another drawn axis, and how far (pixels)
// the axis' ticks keep from it.
struct SharedCorner {
  Vector2f px;
  float clear_px;
};

// Every m-th tick of an axis whose grid steps are step_m apart, starting
// from the grid lines whose number (value / step_m) is phase modulo m, but
// those near a shared corner.
std::vector<const AxisTick*> TicksEvery(const AxisOnScreen& ax, double step_m, long m, long phase,
                                        const std::vector<SharedCorner>& corners) {
  std::vector<const AxisTick*> out;
  for (const AxisTick& t : ax.ticks) {
    const long k = std::lround(t.v_m / step_m);
    if (((k % m) + m) % m != phase) continue;
    bool near_corner = false;
    for (const SharedCorner& c : corners) near_corner = near_corner || (t.px - c.px).norm() < c.clear_px;
    if (!near_corner) out.push_back(&t);
  }
  return out;
}

// Tries one way of labelling an axis: its name at *name_at (none if null),
// then the ticks on side n. Succeeds, recording the boxes in l and the
// labels in out, if the name fits and the longest unbroken run of ticks
// that fit (the first such run when two are as long) is at least min_ticks
// long; only that run is drawn, so the ticks never have a hole.
bool TryAxisLabels(const OverlayStyle& style, LabelLayout& l, int a, const std::string& name, const Vector2f* name_at,
                   const std::vector<const AxisTick*>& ticks, const Vector2f& n, size_t min_ticks,
                   std::vector<OverlayLabel>& out) {
  LabelLayout trial = l;
  std::vector<OverlayLabel> placed;
  if (name_at) {
    OverlayLabel label = CentredLabel(style, OverlayKind::kAxisName, a, name, *name_at);
    if (!trial.TryPlace(BoxOf(style, label))) return false;
    placed.push_back(std::move(label));
  }
  const float lh = style.LineHeight(false), gap = 0.35f * lh;
  std::vector<OverlayLabel> labels;
  for (const AxisTick* t : ticks) {
    const float w = static_cast<float>(style.Font(false).Measure(t->label));
    labels.push_back(CentredLabel(style, OverlayKind::kTick, a, t->label, t->px + (gap + Support(w, lh, n)) * n));
  }
  // Which ticks fit, each against the name, the rest of the overlay and the
  // ticks before it that fit; then the longest run of them.
  LabelLayout probe = trial;
  size_t best_first = 0, best_count = 0;
  for (size_t i = 0, run = 0; i < labels.size(); ++i) {
    run = probe.TryPlace(BoxOf(style, labels[i])) ? run + 1 : 0;
    if (run > best_count) best_count = run, best_first = i + 1 - run;
  }
  if (best_count < min_ticks) return false;
  for (size_t i = best_first; i < best_first + best_count; ++i) {
    if (!trial.TryPlace(BoxOf(style, labels[i]))) return false;  // fits: it did with more placed
    placed.push_back(labels[i]);
  }
  l = std::move(trial);
  out.insert(out.end(), placed.begin(), placed.end());
  return true;
}

// Labels axis a: on the outward side if it can, else (the vertical axis
// only: a floor axis' inner side is the floor under the flight) inward;
// with the name and ticks at the finest regular step that fits, coarser
// steps (x2, x5, x10, ...) when they crowd; then ticks without the name;
// then the name alone. The name goes in a gap beyond the ticks on the
// outward side only, or past the axis' end: never out over the floor,
// where it would sit by another axis.
// Distance (pixels) from p to the segment of axis ax.
float DistanceToAxis(const AxisOnScreen& ax, const Vector2f& p) {
  const Vector2f d = ax.s1 - ax.s0;
  const float u = std::clamp((p - ax.s0).dot(d) / std::max(d.squaredNorm(), 1e-6f), 0.0f, 1.0f);
  return (ax.s0 + u * d - p).norm();
}

void LabelAxis(const AxesBox& box, int a, const AxisOnScreen* axes, const std::vector<SharedCorner>& corners,
               const Camera& cam, const OverlayStyle& style, int W, int H, LabelLayout& l, std::vector<OverlayLabel>& out) {
  const AxisOnScreen& ax = axes[a];
  const std::string name = a == 2 ? "z (m)" : box.cruise.name[a] + " (m)";
  const double st = box.grid_step_m[a];
  std::vector<Vector2f> sides{ax.n};
  if (a == 2) sides.push_back(-ax.n);
  const long multiples[] = {1, 2, 5, 10, 20, 50, 100};
  // The name's places with the ticks on side n (inward: only past the
  // end), each nearer its own axis than any other drawn one: the
  // cross-track axis' end is the vertical axis' foot, a gap of a short axis
  // may lie by another.
  auto name_places = [&](const Vector2f& n) {
    std::vector<Vector2f> p = AxisNamePlaces(box, a, ax, n, name, cam, style, W, H);
    if (n != ax.n) p = {a == 2 ? p.front() : p.back()};
    std::vector<Vector2f> own;
    for (const Vector2f& c : p) {
      bool nearest = true;
      for (int o = 0; o < 3; ++o) nearest = nearest && (o == a || !axes[o].ok || DistanceToAxis(ax, c) < DistanceToAxis(axes[o], c));
      if (nearest) own.push_back(c);
    }
    return own;
  };
  for (bool with_name : {true, false}) {
    for (const Vector2f& n : sides) {
      const std::vector<Vector2f> places = name_places(n);
      const size_t min_ticks = std::min<size_t>(TicksEvery(ax, st, 1, 0, corners).size(), 2);
      for (long m : multiples) {
        // Every m-th grid line from each of the m first ones: 490, 510 when
        // 500 alone is a multiple of 20.
        bool any = false;
        for (long phase = 0; phase < m; ++phase) {
          const std::vector<const AxisTick*> ticks = TicksEvery(ax, st, m, phase, corners);
          if (ticks.size() < min_ticks) continue;
          any = true;
          if (!with_name) {
            if (TryAxisLabels(style, l, a, name, nullptr, ticks, n, min_ticks, out)) return;
            continue;
          }
          for (const Vector2f& at : places) {
            if (TryAxisLabels(style, l, a, name, &at, ticks, n, min_ticks, out)) return;
          }
        }
        if (!any) break;  // coarser steps have fewer still
      }
    }
  }
  for (const Vector2f& n : sides) {
    for (const Vector2f& at : name_places(n)) {
      if (TryAxisLabels(style, l, a, name, &at, {}, n, 0, out)) return;
    }
  }
}

}  // namespace

OverlayPlan LayOutOverlay(const run::RunData& run, const OverlayScene& scene, const OverlayStyle& style, int width_px,
                          int height_px) {
  return OverlayLayouter(run, scene, style, width_px, height_px).Build();
}

Vector3f AxesBox::FloorPoint(double s_m, double n_m) const {
  Vector3f p = display.DisplayFromTrack({s_m, n_m, 0});
  p.z() = floor_z;
  return p;
}

Vector3f AxesBox::OnAxis(int a, double v_m) const {
  if (a == 0) return FloorPoint(v_m, lo_track_m.y());
  if (a == 1) return FloorPoint(lo_track_m.x(), v_m);
  return display.DisplayFromTrack({lo_track_m.x(), hi_track_m.y(), v_m});
}

Vector3f AxesBox::AxisEnd(int a, int end) const {
  if (end == 0) return a == 2 ? FloorPoint(lo_track_m.x(), hi_track_m.y()) : FloorPoint(lo_track_m.x(), lo_track_m.y());
  if (a == 0) return FloorPoint(hi_track_m.x(), lo_track_m.y());
  if (a == 1) return FloorPoint(lo_track_m.x(), hi_track_m.y());
  return display.DisplayFromTrack({lo_track_m.x(), hi_track_m.y(), hi_track_m.z()});
}

void LayOutAxes(const AxesBox& box, const Camera& camera, const OverlayStyle& style, int width_px, int height_px,
                LabelLayout& layout, std::vector<OverlayLabel>& out) {
  AxisOnScreen axes[3];
  for (int a = 0; a < 3; ++a) axes[a] = ProjectAxis(box, a, camera, style, width_px, height_px);
  // The corners two drawn axes share: along-track and cross-track at
  // (lo, lo), kept 1.5 line heights from; cross-track and vertical at the
  // vertical's foot, kept 1.5 line heights and the widest tick label from,
  // where the cross-track labels run into the vertical's column.
  const float lh = style.LineHeight(false);
  float widest[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    for (const AxisTick& t : axes[a].ticks) widest[a] = std::max(widest[a], static_cast<float>(style.Font(false).Measure(t.label)));
  }
  auto corners_of = [&](int a) {
    std::vector<SharedCorner> c;
    if (a == 0 && axes[1].ok) c.push_back({axes[1].s0, 1.5f * lh});
    // Where the cross-track axis is short on the image the vertical axis'
    // foot is near the along-track axis' start too.
    if (a == 0 && axes[2].ok) c.push_back({axes[2].s0, 1.5f * lh + widest[0]});
    if (a == 1 && axes[0].ok) c.push_back({axes[0].s0, 1.5f * lh});
    if (a == 1 && axes[2].ok) c.push_back({axes[2].s0, 1.5f * lh + widest[1]});
    if (a == 2 && axes[1].ok) c.push_back({axes[1].s1, 1.5f * lh + widest[2]});
    return c;
  };
  for (int a = 0; a < 3; ++a) {
    if (axes[a].ok) LabelAxis(box, a, axes, corners_of(a), camera, style, width_px, height_px, layout, out);
  }
}

std::vector<OverlayLabel> LayOutConflictLabels(const std::vector<ConflictOnScreen>& conflicts, const OverlayStyle& style,
                                               LabelLayout layout) {
  std::vector<OverlayLabel> out;
  const Vector4f red = style.conflict;
  const float ascender = static_cast<float>(style.Font(false).ascender);
  for (const ConflictOnScreen& c : conflicts) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f m", c.distance_m);  // as the closest-pair readout rounds
    const float gap = style.Pad() + 4;
    const Vector2f& px = c.middle_px;
    const std::vector<Candidate> cands{{buf, px.x() + gap, px.y() - gap, 0.0f, false},
                                       {buf, px.x() - gap, px.y() - gap, 1.0f, false},
                                       {buf, px.x() + gap, px.y() + gap + ascender, 0.0f, false},
                                       {buf, px.x() - gap, px.y() + gap + ascender, 1.0f, false}};
    const int k = PlaceFirst(style, layout, cands);
    if (k >= 0) out.push_back({OverlayKind::kConflict, buf, cands[k].x, cands[k].y, cands[k].align, false, red});
  }
  return out;
}

std::string TimeText(double t_s) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "t = %6.2f s", t_s);
  return buf;
}

std::string WText(const Vector3d& w_m2) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "w = [%.2f, %.2f, %.2f] m\xC2\xB2", w_m2.x(), w_m2.y(), w_m2.z());
  return buf;
}

std::string SeparationText(const run::RunData& run, const ClosestPair& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "closest pair %.2f m", p.distance_m);
  if (p.a < 0) return buf;
  return buf + (" (" + run.uavs[p.a].id + ", " + run.uavs[p.b].id + ")");
}

std::string WindText(double speed_mps) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "wind %.1f m/s", speed_mps);
  return buf;
}

ClosestPair ClosestPairOf(const std::vector<run::TrackSample>& now) {
  ClosestPair best{-1, -1, std::numeric_limits<double>::infinity()};
  for (size_t i = 0; i < now.size(); ++i) {
    for (size_t j = i + 1; j < now.size(); ++j) {
      const double d = (now[i].position_m - now[j].position_m).norm();
      if (d < best.distance_m) best = {static_cast<int>(i), static_cast<int>(j), d};
    }
  }
  return best;
}

double ClosestPairDistance(const std::vector<run::TrackSample>& now) { return ClosestPairOf(now).distance_m; }

}  // namespace uavform::render
