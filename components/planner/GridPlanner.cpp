#include "components/planner/GridPlanner.hpp"

#include <cmath>
#include <limits>

namespace slipnav {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;

double octile(std::int32_t x0, std::int32_t y0, std::int32_t x1, std::int32_t y1) {
  const double dx = std::abs(x1 - x0);
  const double dy = std::abs(y1 - y0);
  return (dx > dy ? dx - dy : dy - dx) + kSqrt2 * (dx < dy ? dx : dy);
}

// Lethal, negative or NaN cell cost.
bool blocked(const PlanQuery& q, std::int32_t idx) {
  return !(q.cell_cost[idx] < q.lethal_cost) || !(q.cell_cost[idx] >= 0.0f);
}

// Heuristic: octile distance to the goal; 0 with exit costs (Dijkstra).
double heuristic(const PlanQuery& q, std::int32_t x, std::int32_t y) {
  return q.exit_cost != nullptr ? 0.0 : octile(x, y, q.goal.x, q.goal.y);
}
}  // namespace

Status GridPlanner::init(InitArena& arena, std::int32_t max_cells) {
  if (max_cells_ != 0) return Status::AlreadyInitialized;
  if (max_cells <= 0) return Status::InvalidArgument;
  const auto n = static_cast<std::size_t>(max_cells);
  g_ = arena.take<double>(n);
  f_ = arena.take<double>(n);
  parent_ = arena.take<std::int32_t>(n);
  heap_ = arena.take<std::int32_t>(n);
  heap_pos_ = arena.take<std::int32_t>(n);
  closed_ = arena.take<std::uint8_t>(n);
  path_ = arena.take<GridCell>(n);
  path_g_ = arena.take<double>(n);
  if (g_ == nullptr || f_ == nullptr || parent_ == nullptr || heap_ == nullptr || heap_pos_ == nullptr ||
      closed_ == nullptr || path_ == nullptr || path_g_ == nullptr) {
    return Status::CapacityExceeded;
  }
  max_cells_ = max_cells;
  return Status::Ok;
}

bool GridPlanner::heap_less(std::int32_t a, std::int32_t b) const {
  if (f_[a] != f_[b]) return f_[a] < f_[b];
  if (g_[a] != g_[b]) return g_[a] > g_[b];
  return a < b;
}

void GridPlanner::heap_swap(std::int32_t i, std::int32_t j) {
  const std::int32_t a = heap_[i];
  heap_[i] = heap_[j];
  heap_[j] = a;
  heap_pos_[heap_[i]] = i;
  heap_pos_[heap_[j]] = j;
}

void GridPlanner::sift_up(std::int32_t pos) {
  while (pos > 0) {
    const std::int32_t parent = (pos - 1) / 2;
    if (!heap_less(heap_[pos], heap_[parent])) break;
    heap_swap(pos, parent);
    pos = parent;
  }
}

void GridPlanner::sift_down(std::int32_t pos) {
  for (;;) {
    const std::int32_t l = 2 * pos + 1;
    const std::int32_t r = l + 1;
    std::int32_t best = pos;
    if (l < heap_size_ && heap_less(heap_[l], heap_[best])) best = l;
    if (r < heap_size_ && heap_less(heap_[r], heap_[best])) best = r;
    if (best == pos) return;
    heap_swap(pos, best);
    pos = best;
  }
}

void GridPlanner::heap_push_or_decrease(std::int32_t cell) {
  if (heap_pos_[cell] < 0) {
    heap_[heap_size_] = cell;
    heap_pos_[cell] = heap_size_;
    ++heap_size_;
  }
  sift_up(heap_pos_[cell]);
}

std::int32_t GridPlanner::heap_pop() {
  const std::int32_t top = heap_[0];
  --heap_size_;
  if (heap_size_ > 0) {
    heap_[0] = heap_[heap_size_];
    heap_pos_[heap_[0]] = 0;
    sift_down(0);
  }
  heap_pos_[top] = -1;
  return top;
}

Status GridPlanner::plan(const PlanQuery& q, PlanResult& result) {
  result = PlanResult{};
  if (max_cells_ == 0) return Status::NotInitialized;
  if (q.cell_cost == nullptr || q.width <= 0 || q.height <= 0 || !(q.cell_m > 0.0)) return Status::InvalidArgument;
  const std::int64_t n64 = static_cast<std::int64_t>(q.width) * q.height;
  if (n64 > max_cells_) return Status::CapacityExceeded;
  const auto n = static_cast<std::int32_t>(n64);
  auto inside = [&](GridCell c) { return c.x >= 0 && c.y >= 0 && c.x < q.width && c.y < q.height; };
  const bool exits = q.exit_cost != nullptr;
  if (!inside(q.start) || (!exits && !inside(q.goal))) return Status::InvalidArgument;
  auto exit_of = [&](std::int32_t idx) {
    const float e = q.exit_cost[idx];
    return e >= 0.0f && e < q.lethal_cost ? static_cast<double>(e) : kInf;
  };
  const std::int32_t start = q.start.y * q.width + q.start.x;
  std::int32_t goal = exits ? -1 : q.goal.y * q.width + q.goal.x;
  if (blocked(q, start) || (!exits && blocked(q, goal))) return Status::Empty;

  for (std::int32_t i = 0; i < n; ++i) {
    g_[i] = kInf;
    f_[i] = kInf;
    parent_[i] = -1;
    heap_pos_[i] = -1;
    closed_[i] = 0;
  }
  heap_size_ = 0;
  g_[start] = 0.0;
  f_[start] = heuristic(q, q.start.x, q.start.y);
  heap_push_or_decrease(start);

  bool found = false;
  double best_exit = kInf;  // with exit costs: the cheapest g + exit_cost seen so far
  // Each cell is closed at most once: at most n expansions.
  for (std::int32_t iter = 0; iter < n && heap_size_ > 0; ++iter) {
    const std::int32_t cur = heap_pop();
    closed_[cur] = 1;
    ++result.expansions;
    if (exits) {
      // Popped g never decreases (no heuristic): nothing cheaper can follow the best exit.
      if (g_[cur] >= best_exit) break;
      const double total = g_[cur] + exit_of(cur);
      if (total < best_exit) {
        best_exit = total;
        goal = cur;
        found = true;
      }
    } else if (cur == goal) {
      found = true;
      break;
    }
    relax_neighbours(q, cur, n);
  }
  if (!found) return Status::Empty;
  write_path(q, goal, n, (exits ? best_exit : g_[goal]) * q.cell_m, result);
  return Status::Ok;
}

void GridPlanner::relax_neighbours(const PlanQuery& q, std::int32_t cur, std::int32_t n) {
  const std::int32_t cx = cur % q.width;
  const std::int32_t cy = cur / q.width;
  for (int k = 0; k < 8; ++k) {
    const std::int32_t nx = cx + kMoveDx[k];
    const std::int32_t ny = cy + kMoveDy[k];
    if (nx < 0 || ny < 0 || nx >= q.width || ny >= q.height) continue;
    const std::int32_t nb = ny * q.width + nx;
    if (closed_[nb] || blocked(q, nb)) continue;
    const bool diagonal = k >= 4;
    if (diagonal && (blocked(q, cy * q.width + nx) || blocked(q, ny * q.width + cx))) continue;  // no corner cutting
    const double step = diagonal ? kSqrt2 : 1.0;
    double c = step * (1.0 + 0.5 * (static_cast<double>(q.cell_cost[cur]) + q.cell_cost[nb]));
    if (q.directional_cost != nullptr) {
      const float d = q.directional_cost[static_cast<std::size_t>(k) * static_cast<std::size_t>(n) + static_cast<std::size_t>(nb)];
      if (!(d < q.lethal_cost) || !(d >= 0.0f)) continue;
      c += step * static_cast<double>(d);
    }
    const double g = g_[cur] + c;
    if (g < g_[nb]) {
      g_[nb] = g;
      f_[nb] = g + heuristic(q, nx, ny);
      parent_[nb] = cur;
      heap_push_or_decrease(nb);
    }
  }
}

void GridPlanner::write_path(const PlanQuery& q, std::int32_t goal, std::int32_t n, double cost, PlanResult& result) {
  // Walk back from the goal, then reverse in place. Bounded by n.
  std::int32_t len = 0;
  for (std::int32_t c = goal; c >= 0 && len < n; c = parent_[c]) {
    path_[len].x = c % q.width;
    path_[len].y = c / q.width;
    ++len;
  }
  for (std::int32_t i = 0; i < len / 2; ++i) {
    const GridCell t = path_[i];
    path_[i] = path_[len - 1 - i];
    path_[len - 1 - i] = t;
  }
  for (std::int32_t i = 0; i < len; ++i) path_g_[i] = g_[path_[i].y * q.width + path_[i].x] * q.cell_m;
  double length = 0.0;
  for (std::int32_t i = 1; i < len; ++i) {
    const bool diag = path_[i].x != path_[i - 1].x && path_[i].y != path_[i - 1].y;
    length += diag ? kSqrt2 : 1.0;
  }
  result.cells = path_;
  result.g_m = path_g_;
  result.length = len;
  result.cost = cost;
  result.goal = path_[len - 1];
  result.length_m = length * q.cell_m;
}

}  // namespace slipnav
