// ball_union_band against its oracle, OpenVDB's ParticlesToLevelSet: the same grid, voxel
// for voxel (values, active states, topology), on balls that overlap as medial balls do.
#include "reconstruct/ball_union_band.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "medial/errors.h"
#include "reconstruct/level_set.h"

namespace medial::detail {
namespace {

const double kHalfWidth = 3.0;

BallUnionBand band_of(const std::vector<Sphere>& balls, double h) {
  BallUnionBandOptions o;
  o.voxel_size = h;
  o.background = static_cast<float>(kHalfWidth * h);
  return ball_union_band(balls, o);
}

// Empty when ball_union_band's grid is the reference rasterizer's.
std::string difference_from_reference(const std::vector<Sphere>& balls, double h) {
  const LevelSetBackend& backend = level_set_backend();
  const auto ours = backend.union_of_balls(band_of(balls, h), h, kHalfWidth);
  int64_t dropped = 0;
  const auto reference = backend.particles_union_of_balls(balls, h, kHalfWidth, dropped);
  EXPECT_EQ(dropped, 0);
  EXPECT_GT(reference->active_voxels(), 0);
  return ours->difference(*reference);
}

// Balls of every size relative to the voxel, from below the half width (whose core is empty)
// to 40 voxels, scattered so that they overlap, nest and stand alone.
std::vector<Sphere> scattered_balls(int n, unsigned seed, double h) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-30.0 * h, 30.0 * h);
  std::uniform_real_distribution<double> log_r(std::log(0.6 * h), std::log(40.0 * h));
  std::vector<Sphere> balls;
  for (int i = 0; i < n; ++i) balls.push_back({{pos(rng), pos(rng), pos(rng)}, std::exp(log_r(rng))});
  return balls;
}

// Medial balls of a slab of half thickness t around a wavy sheet z = a sin(x) sin(y), a ball
// per half voxel: each band voxel is near the boundary of hundreds of balls, as on a real
// medial sheet (the case the cube tests must prune without losing the minimum).
std::vector<Sphere> sheet_balls(double h) {
  std::vector<Sphere> balls;
  const double t = 12.0 * h, a = 4.0 * h;
  for (double x = -20.0 * h; x <= 20.0 * h; x += 0.5 * h) {
    for (double y = -20.0 * h; y <= 20.0 * h; y += 0.5 * h) {
      const double z = a * std::sin(x / (6.0 * h)) * std::sin(y / (7.0 * h));
      balls.push_back({{x, y, z}, t * (1.0 + 0.1 * std::cos(x / (9.0 * h)))});
    }
  }
  return balls;
}

TEST(BallUnionBand, EqualsParticlesToLevelSetOnScatteredBalls) {
  for (unsigned seed : {1u, 2u, 3u}) {
    EXPECT_EQ(difference_from_reference(scattered_balls(200, seed, 0.05), 0.05), "") << "seed " << seed;
  }
}

TEST(BallUnionBand, EqualsParticlesToLevelSetOnAMedialSheet) {
  EXPECT_EQ(difference_from_reference(sheet_balls(0.1), 0.1), "");
}

// Centres and radii on the voxel lattice: every tie of the voxel tests (|c - P|^2 equal to
// (R - w)^2 or (R + w)^2, and voxels at a centre) is met.
TEST(BallUnionBand, EqualsParticlesToLevelSetOnLatticeTies) {
  const double h = 0.25;
  std::vector<Sphere> balls;
  for (int i = 0; i < 6; ++i) {
    balls.push_back({{i * 3.0 * h, -i * 2.0 * h, i * h}, (2.0 + i) * h});
    balls.push_back({{-i * 4.0 * h, i * h, 0.0}, 0.5 * (i + 1) * h});
  }
  balls.push_back({{0.0, 0.0, 0.0}, kHalfWidth * h});
  EXPECT_EQ(difference_from_reference(balls, h), "");
}

// A ball holding an aligned cube of 128^3 voxels: inside tiles at both of OpenVDB's levels.
TEST(BallUnionBand, EqualsParticlesToLevelSetWithLargeInsideTiles) {
  const double h = 0.01;
  const std::vector<Sphere> balls = {{{64.0 * h, 64.0 * h, 64.0 * h}, 150.0 * h}, {{2.0, 0.6, 0.6}, 0.5}};
  bool large = false;
  for (const InsideCube& cube : band_of(balls, h).inside) large = large || cube.edge >= 128;
  EXPECT_TRUE(large);
  EXPECT_EQ(difference_from_reference(balls, h), "");
}

TEST(BallUnionBand, DoesNotDependOnThreads) {
  const std::vector<Sphere> balls = sheet_balls(0.1);
  const BallUnionBand parallel = band_of(balls, 0.1);
  BallUnionBand serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = band_of(balls, 0.1);
  }
  ASSERT_EQ(parallel.leaves.size(), serial.leaves.size());
  for (size_t i = 0; i < parallel.leaves.size(); ++i) {
    EXPECT_EQ(parallel.leaves[i].origin, serial.leaves[i].origin);
    EXPECT_EQ(parallel.leaves[i].value, serial.leaves[i].value);
    EXPECT_EQ(parallel.leaves[i].active, serial.leaves[i].active);
  }
  EXPECT_EQ(parallel.inside, serial.inside);
  EXPECT_GT(parallel.inside.size(), 0u);
}

TEST(BallUnionBand, RefusesABandOverItsLeafLimit) {
  BallUnionBandOptions o;
  o.voxel_size = 0.01;
  o.background = static_cast<float>(kHalfWidth * o.voxel_size);
  o.max_leaves = 100;  // a ball of 100 voxels needs about 3,000
  EXPECT_THROW(ball_union_band({{Vec3{0, 0, 0}, 1.0}}, o), InvalidInputError);
  o.max_leaves = 10000;
  const BallUnionBand band = ball_union_band({{Vec3{0, 0, 0}, 1.0}}, o);
  EXPECT_GT(band.leaves.size(), 1000u);
  o.max_tiles = 100;  // and about 600 tiles of 8^3 inside
  EXPECT_THROW(ball_union_band({{Vec3{0, 0, 0}, 1.0}}, o), InvalidInputError);
}

}  // namespace
}  // namespace medial::detail
