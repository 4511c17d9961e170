// The narrow band of a union of balls by top-down refinement of aligned cubes (see the
// header for the values it reproduces).
//
// phi(c) = min_n (|c - P_n| - R_n) is 1-Lipschitz, so over a cube of centre q and half
// diagonal e every voxel has phi within [phi(q) - e, phi(q) + e]. A cube is
//   - outside when phi(q) - e >= w: no ball's band reaches it;
//   - inside when phi(q) + e <= -w: the best ball at q holds the whole cube;
//   - otherwise split, keeping the balls with phi_n(q) <= phi(q) + 2e (others are worse
//     than the best ball at q everywhere in the cube, so they are never a voxel's minimum,
//     and wherever one of them holds a voxel deep inside it, the best ball does too) and
//     with phi_n(q) - e < w (the others do not reach the cube).
// Cubes of 2^3 voxels evaluate their voxels exactly as ParticlesToLevelSet does. The
// tolerance `tol` only makes the cube tests conservative; the voxel tests are exact.
#include "reconstruct/ball_union_band.h"

#include <tbb/parallel_sort.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "medial/errors.h"

namespace medial::detail {
namespace {

constexpr int32_t kLeafEdge = 8;
// Cubes at least this large are refined as separate tasks; progress counts them.
constexpr int32_t kTaskEdge = 32;
constexpr int kDepths = 5;  // 32, 16, 8, 4 and 2 voxels
const double kSqrt3 = std::sqrt(3.0);

struct Ball {
  double x, y, z;  // P_n, voxel units
  double R;        // R_n, voxels
  double min2;     // max(0, R_n - w)^2
  double max2;     // (R_n + w)^2
};

using Cell = std::array<int32_t, 3>;

// What every task shares.
struct Shared {
  std::vector<Ball> balls;
  double dx = 0.0;   // h
  float bg = 0.0f;   // background, model units
  double w = 0.0;    // half width, voxels
  double tol = 0.0;  // slack of the cube tests, voxels
  int64_t max_leaves = 0;
  int64_t max_tiles = 0;
  std::atomic<int64_t> leaves{0};
  std::atomic<int64_t> tiles{0};
  std::atomic<bool> too_many{false};
  std::atomic<int64_t> blocks_done{0};
  int64_t blocks_total = 0;
  const std::function<void(int64_t, int64_t)>* progress = nullptr;
  std::mutex mutex;  // guards the two outputs below
  std::vector<BandLeaf> leaves_out;
  std::vector<InsideCube> inside_out;

  void count_leaf() {
    if (leaves.fetch_add(1, std::memory_order_relaxed) + 1 > max_leaves) too_many = true;
  }
  void count_tiles(int64_t n) {
    if (tiles.fetch_add(n, std::memory_order_relaxed) + n > max_tiles) too_many = true;
  }
};

// OpenVDB tiles in an inside cube: 128^3 from an edge of 128 up, 8^3 below.
int64_t tiles_of(int32_t edge) {
  const int64_t n = edge >= 128 ? edge / 128 : edge / 8;
  return n * n * n;
}

enum class Verdict { Outside, Inside, Split };

// The cube test of the file comment for the cube of edge `edge` at `o` over the balls `in`;
// on Split, `out` gets the balls its voxels need. `phi` is scratch.
Verdict test_cube(const Shared& s, const Cell& o, int32_t edge, const std::vector<int32_t>& in,
                  std::vector<double>& phi, std::vector<int32_t>& out) {
  const double half = 0.5 * static_cast<double>(edge - 1);
  const double qx = o[0] + half, qy = o[1] + half, qz = o[2] + half;
  const double e = half * kSqrt3;
  phi.resize(in.size());
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < in.size(); ++i) {
    const Ball& b = s.balls[static_cast<size_t>(in[i])];
    const double dx = qx - b.x, dy = qy - b.y, dz = qz - b.z;
    phi[i] = std::sqrt(dx * dx + dy * dy + dz * dz) - b.R;
    best = std::min(best, phi[i]);
  }
  if (best - e >= s.w + s.tol) return Verdict::Outside;
  if (best + e <= -s.w - s.tol) return Verdict::Inside;
  out.clear();
  const double keep_below = best + 2.0 * e + s.tol;
  const double reach = s.w + e + s.tol;
  for (size_t i = 0; i < in.size(); ++i) {
    if (phi[i] <= keep_below && phi[i] < reach) out.push_back(in[i]);
  }
  return Verdict::Split;
}

// Refines one cube depth-first, with one candidate list per depth.
class CubeRefiner {
 public:
  // Depth 0 is a cube of kTaskEdge voxels; the last, 2^3 voxels.
  explicit CubeRefiner(Shared& shared) : s_(shared), phi_(kDepths), lists_(kDepths) {}

  void refine(const Cell& o, int32_t edge, const std::vector<int32_t>& in, int depth) {
    if (s_.too_many.load(std::memory_order_relaxed)) return;
    std::vector<int32_t>& out = lists_[static_cast<size_t>(depth)];
    const Verdict verdict = test_cube(s_, o, edge, in, phi_[static_cast<size_t>(depth)], out);
    if (verdict == Verdict::Outside) return;  // +background: nothing to write
    if (verdict == Verdict::Inside) {
      mark_inside(o, edge);
      return;
    }
    if (edge == 2) {
      for (int32_t x = 0; x < 2; ++x) {
        for (int32_t y = 0; y < 2; ++y) {
          for (int32_t z = 0; z < 2; ++z) voxel({o[0] + x, o[1] + y, o[2] + z}, out);
        }
      }
      return;
    }
    if (edge == kLeafEdge) begin_leaf(o);
    const int32_t h = edge / 2;
    for (int32_t x = 0; x < 2; ++x) {
      for (int32_t y = 0; y < 2; ++y) {
        for (int32_t z = 0; z < 2; ++z) refine({o[0] + x * h, o[1] + y * h, o[2] + z * h}, h, out, depth + 1);
      }
    }
    if (edge == kLeafEdge) end_leaf();
  }

  // Hands this task's blocks to the shared outputs.
  void flush() {
    const std::lock_guard<std::mutex> lock(s_.mutex);
    s_.leaves_out.insert(s_.leaves_out.end(), leaves_.begin(), leaves_.end());
    s_.inside_out.insert(s_.inside_out.end(), inside_.begin(), inside_.end());
    leaves_.clear();
    inside_.clear();
  }

 private:
  void mark_inside(const Cell& o, int32_t edge) {
    if (edge >= kLeafEdge) {
      inside_.push_back({o, edge});
      s_.count_tiles(tiles_of(edge));
      return;
    }
    for (int32_t x = 0; x < edge; ++x) {
      for (int32_t y = 0; y < edge; ++y) {
        for (int32_t z = 0; z < edge; ++z) set_inside({o[0] + x, o[1] + y, o[2] + z});
      }
    }
  }

  static int offset(const Cell& c) { return ((c[0] & 7) << 6) | ((c[1] & 7) << 3) | (c[2] & 7); }

  void set_inside(const Cell& c) {
    leaf_.value[static_cast<size_t>(offset(c))] = -s_.bg;
    ++inside_voxels_;
  }

  // ParticlesToLevelSet's test for one voxel (OpenVDB 10, makeSphere), over the balls that
  // can decide it.
  void voxel(const Cell& c, const std::vector<int32_t>& balls) {
    const auto cx = static_cast<double>(c[0]), cy = static_cast<double>(c[1]), cz = static_cast<double>(c[2]);
    float v = s_.bg;
    for (int32_t n : balls) {
      const Ball& b = s_.balls[static_cast<size_t>(n)];
      const double x2 = (cx - b.x) * (cx - b.x);
      const double x2y2 = x2 + (cy - b.y) * (cy - b.y);
      const double x2y2z2 = x2y2 + (cz - b.z) * (cz - b.z);
      if (x2y2z2 >= b.max2) continue;
      if (x2y2z2 <= b.min2) {
        set_inside(c);
        return;
      }
      const auto d = static_cast<float>(s_.dx * (std::sqrt(x2y2z2) - b.R));
      if (d < v) v = d;
    }
    if (v < s_.bg) {
      const int k = offset(c);
      leaf_.value[static_cast<size_t>(k)] = v;
      leaf_.active[static_cast<size_t>(k >> 6)] |= uint64_t{1} << (k & 63);
      any_active_ = true;
    }
  }

  void begin_leaf(const Cell& o) {
    leaf_.origin = o;
    leaf_.value.fill(s_.bg);
    leaf_.active.fill(0);
    any_active_ = false;
    inside_voxels_ = 0;
  }

  void end_leaf() {
    if (any_active_ || (inside_voxels_ > 0 && inside_voxels_ < 512)) {
      leaves_.push_back(leaf_);
      s_.count_leaf();
    } else if (inside_voxels_ == 512) {
      inside_.push_back({leaf_.origin, kLeafEdge});
      s_.count_tiles(1);
    }
  }

  Shared& s_;
  std::vector<std::vector<double>> phi_;
  std::vector<std::vector<int32_t>> lists_;
  BandLeaf leaf_;
  bool any_active_ = false;
  int inside_voxels_ = 0;
  std::vector<BandLeaf> leaves_;
  std::vector<InsideCube> inside_;
};

// Splits cubes larger than kTaskEdge into tasks; each task's candidate list is its parent's,
// filtered by the parent's cube test.
void refine_task(Shared& s, tbb::task_group& group, const Cell& o, int32_t edge, std::vector<int32_t> in) {
  if (s.too_many.load(std::memory_order_relaxed)) return;
  auto report = [&s](int32_t done_edge) {
    const int64_t blocks = static_cast<int64_t>(done_edge / kTaskEdge) * (done_edge / kTaskEdge) * (done_edge / kTaskEdge);
    const int64_t done = s.blocks_done.fetch_add(blocks, std::memory_order_relaxed) + blocks;
    if (s.progress != nullptr && *s.progress) (*s.progress)(done, s.blocks_total);
  };
  if (edge == kTaskEdge) {
    CubeRefiner refiner(s);
    refiner.refine(o, edge, in, 0);
    refiner.flush();
    report(edge);
    return;
  }
  // The same cube test as CubeRefiner::refine; the children go to tasks.
  std::vector<double> phi;
  std::vector<int32_t> out;
  const Verdict verdict = test_cube(s, o, edge, in, phi, out);
  if (verdict == Verdict::Inside) {
    {
      const std::lock_guard<std::mutex> lock(s.mutex);
      s.inside_out.push_back({o, edge});
    }
    s.count_tiles(tiles_of(edge));
  }
  if (verdict != Verdict::Split) {
    report(edge);
    return;
  }
  const int32_t h = edge / 2;
  for (int32_t x = 0; x < 2; ++x) {
    for (int32_t y = 0; y < 2; ++y) {
      for (int32_t z = 0; z < 2; ++z) {
        const Cell child{o[0] + x * h, o[1] + y * h, o[2] + z * h};
        group.run([&s, &group, child, h, out] { refine_task(s, group, child, h, out); });
      }
    }
  }
}

int32_t floor_to(double v, int32_t step) {
  return static_cast<int32_t>(std::floor(v / static_cast<double>(step))) * step;
}

}  // namespace

BallUnionBand ball_union_band(const std::vector<Sphere>& balls, const BallUnionBandOptions& options,
                              const std::function<void(int64_t, int64_t)>& progress) {
  BallUnionBand band;
  if (balls.empty()) return band;
  Shared s;
  // As ParticlesToLevelSet: dx = voxelSize()[0], w = background / dx, P = x * (1 / dx) (the
  // scale map's inverse), R = (1 / dx) r.
  s.dx = options.voxel_size;
  s.bg = options.background;
  s.w = static_cast<double>(options.background) / s.dx;
  s.max_leaves = options.max_leaves;
  s.max_tiles = options.max_tiles;
  const double inv_dx = 1.0 / s.dx;
  s.balls.reserve(balls.size());
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  double extent = 0.0, largest = 0.0;
  for (const Sphere& ball : balls) {
    Ball b{ball.center.x * inv_dx, ball.center.y * inv_dx, ball.center.z * inv_dx, inv_dx * ball.radius, 0.0, 0.0};
    const double reach = b.R + s.w;
    b.max2 = reach * reach;
    const double core = std::max(0.0, b.R - s.w);
    b.min2 = core * core;
    s.balls.push_back(b);
    largest = std::max(largest, b.R);
    const double p[3] = {b.x, b.y, b.z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a] - reach);
      hi[a] = std::max(hi[a], p[a] + reach);
      extent = std::max(extent, std::abs(p[a]) + reach);
    }
  }
  // Refuse at once a grid whose band is surely too large: the union holds its largest ball, so
  // its boundary's area is at least twice that ball's shadow, 2 pi R^2 (every line through
  // the shadow crosses the boundary twice), and its band of half width w at least 2 w times
  // that. Runs near the limit are left to the leaf counter.
  const double band_leaves_at_least = 2.0 * 3.141592653589793 * largest * largest * 2.0 * s.w / 512.0;
  if (band_leaves_at_least > 4.0 * static_cast<double>(s.max_leaves)) s.too_many = true;
  // Rounding in |q - P| - R is about 1e-16 of the coordinates; this is far above it.
  s.tol = 1e-9 * (1.0 + extent);
  // The root: a cube of kTaskEdge 2^k voxels holding every reach, its origin a multiple of
  // 128 so that every cube of the refinement is made of whole OpenVDB tiles (InsideCube).
  Cell origin;
  int32_t edge = kTaskEdge;
  for (int a = 0; a < 3; ++a) origin[static_cast<size_t>(a)] = floor_to(std::floor(lo[a]), 128);
  for (int a = 0; a < 3; ++a) {
    while (static_cast<double>(origin[static_cast<size_t>(a)]) + edge <= std::ceil(hi[a])) {
      if (edge >= (int32_t{1} << 30)) {
        throw InvalidInputError("the union's balls span more than 2^30 voxels at voxel size " + std::to_string(s.dx) +
                                "; use a coarser union grid");
      }
      edge *= 2;
    }
  }
  const int64_t per_side = edge / kTaskEdge;
  s.blocks_total = per_side * per_side * per_side;
  s.progress = &progress;

  std::vector<int32_t> all(balls.size());
  for (size_t n = 0; n < all.size(); ++n) all[n] = static_cast<int32_t>(n);
  if (!s.too_many) {
    tbb::task_group group;
    group.run([&] { refine_task(s, group, origin, edge, std::move(all)); });
    group.wait();
  }
  if (s.too_many) {
    throw InvalidInputError("the union's level set needs more than " + std::to_string(s.max_leaves) +
                            " leaves of 8^3 voxels or " + std::to_string(s.max_tiles) + " tiles at voxel size " +
                            std::to_string(s.dx) + "; use a coarser union grid");
  }
  // The order tasks finished in is the schedule's; sorting makes the output the grid's alone.
  std::vector<size_t> order(s.leaves_out.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  tbb::parallel_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return s.leaves_out[a].origin < s.leaves_out[b].origin; });
  band.leaves.reserve(order.size());
  for (size_t i : order) band.leaves.push_back(s.leaves_out[i]);
  band.inside = std::move(s.inside_out);
  tbb::parallel_sort(band.inside.begin(), band.inside.end());
  return band;
}

}  // namespace medial::detail
