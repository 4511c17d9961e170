#include "medial/sheets/simplify_sheets.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <queue>
#include <string>
#include <tuple>

#include "medial/errors.h"
#include "util/format_number.h"

namespace medial {

namespace {

// Cells of edge g whose centres are origin + (i + 1/2, j + 1/2, k + 1/2) g, covering every
// ball of the point set (whatever the mask, so all masks share one grid).
struct CoverageGrid {
  Vec3 origin;
  double g = 0.0;
  int64_t nx = 0, ny = 0, nz = 0;
  int64_t cells() const { return nx * ny * nz; }
};

// Cells [i0, i1] of the row (j, k), row = k ny + j.
struct Run {
  int64_t row;
  int32_t i0, i1;
};


CoverageGrid make_grid(const MedialPoints& points, double g) {
  CoverageGrid grid;
  grid.g = g;
  if (points.size() == 0) return grid;
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (size_t n = 0; n < points.size(); ++n) {
    const Vec3& c = points.position[n];
    const double r = points.radius[n];
    lo = {std::min(lo.x, c.x - r), std::min(lo.y, c.y - r), std::min(lo.z, c.z - r)};
    hi = {std::max(hi.x, c.x + r), std::max(hi.y, c.y + r), std::max(hi.z, c.z + r)};
  }
  grid.origin = lo;
  auto count = [g](double extent) { return static_cast<int64_t>(std::ceil(extent / g)) + 1; };
  grid.nx = count(hi.x - lo.x);
  grid.ny = count(hi.y - lo.y);
  grid.nz = count(hi.z - lo.z);
  if (grid.nx > kMaxCoverageCells / grid.ny / grid.nz) {
    throw InvalidInputError("the coverage grid's voxel size " + detail::format_number(g) + " gives more than 2^28 cells");
  }
  return grid;
}

// First and last cell index whose centre is strictly within w of `centre` along one axis.
bool cell_span(double centre, double w, double origin, double g, int64_t n, int64_t& first, int64_t& last) {
  first = std::max<int64_t>(0, static_cast<int64_t>(std::floor((centre - w - origin) / g - 0.5)) + 1);
  last = std::min<int64_t>(n - 1, static_cast<int64_t>(std::ceil((centre + w - origin) / g - 0.5)) - 1);
  return first <= last;
}

// The rows of one ball, appended to `runs`: the cells with |centre - x| < r.
void ball_runs(const CoverageGrid& grid, const Vec3& x, double r, std::vector<Run>& runs) {
  int64_t k0, k1;
  if (!cell_span(x.z, r, grid.origin.z, grid.g, grid.nz, k0, k1)) return;
  for (int64_t k = k0; k <= k1; ++k) {
    const double dz = grid.origin.z + (static_cast<double>(k) + 0.5) * grid.g - x.z;
    const double rz2 = r * r - dz * dz;
    if (rz2 <= 0.0) continue;
    int64_t j0, j1;
    if (!cell_span(x.y, std::sqrt(rz2), grid.origin.y, grid.g, grid.ny, j0, j1)) continue;
    for (int64_t j = j0; j <= j1; ++j) {
      const double dy = grid.origin.y + (static_cast<double>(j) + 0.5) * grid.g - x.y;
      const double ry2 = rz2 - dy * dy;
      if (ry2 <= 0.0) continue;
      int64_t i0, i1;
      if (!cell_span(x.x, std::sqrt(ry2), grid.origin.x, grid.g, grid.nx, i0, i1)) continue;
      runs.push_back({k * grid.ny + j, static_cast<int32_t>(i0), static_cast<int32_t>(i1)});
    }
  }
}

// The union of the balls of `members` as maximal runs sorted by (row, i0): each ball's runs
// set bits in a bitmap of the members' bounding box, which is then read row by row. (A sort
// of every ball's runs cost 27 % of `medial spheres --simplify` on the pear at 256.)
std::vector<Run> union_runs(const CoverageGrid& grid, const MedialPoints& points, const std::vector<int32_t>& members) {
  std::vector<Run> merged;
  if (members.empty()) return merged;
  // The members' cells: rows (j, k) in [j0, j1] x [k0, k1], cells i in [i0, i1].
  int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {-1, -1, -1};
  const int64_t n_cells[3] = {grid.nx, grid.ny, grid.nz};
  for (int32_t n : members) {
    const Vec3& x = points.position[n];
    const double c[3] = {x.x, x.y, x.z}, o[3] = {grid.origin.x, grid.origin.y, grid.origin.z};
    for (int a = 0; a < 3; ++a) {
      int64_t first, last;
      if (!cell_span(c[a], points.radius[n], o[a], grid.g, n_cells[a], first, last)) continue;
      lo[a] = std::min(lo[a], first);
      hi[a] = std::max(hi[a], last);
    }
  }
  if (hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]) return merged;
  const int64_t words = (hi[0] - lo[0]) / 64 + 1, ny = hi[1] - lo[1] + 1;
  std::vector<uint64_t> bits(static_cast<size_t>(words * ny * (hi[2] - lo[2] + 1)), 0);
  std::vector<Run> runs;
  for (int32_t n : members) {
    runs.clear();
    ball_runs(grid, points.position[n], points.radius[n], runs);
    for (const Run& run : runs) {
      const int64_t k = run.row / grid.ny, j = run.row % grid.ny;
      uint64_t* row = bits.data() + ((k - lo[2]) * ny + (j - lo[1])) * words;
      for (int64_t i = run.i0 - lo[0], end = run.i1 - lo[0]; i <= end;) {
        const int64_t bit = i & 63, count = std::min<int64_t>(64 - bit, end - i + 1);
        row[i >> 6] |= (count == 64 ? ~uint64_t{0} : ((uint64_t{1} << count) - 1) << bit);
        i += count;
      }
    }
  }
  for (int64_t k = lo[2]; k <= hi[2]; ++k) {
    for (int64_t j = lo[1]; j <= hi[1]; ++j) {
      const uint64_t* row = bits.data() + ((k - lo[2]) * ny + (j - lo[1])) * words;
      const int64_t row_id = k * grid.ny + j;
      int64_t start = -1;  // first cell of the open run
      for (int64_t w = 0; w < words; ++w) {
        const uint64_t word = row[w];
        int64_t at = 0;  // bits of this word already read
        while (at < 64) {
          if (start < 0) {
            const uint64_t rest = word >> at;
            if (rest == 0) break;
            at += __builtin_ctzll(rest);
            start = w * 64 + at;
          } else {
            const uint64_t rest = ~word >> at;
            if (rest == 0) break;
            at += __builtin_ctzll(rest);
            merged.push_back({row_id, static_cast<int32_t>(lo[0] + start), static_cast<int32_t>(lo[0] + w * 64 + at - 1)});
            start = -1;
          }
        }
      }
      if (start >= 0) {
        const int64_t last = hi[0] - lo[0];  // bits past the box are never set
        merged.push_back({row_id, static_cast<int32_t>(lo[0] + start), static_cast<int32_t>(lo[0] + last)});
      }
    }
  }
  return merged;
}

template <typename Visit>
void for_each_cell(const CoverageGrid& grid, const std::vector<Run>& runs, Visit&& visit) {
  for (const Run& run : runs) {
    const int64_t base = run.row * grid.nx;
    for (int64_t i = run.i0; i <= run.i1; ++i) visit(base + i);
  }
}

using Parts = std::vector<std::vector<int32_t>>;

// Parts: sheets 0 .. S-1 (n_sheets = S), then each sheetless point on its own.
Parts parts_of(const MedialPoints& points, int32_t& n_sheets) {
  n_sheets = 0;
  for (int32_t s : points.sheet) n_sheets = std::max(n_sheets, s + 1);
  Parts parts(n_sheets);
  for (size_t n = 0; n < points.size(); ++n) {
    const int32_t s = points.sheet[n];
    if (s >= 0) {
      parts[s].push_back(static_cast<int32_t>(n));
    } else {
      parts.push_back({static_cast<int32_t>(n)});
    }
  }
  return parts;
}

// The grid cells each part's balls cover, as runs, in parallel. Covering the grid with every
// ball is most of the work: progress counts its balls.
std::vector<std::vector<Run>> cover_parts(const CoverageGrid& grid, const MedialPoints& points, const Parts& parts,
                                          const ProgressCallback& progress) {
  const auto n_parts = static_cast<int32_t>(parts.size());
  std::vector<std::vector<Run>> runs(parts.size());
  std::atomic<int64_t> balls_done{0};
  const auto balls = static_cast<int64_t>(points.size());
  const int64_t step = std::max<int64_t>(1, balls / 128);
  tbb::parallel_for(int32_t{0}, n_parts, [&](int32_t p) {
    runs[p] = union_runs(grid, points, parts[p]);
    const auto size = static_cast<int64_t>(parts[p].size());
    const int64_t done = balls_done.fetch_add(size, std::memory_order_relaxed) + size;
    if (progress && done < balls && done / step != (done - size) / step) progress("simplifying sheets (balls)", done, balls);
  });
  // The last step from the calling thread, after every worker's.
  if (progress && balls > 0) progress("simplifying sheets (balls)", balls, balls);
  return runs;
}

// Per cell, cov(v), how many parts cover it, and the sum of the covering parts' ids (mod
// 2^32): when cov = 1 the sum is the one part left, so nothing else needs storing per cell.
// Per part, V_u: the cells it alone covers.
struct Coverage {
  std::vector<uint32_t> cov, id_sum;
  std::vector<int64_t> unique;
};

Coverage count_coverage(const CoverageGrid& grid, const std::vector<std::vector<Run>>& runs) {
  const auto n_parts = static_cast<int32_t>(runs.size());
  Coverage c;
  c.cov.assign(static_cast<size_t>(grid.cells()), 0);
  c.id_sum.assign(static_cast<size_t>(grid.cells()), 0);
  for (int32_t p = 0; p < n_parts; ++p) {
    for_each_cell(grid, runs[p], [&](int64_t v) {
      ++c.cov[v];
      c.id_sum[v] += static_cast<uint32_t>(p);
    });
  }
  c.unique.assign(runs.size(), 0);
  tbb::parallel_for(int32_t{0}, n_parts, [&](int32_t p) {
    int64_t count = 0;
    for_each_cell(grid, runs[p], [&](int64_t v) { count += c.cov[v] == 1 ? 1 : 0; });
    c.unique[p] = count;
  });
  return c;
}

// Greedy removal: the part that alone covers the fewest cells goes first (ties: fewer points,
// then higher id), while the cells lost stay within the budget; removing a part raises V_u of
// the parts that become sole coverers of its cells. Min-heap on (V_u, points, -id); stale
// entries are skipped when popped.
void remove_parts(const CoverageGrid& grid, const Parts& parts, const std::vector<std::vector<Run>>& runs,
                  int32_t n_sheets, int64_t budget, Coverage& c, SimplifyResult& result) {
  std::vector<uint32_t>& cov = c.cov;
  std::vector<uint32_t>& id_sum = c.id_sum;
  std::vector<int64_t>& unique = c.unique;
  const auto n_parts = static_cast<int32_t>(parts.size());
  using Entry = std::tuple<int64_t, int64_t, int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  auto push = [&](int32_t p) { heap.emplace(unique[p], static_cast<int64_t>(parts[p].size()), -p); };
  for (int32_t p = 0; p < n_parts; ++p) push(p);
  std::vector<uint8_t> removed(parts.size(), 0);
  std::vector<int32_t> raised;
  while (!heap.empty()) {
    const auto [vu, size, negative_id] = heap.top();
    const int32_t p = -negative_id;
    heap.pop();
    if (removed[p] || vu != unique[p]) continue;
    // A part whose balls contain no cell centre is below the grid's resolution: the measure
    // cannot see what removing it loses, so it stays.
    if (runs[p].empty()) continue;
    if (result.lost_cells + vu > budget) break;  // every other part would lose at least vu
    removed[p] = 1;
    result.lost_cells += vu;
    raised.clear();
    for_each_cell(grid, runs[p], [&](int64_t v) {
      --cov[v];
      id_sum[v] -= static_cast<uint32_t>(p);
      if (cov[v] == 1) {
        const auto alone = static_cast<int32_t>(id_sum[v]);
        ++unique[alone];
        raised.push_back(alone);
      }
    });
    std::sort(raised.begin(), raised.end());
    raised.erase(std::unique(raised.begin(), raised.end()), raised.end());
    for (int32_t q : raised) push(q);
    for (int32_t n : parts[p]) result.keep[n] = 0;
    result.points_after -= static_cast<int64_t>(parts[p].size());
    if (p < n_sheets) --result.sheets_after;
    result.removed_sheets.push_back(p < n_sheets ? p : -1);
  }
}

}  // namespace

void SimplifyOptions::validate() const {
  if (!(max_volume_loss >= 0.0 && max_volume_loss <= 1.0)) {
    throw InvalidInputError("max_volume_loss must be a fraction in [0, 1]");
  }
  if (!(voxel_size > 0.0 && std::isfinite(voxel_size))) {
    throw InvalidInputError("simplification voxel_size must be positive (model units)");
  }
}

int64_t covered_cells(const MedialPoints& points, const std::vector<uint8_t>& mask, double voxel_size) {
  const CoverageGrid grid = make_grid(points, voxel_size);
  std::vector<int32_t> members;
  for (size_t n = 0; n < points.size(); ++n) {
    if (mask.empty() || mask[n]) members.push_back(static_cast<int32_t>(n));
  }
  int64_t cells = 0;
  for_each_cell(grid, union_runs(grid, points, members), [&](int64_t) { ++cells; });
  return cells;
}

SimplifyResult simplify_sheets(const MedialPoints& points, const SimplifyOptions& options,
                               const ProgressCallback& progress) {
  options.validate();
  if (points.sheet.size() != points.size()) {
    throw InvalidInputError("simplify_sheets needs points segmented into sheets (segment_sheets)");
  }
  const size_t n_points = points.size();
  SimplifyResult result;
  result.keep.assign(n_points, 1);
  result.points_before = result.points_after = static_cast<int64_t>(n_points);
  result.cell_volume = options.voxel_size * options.voxel_size * options.voxel_size;

  int32_t n_sheets = 0;
  const Parts parts = parts_of(points, n_sheets);
  for (int32_t s = 0; s < n_sheets; ++s) result.sheets_before += parts[s].empty() ? 0 : 1;
  result.sheets_after = result.sheets_before;

  const CoverageGrid grid = make_grid(points, options.voxel_size);
  const std::vector<std::vector<Run>> runs = cover_parts(grid, points, parts, progress);
  Coverage coverage = count_coverage(grid, runs);
  for (uint32_t c : coverage.cov) result.union_cells += c > 0 ? 1 : 0;

  const auto budget = static_cast<int64_t>(std::floor(options.max_volume_loss * static_cast<double>(result.union_cells)));
  remove_parts(grid, parts, runs, n_sheets, budget, coverage, result);
  result.volume_loss = result.union_cells > 0
                           ? static_cast<double>(result.lost_cells) / static_cast<double>(result.union_cells)
                           : 0.0;
  return result;
}

MedialPoints kept_points(const MedialPoints& points, const std::vector<uint8_t>& keep) {
  if (keep.size() != points.size()) throw InvalidInputError("kept_points: the mask does not match the points");
  MedialPoints out;
  auto filter = [&](const auto& from, auto& to) {
    if (from.size() != points.size()) return;  // an array not filled yet stays empty
    for (size_t n = 0; n < points.size(); ++n) {
      if (keep[n]) to.push_back(from[n]);
    }
  };
  filter(points.position, out.position);
  filter(points.radius, out.radius);
  filter(points.object_angle, out.object_angle);
  filter(points.spoke_a, out.spoke_a);
  filter(points.spoke_b, out.spoke_b);
  filter(points.voxel, out.voxel);
  filter(points.normal, out.normal);
  filter(points.sheet, out.sheet);
  return out;
}

}  // namespace medial
