#include "components/patch_index/MapCellIndex.hpp"

#include <algorithm>
#include <cmath>

namespace slipnav {

namespace {
constexpr EventSpec kEvents[] = {
    {patch_index_event::kPendingFull, Severity::Warning, "index.pending_full", {"slot", "generation"}},
    {patch_index_event::kClassifierFailed, Severity::Warning, "index.classifier_failed", {"cell", "status"}},
    {patch_index_event::kStaleView, Severity::Debug, "index.stale_view", {"slot", "generation"}},
};
}  // namespace

EventTable MapCellIndex::event_table() const { return slipnav::event_table(kEvents); }

Status MapCellIndex::on_init(const InitContext& ctx) {
  if (!map_.initialized() || !ring_.initialized()) return Status::NotInitialized;  // add them first
  if (config_.max_views_per_cell < 1 || config_.max_views_per_cell > kMaxViewsPerCell) return Status::InvalidArgument;
  if (config_.patch_min_px < 2 || config_.patch_max_px < config_.patch_min_px || config_.patch_max_px > 256) {
    return Status::InvalidArgument;
  }
  if (config_.patch_channels != 1 && config_.patch_channels != 3) return Status::InvalidArgument;
  if (!(config_.better_view_factor >= 1.0f) || !(config_.provisional_view_factor >= 1.0f)) return Status::InvalidArgument;
  if (config_.project_cells_per_unit < 1 || config_.scan_cells_per_unit < 1) return Status::InvalidArgument;
  cells_ = map_.cell_count();
  entries_ = ctx.arena->take<Entry>(static_cast<std::size_t>(cells_));
  patch_ = ctx.arena->take<std::uint8_t>(static_cast<std::size_t>(config_.patch_max_px) * config_.patch_max_px *
                                         config_.patch_channels);
  counted_generation_ = ctx.arena->take<std::uint32_t>(ring_.slots());
  // Offsets reaching every cell of the window from any cell of it, nearest first (ties: dy, dx).
  const std::int32_t side = map_.cells_per_side();
  const std::int32_t span = 2 * side - 1;
  near_count_ = span * span;
  near_order_ = ctx.arena->take<std::int16_t>(2 * static_cast<std::size_t>(near_count_));
  if (entries_ == nullptr || patch_ == nullptr || counted_generation_ == nullptr || near_order_ == nullptr) {
    return Status::CapacityExceeded;
  }
  struct Offset {
    std::int16_t dx, dy;
  };
  auto* offsets = reinterpret_cast<Offset*>(static_cast<void*>(near_order_));
  std::int32_t k = 0;
  for (std::int32_t dy = -(side - 1); dy <= side - 1; ++dy) {
    for (std::int32_t dx = -(side - 1); dx <= side - 1; ++dx) {
      offsets[k++] = Offset{static_cast<std::int16_t>(dx), static_cast<std::int16_t>(dy)};
    }
  }
  std::sort(offsets, offsets + near_count_, [](const Offset& a, const Offset& b) {
    const std::int32_t da = a.dx * a.dx + a.dy * a.dy, db = b.dx * b.dx + b.dy * b.dy;
    if (da != db) return da < db;
    if (a.dy != b.dy) return a.dy < b.dy;
    return a.dx < b.dx;
  });
  ch_received_ = add_channel("images_received", "count");
  ch_processed_ = add_channel("images_processed", "count");
  ch_patches_ = add_channel("patches_classified", "count");
  ch_cells_ = add_channel("cells_classified", "count");
  ch_pixels_ = add_channel("pixels_classified", "px");
  return Status::Ok;
}

void MapCellIndex::on_step(const CycleContext& ctx) {
  (void)process(*ctx.budget);
  publish(ch_received_, static_cast<double>(images_received_));
  publish(ch_processed_, static_cast<double>(images_processed_));
  publish(ch_patches_, static_cast<double>(patches_classified_));
  publish(ch_cells_, static_cast<double>(cells_classified_));
  publish(ch_pixels_, static_cast<double>(pixels_classified_));
}

MapCellIndex::Entry& MapCellIndex::entry(std::int32_t cell) {
  Entry& e = entries_[cell];
  const std::uint64_t key = map_.cell_key(cell);
  if (!e.key_valid || e.key != key) {  // the slot now holds another world cell (map scrolled)
    e = Entry{};
    e.key = key;
    e.key_valid = true;
  }
  return e;
}

Status MapCellIndex::add_view(const ImageHandle& handle) {
  if (entries_ == nullptr) return Status::NotInitialized;
  if (!handle.valid() || handle.slot >= ring_.slots()) return Status::InvalidArgument;
  if (pending_.full()) {
    ++pending_drops_;
    emit(Severity::Warning, patch_index_event::kPendingFull, handle.slot, handle.generation);
    return Status::CapacityExceeded;
  }
  pending_.push(handle);
  ++images_received_;
  return Status::Ok;
}

void MapCellIndex::setup_projector(const ImageMeta& meta, std::int32_t width, std::int32_t height,
                                   Projector& p) const {
  const Pose3 cw = meta.camera_pose.inverse();  // camera <- world
  p.r_cw = cw.q.normalized().toRotationMatrix();
  p.t_cw = cw.t;
  p.cam_w = meta.camera_pose.t;
  p.cam = meta.camera;
  p.width = width;
  p.height = height;
}

bool MapCellIndex::project(const Projector& p, std::int32_t cell, float quad[8], float& area, float& range) const {
  if (!map_.has_height(cell)) return false;
  double x0, y0, x1, y1;
  map_.cell_bounds(cell, x0, y0, x1, y1);
  const double z = map_.cell(cell).mean_z;
  const double xs[4] = {x0, x1, x1, x0};
  const double ys[4] = {y0, y0, y1, y1};
  const double umax = p.width - 1, vmax = p.height - 1;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d pc;
    pc.noalias() = p.r_cw * Eigen::Vector3d(xs[k], ys[k], z);
    pc += p.t_cw;
    if (!(pc.z() > config_.near_m)) return false;
    const double u = p.cam.fx * pc.x() / pc.z() + p.cam.cx;
    const double v = p.cam.fy * pc.y() / pc.z() + p.cam.cy;
    if (!(u >= 0 && v >= 0 && u <= umax && v <= vmax)) return false;
    quad[2 * k] = static_cast<float>(u);
    quad[2 * k + 1] = static_cast<float>(v);
  }
  double a = 0;  // shoelace
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) & 3;
    a += static_cast<double>(quad[2 * k]) * quad[2 * n + 1] - static_cast<double>(quad[2 * n]) * quad[2 * k + 1];
  }
  area = static_cast<float>(std::fabs(0.5 * a));
  range = static_cast<float>((Eigen::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), z) - p.cam_w).norm());
  return true;
}

void MapCellIndex::record(std::int32_t cell, const ImageHandle& view, float area, float range) {
  Entry& e = entry(cell);
  // Forget views that are no longer in the ring (keeps the K slots for live images).
  for (std::int32_t i = 0; i < e.n_obs;) {
    if (!ring_.current(e.obs[i].view) || e.obs[i].view.slot == view.slot) {
      e.obs[i] = e.obs[e.n_obs - 1];
      --e.n_obs;
    } else {
      ++i;
    }
  }
  CellObservation o;
  o.view = view;
  o.range_m = range;
  o.footprint_px2 = area;
  if (e.n_obs < config_.max_views_per_cell) {
    e.obs[e.n_obs++] = o;
    ++observations_recorded_;
    return;
  }
  std::int32_t worst = 0;
  for (std::int32_t i = 1; i < e.n_obs; ++i) {
    if (e.obs[i].footprint_px2 < e.obs[worst].footprint_px2) worst = i;
  }
  if (area > e.obs[worst].footprint_px2) {
    e.obs[worst] = o;
    ++observations_recorded_;
  }
}

bool MapCellIndex::projection_step(WorkBudget& budget) {
  // Bounded: at most kMaxPendingViews + 1 jobs and cells_ cells per job per call.
  for (std::size_t jobs = 0; jobs <= kMaxPendingViews; ++jobs) {
    if (!job_active_) {
      ImageHandle h;
      if (!pending_.pop(h)) return true;
      ImageMeta meta;
      ImageView view;
      const Status st = ring_.pin(h, view);
      if (!ok(st)) {  // overwritten before it was indexed
        ++stale_views_;
        emit(Severity::Debug, patch_index_event::kStaleView, h.slot, h.generation);
        continue;
      }
      meta = *view.meta;
      const std::int32_t w = view.image.width, ht = view.image.height;
      ring_.unpin(h);
      setup_projector(meta, w, ht, job_);
      job_view_ = h;
      job_cursor_ = 0;
      job_active_ = true;
    }
    if (!ring_.current(job_view_)) {  // overwritten mid-job: its observations would be stale
      ++stale_views_;
      job_active_ = false;
      continue;
    }
    while (job_cursor_ < cells_) {
      if (job_cursor_ % static_cast<std::int32_t>(config_.project_cells_per_unit) == 0) {
        if (!budget.take(1)) return false;
        ++projection_units_;
      }
      const std::int32_t cell = job_cursor_++;
      ++cells_projected_;
      float quad[8], area = 0, range = 0;
      if (project(job_, cell, quad, area, range) && area >= config_.min_footprint_px2) {
        record(cell, job_view_, area, range);
      }
    }
    job_active_ = false;
  }
  return pending_.empty() && !job_active_;
}

void MapCellIndex::cut_patch(const ConstImageU8& image, const float quad[8], std::int32_t side,
                             std::int32_t channels) {
  // Bilinear sampling of the footprint quad: output (c, r) maps to the bilinear blend of the four
  // corners at s = (c + 0.5) / side, t = (r + 0.5) / side; along a row that is linear in s, so the
  // image position advances by a constant step. Pixel interpolation in 8-bit fixed point.
  const float umax = static_cast<float>(image.width - 1), vmax = static_cast<float>(image.height - 1);
  const std::int32_t xmax = image.width > 1 ? image.width - 2 : 0;
  const std::int32_t ymax = image.height > 1 ? image.height - 2 : 0;
  const std::int32_t dx = image.width > 1 ? image.channels : 0;
  const std::int64_t dy = image.height > 1 ? image.stride : 0;
  const float inv = 1.0f / static_cast<float>(side);
  const std::int32_t ic = image.channels;
  SLIPNAV_ASSERT(ic == 1 || ic == 3, ic);  // the ImageRing holds grey or BGR images only
  for (std::int32_t r = 0; r < side; ++r) {
    const float t = (static_cast<float>(r) + 0.5f) * inv;
    const float lu = quad[0] + (quad[6] - quad[0]) * t, lv = quad[1] + (quad[7] - quad[1]) * t;
    const float ru = quad[2] + (quad[4] - quad[2]) * t, rv = quad[3] + (quad[5] - quad[3]) * t;
    const float du = (ru - lu) * inv, dv = (rv - lv) * inv;
    float u = lu + 0.5f * du, v = lv + 0.5f * dv;
    std::uint8_t* out = patch_ + static_cast<std::size_t>(r) * side * channels;
    if (ic == 1 && channels == 1) {  // grey to grey: the common case, kept tight
      // The quad's corners are inside the image (project() checked), so every sample, a convex
      // blend of them, is too: only the +1 neighbour needs the integer clamp. Locals, because the
      // uint8_t stores may alias anything and would force reloads.
      const std::uint8_t* const base = image.data;
      const std::int64_t stride = image.stride;
      for (std::int32_t c = 0; c < side; ++c, u += du, v += dv) {
        std::int32_t x = static_cast<std::int32_t>(u), y = static_cast<std::int32_t>(v);
        x = x < 0 ? 0 : (x > xmax ? xmax : x);
        y = y < 0 ? 0 : (y > ymax ? ymax : y);
        const std::int32_t wx = static_cast<std::int32_t>((u - static_cast<float>(x)) * 256.0f);
        const std::int32_t wy = static_cast<std::int32_t>((v - static_cast<float>(y)) * 256.0f);
        const std::uint8_t* p0 = base + y * stride + x;
        const std::uint8_t* p1 = p0 + dy;
        const std::int32_t top = (p0[0] << 8) + (p0[dx] - p0[0]) * wx;
        const std::int32_t bot = (p1[0] << 8) + (p1[dx] - p1[0]) * wx;
        const std::int32_t val = ((top << 8) + (bot - top) * wy + 32768) >> 16;
        out[c] = static_cast<std::uint8_t>(val < 0 ? 0 : (val > 255 ? 255 : val));
      }
      continue;
    }
    for (std::int32_t c = 0; c < side; ++c, u += du, v += dv) {
      const float uc = u < 0 ? 0 : (u > umax ? umax : u);
      const float vc = v < 0 ? 0 : (v > vmax ? vmax : v);
      std::int32_t x = static_cast<std::int32_t>(uc), y = static_cast<std::int32_t>(vc);
      if (x > xmax) x = xmax;
      if (y > ymax) y = ymax;
      // Weights in [0, 256], rounded half up in integers: (floor(2 w) + 1) / 2 (a libm lroundf here
      // cost ~55 instructions a pixel, timing.cost_model).
      const std::uint32_t wx = (static_cast<std::uint32_t>((uc - static_cast<float>(x)) * 512.0f) + 1u) >> 1;
      const std::uint32_t wy = (static_cast<std::uint32_t>((vc - static_cast<float>(y)) * 512.0f) + 1u) >> 1;
      const std::uint8_t* p0 = image.row(y) + x * ic;
      const std::uint8_t* p1 = p0 + dy;
      std::uint32_t px[3] = {0, 0, 0};
      for (std::int32_t k = 0; k < ic; ++k) {
        const std::uint32_t top = p0[k] * (256u - wx) + p0[k + dx] * wx;
        const std::uint32_t bot = p1[k] * (256u - wx) + p1[k + dx] * wx;
        px[k] = (top * (256u - wy) + bot * wy + 32768u) >> 16;
      }
      if (channels == 1) {
        out[c] = static_cast<std::uint8_t>(ic == 3 ? (29u * px[0] + 150u * px[1] + 77u * px[2] + 128u) >> 8 : px[0]);
      } else {
        for (std::int32_t k = 0; k < 3; ++k) out[c * 3 + k] = static_cast<std::uint8_t>(ic == 3 ? px[k] : px[0]);
      }
    }
  }
}

void MapCellIndex::charge_reported(WorkBudget& budget, std::uint32_t taken) {
  const std::uint32_t used = classifier_.last_cost_units();
  if (used <= taken) return;
  const std::uint32_t extra = used - taken;
  const std::uint32_t fit = extra < budget.remaining() ? extra : budget.remaining();
  budget.charge(extra);                 // work done is charged, past the limit too (overdraw)
  patch_units_ += extra;
  cost_overflow_units_ += extra - fit;  // of which past the cycle's limit
}

std::uint32_t MapCellIndex::cut_units(std::int32_t side) const {
  return static_cast<std::uint32_t>(std::ceil(config_.cut_cost_units_per_pixel * static_cast<float>(side * side)));
}

MapCellIndex::Admit MapCellIndex::admit_patch(float area, float range_m, WorkBudget& budget, PatchAdmission& a) {
  std::int32_t side = static_cast<std::int32_t>(std::lround(std::sqrt(static_cast<double>(area))));
  if (side < config_.patch_min_px) side = config_.patch_min_px;
  if (side > config_.patch_max_px) side = config_.patch_max_px;
  a.least = classifier_.min_cost_units(side * side);
  a.estimate = a.least > 0 ? 0u : classifier_.estimate_cost_units(side * side, range_m);
  if (a.estimate > 0 && budget.limit() != 0) {
    // Cut smaller until the estimate fits the cycle's share (bounded: one step a pixel of side).
    const double cap = static_cast<double>(config_.estimated_patch_cycle_fraction) * budget.limit();
    while (side > config_.patch_min_px && static_cast<double>(a.estimate + cut_units(side)) > cap) {
      --side;
      a.estimate = classifier_.estimate_cost_units(side * side, range_m);
    }
  }
  a.side = side;
  if (a.estimate > 0 && budget.limit() != 0 && a.estimate + cut_units(side) > budget.limit()) return Admit::TooCostly;
  const std::uint32_t pixels = static_cast<std::uint32_t>(side * side);
  if (a.least > 0) {
    a.cost = a.least + cut_units(side);
  } else if (a.estimate > 0) {
    a.cost = a.estimate + cut_units(side);
  } else {
    a.cost = pixels + config_.patch_fixed_cost_units;
  }
  a.left = budget.remaining();
  if (!budget.take(a.cost)) {
    if (budget.used() != 0) return Admit::Wait;
    (void)budget.take(budget.remaining());  // a patch larger than a whole cycle runs alone
  }
  patch_units_ += a.cost;
  return Admit::Admitted;
}

bool MapCellIndex::readmit_at_range(WorkBudget& budget, PatchAdmission& a, float range_m) {
  if (a.estimate == 0) return true;
  const std::uint32_t again = classifier_.estimate_cost_units(a.side * a.side, range_m);
  if (again <= a.estimate) return true;
  const std::uint32_t more = again - a.estimate;
  if (!budget.take(more)) {
    // Waiting helps only when a fresh cycle holds it (else it would wait for ever): then charge.
    if (budget.limit() == 0 || a.cost + more <= budget.limit()) return false;
    budget.charge(more);
  }
  a.estimate = again;
  a.cost += more;
  patch_units_ += more;
  return true;
}

void MapCellIndex::settle_estimate(WorkBudget& budget, const PatchAdmission& a, bool ran) {
  if (a.estimate == 0) return;
  const std::uint32_t actual = ran ? classifier_.last_cost_units() + cut_units(a.side) : 0u;
  if (actual > a.cost) {
    const std::uint32_t extra = actual - a.cost;
    const std::uint32_t fit = extra < budget.remaining() ? extra : budget.remaining();
    cost_overflow_units_ += extra - fit;  // past the cycle's limit
    patch_units_ += extra;
  } else {
    patch_units_ -= a.cost - actual;
  }
  budget.settle(a.cost, actual);
}

bool MapCellIndex::take_scan(WorkBudget& budget) {
  if (scan_count_ == 0) {
    if (!budget.take(1)) return false;
    ++scan_units_;
  }
  if (++scan_count_ >= config_.scan_cells_per_unit) scan_count_ = 0;
  return true;
}

CellTerrainState MapCellIndex::classify_cell(std::int32_t cell, WorkBudget& budget) {
  Entry& e = entry(cell);
  const CellSlope& slope = map_.slope(cell);
  if (slope.known && slope.obstacle) {
    ++obstacle_skips_;
    return CellTerrainState::Obstacle;
  }
  const bool have = e.result.state == CellTerrainState::Classified;
  if (have && !e.result.provisional && e.result.classes.confidence >= config_.confidence_threshold) {
    return CellTerrainState::Classified;
  }
  // Candidates, best first (largest footprint, then closest); bounded by K.
  for (std::int32_t attempt = 0; attempt < config_.max_views_per_cell && e.n_obs > 0; ++attempt) {
    std::int32_t best = -1;
    for (std::int32_t i = 0; i < e.n_obs; ++i) {
      if (!ring_.current(e.obs[i].view)) continue;
      if (best < 0 || e.obs[i].footprint_px2 > e.obs[best].footprint_px2 ||
          (e.obs[i].footprint_px2 == e.obs[best].footprint_px2 && e.obs[i].range_m < e.obs[best].range_m)) {
        best = i;
      }
    }
    if (best < 0) break;
    const CellObservation o = e.obs[best];
    if (have) {  // low confidence: only a clearly better, different view is worth a look
      const float factor = e.result.provisional ? config_.provisional_view_factor : config_.better_view_factor;
      if (o.view == e.result.view || o.footprint_px2 < factor * e.result.footprint_px2) {
        return CellTerrainState::Classified;
      }
    }
    PatchAdmission a;
    const Admit admitted = admit_patch(o.footprint_px2, o.range_m, budget, a);
    if (admitted == Admit::Wait) return CellTerrainState::NeedsBudget;
    if (admitted == Admit::TooCostly) {
      ++costly_skips_;
      return have ? CellTerrainState::Classified : CellTerrainState::NoView;
    }
    const std::int32_t side = a.side;
    const std::uint32_t pixels = static_cast<std::uint32_t>(side * side);
    ScopedImagePin pin(ring_, o.view);
    Projector p;
    float quad[8], area = 0, range = 0;
    if (ok(pin.status())) setup_projector(*pin.view().meta, pin.view().image.width, pin.view().image.height, p);
    // Overwritten since, or its height changed (no longer fully visible): drop the observation,
    // try the next best.
    if (!ok(pin.status()) || !project(p, cell, quad, area, range)) {
      if (!ok(pin.status())) ++stale_views_;
      settle_estimate(budget, a, false);
      e.obs[best] = e.obs[e.n_obs - 1];
      --e.n_obs;
      continue;
    }
    if (!readmit_at_range(budget, a, range)) {
      settle_estimate(budget, a, false);
      return CellTerrainState::NeedsBudget;
    }
    const std::int32_t channels = config_.patch_channels;
    cut_patch(pin.view().image, quad, side, channels);
    const ConstImageU8 patch(patch_, side, side, side * channels, channels);
    ClassDistribution classes;
    if (a.least > 0) classifier_.limit_next_cost_units(a.left > a.cost ? a.left : a.cost);
    const Status st = classifier_.classify(patch, range, classes);
    if (a.least > 0) charge_reported(budget, a.least);
    settle_estimate(budget, a, true);
    ++patches_classified_;
    pixels_classified_ += pixels;
    footprint_pixels_ += static_cast<std::uint64_t>(area);
    if (counted_generation_[o.view.slot] != o.view.generation) {
      counted_generation_[o.view.slot] = o.view.generation;
      ++images_processed_;
    }
    if (!ok(st) || !classes.valid()) {
      ++classifier_failures_;
      emit(Severity::Warning, patch_index_event::kClassifierFailed, cell, static_cast<std::int64_t>(st));
      if (!have) e.result.state = CellTerrainState::ClassifierFailed;
      return CellTerrainState::ClassifierFailed;
    }
    if (have) {
      ++relooks_;
    } else {
      ++cells_classified_;
    }
    const std::uint16_t looks = e.result.looks;
    if (!have) e.fused_weight = 0;  // a failed or absent earlier result is not evidence
    store_decision(e, classes, area);
    e.result.state = CellTerrainState::Classified;
    e.result.view = o.view;
    e.result.range_m = range;
    e.result.footprint_px2 = area;
    e.result.patch_px = side;
    e.result.looks = static_cast<std::uint16_t>(looks + 1);
    e.result.provisional = classifier_.last_provisional();
    return CellTerrainState::Classified;
  }
  return have ? CellTerrainState::Classified : CellTerrainState::NoView;
}

void MapCellIndex::store_decision(Entry& e, const ClassDistribution& classes, float area) const {
  if (config_.fusion == MapCellIndexConfig::ViewFusion::Replace) {
    e.result.classes = classes;
    return;
  }
  const float w = area > 1.0f ? area : 1.0f;
  const std::int32_t n = classes.class_count < kMaxTerrainClasses ? classes.class_count : kMaxTerrainClasses;
  if (e.fused_weight <= 0.0f) {
    for (float& v : e.fused_sum) v = 0.0f;
  }
  e.fused_weight += w;
  ClassDistribution fused;
  fused.class_count = n;
  const float inv = 1.0f / e.fused_weight;
  for (std::int32_t c = 0; c < n; ++c) {
    e.fused_sum[c] += w * classes.p[c];
    fused.p[c] = e.fused_sum[c] * inv;
    if (fused.best == kNoClass || fused.p[c] > fused.p[fused.best]) fused.best = c;  // ties: lowest index
  }
  fused.confidence = fused.best == kNoClass ? 0.0f : fused.p[fused.best];
  e.result.classes = fused;
}

Status MapCellIndex::to_status(CellTerrainState s) const {
  switch (s) {
    case CellTerrainState::Classified: return Status::Ok;
    case CellTerrainState::NoView: return Status::Empty;
    case CellTerrainState::Obstacle: return Status::Unsupported;
    case CellTerrainState::OutOfMap: return Status::InvalidArgument;
    case CellTerrainState::NeedsBudget: return Status::Timeout;
    case CellTerrainState::ClassifierFailed: return Status::BadData;
    case CellTerrainState::Unknown: return Status::Empty;
  }
  return Status::Empty;
}

Status MapCellIndex::query_index(std::int32_t cell, WorkBudget& budget, CellTerrain& out) {
  out = CellTerrain{};
  if (entries_ == nullptr) return Status::NotInitialized;
  if (cell < 0 || cell >= cells_) {
    out.state = CellTerrainState::OutOfMap;
    return Status::InvalidArgument;
  }
  const CellTerrainState s = classify_cell(cell, budget);
  out = entries_[cell].result;
  if (s != CellTerrainState::Classified) out.state = s;
  return to_status(s);
}

Status MapCellIndex::query(double x_m, double y_m, WorkBudget& budget, CellTerrain& out) {
  return query_index(map_.index_of(x_m, y_m), budget, out);
}

CellTerrain MapCellIndex::cached(std::int32_t cell) const {
  if (entries_ == nullptr || cell < 0 || cell >= cells_) return CellTerrain{};
  const Entry& e = entries_[cell];
  if (!e.key_valid || e.key != map_.cell_key(cell)) return CellTerrain{};
  return e.result;
}

std::int32_t MapCellIndex::observation_count(std::int32_t cell) const {
  if (entries_ == nullptr || cell < 0 || cell >= cells_) return 0;
  const Entry& e = entries_[cell];
  if (!e.key_valid || e.key != map_.cell_key(cell)) return 0;
  return e.n_obs;
}

const CellObservation* MapCellIndex::observations(std::int32_t cell) const {
  if (observation_count(cell) == 0) return nullptr;
  return entries_[cell].obs;
}

void MapCellIndex::query_region(double x0_m, double y0_m, double x1_m, double y1_m) {
  nearest_active_ = false;
  if (!std::isfinite(x0_m) || !std::isfinite(y0_m) || !std::isfinite(x1_m) || !std::isfinite(y1_m)) {
    region_active_ = false;
    return;
  }
  const double h = map_.cell_m();
  // Cells whose centre lies in the box.
  rgx0_ = static_cast<std::int64_t>(std::ceil(std::fmin(x0_m, x1_m) / h - 0.5));
  rgx1_ = static_cast<std::int64_t>(std::floor(std::fmax(x0_m, x1_m) / h - 0.5));
  rgy0_ = static_cast<std::int64_t>(std::ceil(std::fmin(y0_m, y1_m) / h - 0.5));
  rgy1_ = static_cast<std::int64_t>(std::floor(std::fmax(y0_m, y1_m) / h - 0.5));
  rgx_ = rgx0_;
  rgy_ = rgy0_;
  region_active_ = rgx1_ >= rgx0_ && rgy1_ >= rgy0_;
}

void MapCellIndex::query_nearest(double x_m, double y_m) {
  region_active_ = false;
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || near_order_ == nullptr) {
    nearest_active_ = false;
    return;
  }
  const double h = map_.cell_m();
  near_gx_ = static_cast<std::int64_t>(std::floor(x_m / h));
  near_gy_ = static_cast<std::int64_t>(std::floor(y_m / h));
  near_cursor_ = 0;
  nearest_active_ = true;
}

bool MapCellIndex::nearest_step(WorkBudget& budget) {
  if (!nearest_active_) return true;
  const double h = map_.cell_m();
  // Bounded: each iteration advances the cursor by one offset or returns.
  while (near_cursor_ < near_count_) {
    const std::int64_t gx = near_gx_ + near_order_[2 * near_cursor_];
    const std::int64_t gy = near_gy_ + near_order_[2 * near_cursor_ + 1];
    const std::int32_t cell = map_.index_of((static_cast<double>(gx) + 0.5) * h, (static_cast<double>(gy) + 0.5) * h);
    if (!take_scan(budget)) return false;
    if (cell >= 0 && classify_cell(cell, budget) == CellTerrainState::NeedsBudget) return false;
    ++near_cursor_;
  }
  nearest_active_ = false;
  return true;
}

bool MapCellIndex::region_step(WorkBudget& budget) {
  if (!region_active_) return true;
  const double h = map_.cell_m();
  // Bounded: each iteration advances the cursor by one cell or returns.
  const std::int64_t total = (rgx1_ - rgx0_ + 1) * (rgy1_ - rgy0_ + 1);
  for (std::int64_t n = 0; n < total && region_active_; ++n) {
    const std::int32_t cell = map_.index_of((static_cast<double>(rgx_) + 0.5) * h, (static_cast<double>(rgy_) + 0.5) * h);
    if (!take_scan(budget)) return false;
    if (cell >= 0) {
      if (classify_cell(cell, budget) == CellTerrainState::NeedsBudget) return false;
    }
    if (++rgx_ > rgx1_) {
      rgx_ = rgx0_;
      if (++rgy_ > rgy1_) region_active_ = false;
    }
  }
  return !region_active_;
}

bool MapCellIndex::process(WorkBudget& budget) {
  if (entries_ == nullptr) return true;
  if (!projection_step(budget)) return false;
  if (!nearest_step(budget)) return false;
  return region_step(budget);
}

}  // namespace slipnav
