#include "world/internal/cover_greedy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <queue>
#include <utility>

namespace uavrhc::internal {
namespace {

// Per column, the required heights no box holds yet (sorted, disjoint).
using Uncovered = std::vector<std::vector<Interval>>;

long long area_of(const CellRange& r) {
  return static_cast<long long>(r.i1 - r.i0 + 1) * static_cast<long long>(r.j1 - r.j0 + 1);
}

// One step of growth along x (both sides), then one along y: each side moves by one column or
// row where every new column may carry [lo, hi]. Return whether anything grew.
bool grow_x(CellRange* r, double lo, double hi, const XyGrid& g, AllowedHeights* allowed) {
  bool any = false;
  if (r->i1 + 1 < g.nx && allowed->carries_all({r->i1 + 1, r->i1 + 1, r->j0, r->j1}, lo, hi)) {
    ++r->i1, any = true;
  }
  if (r->i0 > 0 && allowed->carries_all({r->i0 - 1, r->i0 - 1, r->j0, r->j1}, lo, hi)) {
    --r->i0, any = true;
  }
  return any;
}

bool grow_y(CellRange* r, double lo, double hi, const XyGrid& g, AllowedHeights* allowed) {
  bool any = false;
  if (r->j1 + 1 < g.ny && allowed->carries_all({r->i0, r->i1, r->j1 + 1, r->j1 + 1}, lo, hi)) {
    ++r->j1, any = true;
  }
  if (r->j0 > 0 && allowed->carries_all({r->i0, r->i1, r->j0 - 1, r->j0 - 1}, lo, hi)) {
    --r->j0, any = true;
  }
  return any;
}

// The maximal rectangle grown from column (si, sj) in one order: 0 x first, 1 y first,
// 2 alternating.
CellRange grow_rectangle(int order, int si, int sj, double lo, double hi, const XyGrid& g,
                         AllowedHeights* allowed) {
  CellRange r{si, si, sj, sj};
  if (order == 0) {
    while (grow_x(&r, lo, hi, g, allowed)) {
    }
    while (grow_y(&r, lo, hi, g, allowed)) {
    }
  } else if (order == 1) {
    while (grow_y(&r, lo, hi, g, allowed)) {
    }
    while (grow_x(&r, lo, hi, g, allowed)) {
    }
  } else {
    for (bool any = true; any;) {
      const bool gx = grow_x(&r, lo, hi, g, allowed);
      const bool gy = grow_y(&r, lo, hi, g, allowed);
      any = gx || gy;
    }
  }
  return r;
}

// Columns of `r` with an uncovered height in [lo, hi].
int gain_of(const CellRange& r, double lo, double hi, const XyGrid& g, const Uncovered& uncovered) {
  int gain = 0;
  for (int j = r.j0; j <= r.j1; ++j) {
    for (int i = r.i0; i <= r.i1; ++i) {
      for (const Interval& v : uncovered[g.index(i, j)]) {
        if (v.second >= lo && v.first <= hi) {
          ++gain;
          break;
        }
      }
    }
  }
  return gain;
}

// The three growth orders' rectangles: the one that covers the most columns with uncovered
// heights in [lo, hi] wins (ties: the earlier order).
CellRange best_rectangle(int si, int sj, double lo, double hi, const XyGrid& g,
                         AllowedHeights* allowed, const Uncovered& uncovered, CoverBudget* budget) {
  int best_gain = -1;
  CellRange best{si, si, sj, sj};
  for (int order = 0; order < 3; ++order) {
    const CellRange r = grow_rectangle(order, si, sj, lo, hi, g, allowed);
    budget->spend(area_of(r));
    const int gain = gain_of(r, lo, hi, g, uncovered);
    if (gain > best_gain) {
      best_gain = gain;
      best = r;
    }
  }
  return best;
}

// The lowest uncovered height in `r` that joins [lo, hi] (lo when none is lower).
double lowest_joining(const CellRange& r, double lo, double hi, const XyGrid& g,
                      const Uncovered& uncovered) {
  double low = lo;
  for (int j = r.j0; j <= r.j1; ++j) {
    for (int i = r.i0; i <= r.i1; ++i) {
      for (const Interval& v : uncovered[g.index(i, j)]) {
        if (v.second >= lo && v.first <= hi) low = std::min(low, v.first);
      }
    }
  }
  return low;
}

// Removes [lo, hi] from the uncovered heights of every column of `r`.
void cover_heights(const CellRange& r, double lo, double hi, const XyGrid& g,
                   Uncovered* uncovered) {
  for (int j = r.j0; j <= r.j1; ++j) {
    for (int i = r.i0; i <= r.i1; ++i) {
      std::vector<Interval>& u = (*uncovered)[g.index(i, j)];
      std::vector<Interval> rest;
      for (const Interval& v : u) {
        if (v.second < lo || v.first > hi) {
          rest.push_back(v);
          continue;
        }
        if (v.first < lo) rest.emplace_back(v.first, lo);
        if (v.second > hi) rest.emplace_back(hi, v.second);
      }
      u = std::move(rest);
    }
  }
}

// The boxes over each column, flat: column `col` lists ids[start[col] .. start[col + 1]].
struct BoxesOverColumns {
  std::vector<std::size_t> start;
  std::vector<std::uint32_t> ids;

  BoxesOverColumns(const std::vector<ColumnBox>& boxes, const XyGrid& g) : start(g.size() + 1, 0) {
    for (const ColumnBox& c : boxes) {
      for (int j = c.j0; j <= c.j1; ++j) {
        for (int i = c.i0; i <= c.i1; ++i) ++start[g.index(i, j) + 1];
      }
    }
    for (std::size_t col = 0; col < g.size(); ++col) start[col + 1] += start[col];
    ids.resize(start[g.size()]);
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const ColumnBox& c = boxes[k];
      for (int j = c.j0; j <= c.j1; ++j) {
        for (int i = c.i0; i <= c.i1; ++i)
          ids[fill[g.index(i, j)]++] = static_cast<std::uint32_t>(k);
      }
    }
  }
  std::pair<const std::uint32_t*, const std::uint32_t*> at(std::size_t col) const {
    return {ids.data() + start[col], ids.data() + start[col + 1]};
  }
};

// The trim's state: the boxes as they are now, which are still alive, who lies over which
// column, and scratch space.
struct Trim {
  const ColumnLists& must;
  const XyGrid& g;
  std::vector<ColumnBox>& boxes;
  const BoxesOverColumns& over;
  std::vector<bool>& alive;
  std::vector<Interval>& others;
  CoverBudget& budget;
};

// Whether another live box still lies over column (i, j) (boxes shrink as the trim goes on).
bool over_column(const ColumnBox& o, int i, int j) {
  return i >= o.i0 && i <= o.i1 && j >= o.j0 && j <= o.j1;
}

// Whether column (i, j) holds a required height of box k's [lo, hi] that no other box covers.
bool residual(const Trim& t, std::size_t k, const ColumnBox& c, int i, int j) {
  const std::size_t col = t.g.index(i, j);
  auto [p, q] = t.must.at(col);
  bool gathered = false;
  const auto [o0, o1] = t.over.at(col);
  t.budget.spend(1 + (o1 - o0));
  for (; p != q; ++p) {
    const double a = std::max(p->first, c.lo);
    const double b = std::min(p->second, c.hi);
    if (a > b) continue;
    bool held = false;  // one other box holds all of [a, b] here (the common case)
    for (const std::uint32_t* op = o0; op != o1; ++op) {
      const std::uint32_t o = *op;
      const ColumnBox& oc = t.boxes[o];
      if (o != k && t.alive[o] && oc.lo <= a && b <= oc.hi && over_column(oc, i, j)) {
        held = true;
        break;
      }
    }
    if (held) continue;
    if (!gathered) {
      gathered = true;
      t.others.clear();
      for (const std::uint32_t* op = o0; op != o1; ++op) {
        const std::uint32_t o = *op;
        if (o == k || !t.alive[o]) continue;
        const ColumnBox& oc = t.boxes[o];
        if (!over_column(oc, i, j)) continue;  // shrunk since
        t.others.emplace_back(oc.lo, oc.hi);
      }
      merge_intervals(&t.others);
    }
    double first = 0, last = 0;
    if (uncovered_span(a, b, t.others, &first, &last)) return true;
  }
  return false;
}

// Whether any column of `cells` holds a residual height of box k.
bool any_residual(const Trim& t, std::size_t k, const ColumnBox& c, const CellRange& cells) {
  for (int j = cells.j0; j <= cells.j1; ++j) {
    for (int i = cells.i0; i <= cells.i1; ++i) {
      if (residual(t, k, c, i, j)) return true;
    }
  }
  return false;
}

// Box k shrunk to the bounds of its residual in x, then in y, scanned inwards from each side;
// false when it has none.
bool trim_box(const Trim& t, std::size_t k) {
  const ColumnBox c = t.boxes[k];
  const auto column_x = [&](int i) { return any_residual(t, k, c, {i, i, c.j0, c.j1}); };
  int ri0 = c.i0;
  while (ri0 <= c.i1 && !column_x(ri0)) ++ri0;
  if (ri0 > c.i1) return false;
  int ri1 = c.i1;
  while (ri1 > ri0 && !column_x(ri1)) --ri1;
  const auto row_y = [&](int j) { return any_residual(t, k, c, {ri0, ri1, j, j}); };
  int rj0 = c.j0;
  while (rj0 < c.j1 && !row_y(rj0)) ++rj0;
  int rj1 = c.j1;
  while (rj1 > rj0 && !row_y(rj1)) --rj1;
  t.boxes[k] = {ri0, ri1, rj0, rj1, c.lo, c.hi};
  return true;
}

}  // namespace

std::vector<ColumnBox> grow_boxes(const ColumnLists& must, const XyGrid& g, AllowedHeights* allowed,
                                  CoverBudget* budget) {
  const std::size_t columns = g.size();
  Uncovered uncovered(columns);
  std::priority_queue<std::pair<double, std::size_t>> seeds;
  for (std::size_t col = 0; col < columns; ++col) {
    auto [p, q] = must.at(col);
    uncovered[col].assign(p, q);
    if (p != q) seeds.emplace((q - 1)->second, col);
  }
  std::vector<ColumnBox> boxes;
  while (!seeds.empty()) {
    const auto [top, col] = seeds.top();
    seeds.pop();
    if (uncovered[col].empty()) continue;
    if (uncovered[col].back().second != top) {
      seeds.emplace(uncovered[col].back().second, col);
      continue;
    }
    double lo = uncovered[col].back().first;
    const double hi = top;
    const CellRange r =
        best_rectangle(g.column_of(col), g.row_of(col), lo, hi, g, allowed, uncovered, budget);
    budget->spend(2 * area_of(r));  // the reach down and the cover
    // Reach down to the lowest uncovered height that joins the box's, where every column may
    // carry it (floors of grouped parts differ by centimetres: no slivers left below).
    const double low = lowest_joining(r, lo, hi, g, uncovered);
    if (low < lo && allowed->carries_all(r, low, hi)) lo = low;
    cover_heights(r, lo, hi, g, &uncovered);
    boxes.push_back({r.i0, r.i1, r.j0, r.j1, lo, hi});
    if (!uncovered[col].empty()) seeds.emplace(uncovered[col].back().second, col);
  }
  return boxes;
}

void merge_neighbours(std::vector<ColumnBox>* boxes, AllowedHeights* allowed, double max_error_m) {
  constexpr std::size_t kMaxMerge = 400;
  const double e = max_error_m;
  std::vector<ColumnBox>& cands = *boxes;
  for (int pass = 0; pass < 3 && cands.size() > 1 && cands.size() <= kMaxMerge; ++pass) {
    bool changed = false;
    for (std::size_t a = 0; a < cands.size(); ++a) {
      for (std::size_t b = a + 1; b < cands.size();) {
        const ColumnBox& x = cands[a];
        const ColumnBox& y = cands[b];
        const bool near =
            !(x.i0 > y.i1 + 1 || y.i0 > x.i1 + 1 || x.j0 > y.j1 + 1 || y.j0 > x.j1 + 1) &&
            std::abs(x.hi - y.hi) <= 2 * e && std::abs(x.lo - y.lo) <= 2 * e;
        const ColumnBox u{std::min(x.i0, y.i0), std::max(x.i1, y.i1), std::min(x.j0, y.j0),
                          std::max(x.j1, y.j1), std::min(x.lo, y.lo), std::max(x.hi, y.hi)};
        if (near && allowed->carries_all(u.cells(), u.lo, u.hi)) {
          cands[a] = u;
          cands.erase(cands.begin() + static_cast<std::ptrdiff_t>(b));
          changed = true;
          b = a + 1;
        } else {
          ++b;
        }
      }
    }
    if (!changed) break;
  }
}

void trim_to_residual(std::vector<ColumnBox>* boxes, const ColumnLists& must, const XyGrid& g,
                      CoverBudget* budget) {
  // Bounded memory: the lists of boxes over each column hold at most this many entries.
  constexpr std::size_t kMaxOverlap = 50'000'000;
  std::vector<ColumnBox>& cands = *boxes;
  std::size_t overlap = 0;
  for (const ColumnBox& c : cands) {
    overlap +=
        static_cast<std::size_t>(c.i1 - c.i0 + 1) * static_cast<std::size_t>(c.j1 - c.j0 + 1);
  }
  if (cands.size() <= 1 || overlap > kMaxOverlap) return;
  budget->spend(static_cast<long long>(overlap));
  const BoxesOverColumns over(cands, g);
  std::vector<std::size_t> order(cands.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  const auto area = [](const ColumnBox& c) {
    return static_cast<long long>(c.i1 - c.i0 + 1) * static_cast<long long>(c.j1 - c.j0 + 1);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return area(cands[x]) < area(cands[y]); });
  std::vector<bool> alive(cands.size(), true);
  std::vector<Interval> others;
  const Trim trim{must, g, cands, over, alive, others, *budget};
  for (const std::size_t k : order) {
    if (!trim_box(trim, k)) alive[k] = false;
  }
  std::vector<ColumnBox> kept;
  for (std::size_t k = 0; k < cands.size(); ++k) {
    if (alive[k]) kept.push_back(cands[k]);
  }
  cands = std::move(kept);
}

}  // namespace uavrhc::internal
