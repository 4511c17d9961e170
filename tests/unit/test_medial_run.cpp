// run_medial's model-unit DistanceQuery, built on first use (MedialRun::query()).
#include "medial/pipeline/medial_run.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>

#include "medial/pipeline/load_mesh.h"

namespace medial {
namespace {

MedialRun spot_run() {
  auto loaded = std::make_shared<const LoadedMesh>(load_mesh(std::string(MEDIAL_SOURCE_DIR) + "/data/spot.obj"));
  MedialRunOptions options;
  options.points.resolution = 32;
  return run_medial(loaded, options);
}

TEST(MedialRun, TheModelQueryIsBuiltOnFirstUseOnce) {
  const MedialRun run = spot_run();
  EXPECT_EQ(run.query_s(), 0.0);  // a points run never needs it
  const DistanceQuery* first = nullptr;
  const DistanceQuery* second = nullptr;
  std::thread a([&] { first = &run.query(); });
  std::thread b([&] { second = &run.query(); });
  a.join();
  b.join();
  EXPECT_EQ(first, second);
  EXPECT_EQ(&run.query(), first);
  EXPECT_GT(run.query_s(), 0.0);
  // On the model-unit mesh: the loaded mesh's own coordinates, not the frame's.
  EXPECT_EQ(run.query().mesh().vertices, run.loaded->prepared.mesh.vertices);
  const ClosestPoint c = run.query().closest_point(run.result.points.position[0]);
  EXPECT_NEAR(c.distance, run.result.points.radius[0], 1e-9 * run.query().bbox().diagonal());
}

}  // namespace
}  // namespace medial
