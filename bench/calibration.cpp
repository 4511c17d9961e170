// A fixed CPU workload, timed beside a benchmark in the same run so that its times can be
// quoted as ratios that survive a noisy, shared machine (docs/performance.md, "Ratios to a
// fixed workload"). Two threads each compute brute-force squared distances from 2,048
// points to the 2,048 vertices and edge midpoints of a fixed lattice sphere, with the same
// mix of loads, multiplies and square roots as the distance scans. Prints the wall seconds
// (the median of 3 rounds) and a checksum, so the work cannot be optimised away.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

struct P3 {
  double x, y, z;
};

double round_of_work(const std::vector<P3>& points, const std::vector<P3>& targets, size_t begin, size_t end) {
  double sum = 0.0;
  for (int repeat = 0; repeat < 24; ++repeat) {
    for (size_t i = begin; i < end; ++i) {
      double best = 1e300;
      for (const P3& t : targets) {
        const double dx = points[i].x - t.x, dy = points[i].y - t.y, dz = points[i].z - t.z;
        best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz + 1e-3 * repeat));
      }
      sum += best;
    }
  }
  return sum;
}

}  // namespace

int main() {
  std::vector<P3> points, targets;
  for (int i = 0; i < 2048; ++i) {
    const double t = (i + 0.5) / 2048.0, phi = 2.399963229728653 * i;  // golden-angle spiral
    const double z = 1.0 - 2.0 * t, r = std::sqrt(1.0 - z * z);
    targets.push_back({r * std::cos(phi), r * std::sin(phi), z});
    points.push_back({0.5 * r * std::cos(phi + 1.0), 0.5 * r * std::sin(phi + 1.0), 0.7 * z});
  }
  std::vector<double> rounds;
  double checksum = 0.0;
  for (int round = 0; round < 3; ++round) {
    const auto t0 = std::chrono::steady_clock::now();
    double a = 0.0, b = 0.0;
    std::thread worker([&] { a = round_of_work(points, targets, 0, points.size() / 2); });
    b = round_of_work(points, targets, points.size() / 2, points.size());
    worker.join();
    rounds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    checksum += a + b;
  }
  std::sort(rounds.begin(), rounds.end());
  std::printf("%.4f %.6f\n", rounds[1], checksum);
  return 0;
}
