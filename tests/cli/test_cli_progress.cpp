// --progress and --help (docs/cli.md, "Progress"): JSON lines a machine can read, with each
// stage's last step, the union by balls, nothing with --quiet or --progress none; --help with
// its groups and the exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/mesh_files.h"

namespace medial {
namespace {

using test::cli;
using test::CliRun;
using test::shell_quote;

std::string spot() { return shell_quote(std::string(MEDIAL_SOURCE_DIR) + "/data/spot.obj"); }

std::filesystem::path temp_dir(const char* name) {
  auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ProgressCli, JsonLinesEndEveryStageAndCountTheUnionByBlocks) {
  const auto dir = temp_dir("medial_progress_json");
  const CliRun run = cli("spheres " + spot() + " --resolution 48 --progress json -o " +
                         shell_quote((dir / "s.txt").string()) + " --report " + shell_quote((dir / "r.json").string()));
  ASSERT_EQ(run.code, 0) << run.err;
  std::istringstream lines(run.err);
  std::string line;
  std::map<std::string, std::pair<int64_t, int64_t>> last;  // stage -> its last (done, total)
  double elapsed = 0.0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '{') continue;  // notes
    const nlohmann::json j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.contains("stage") && j.contains("fraction") && j.contains("eta_s")) << line;
    const int64_t done = j["done"], total = j["total"];
    EXPECT_GE(done, 0);
    EXPECT_LE(done, total);
    EXPECT_GE(j["elapsed_s"].get<double>(), elapsed);  // one clock, never backwards
    elapsed = j["elapsed_s"];
    last[j["stage"]] = {done, total};
  }
  ASSERT_TRUE(last.count("union of spheres (blocks)")) << run.err;
  for (const auto& [stage, counts] : last) EXPECT_EQ(counts.first, counts.second) << stage;
  EXPECT_GT(last["union of spheres (blocks)"].second, 0);
}

TEST(ProgressCli, QuietAndNoneWriteNoProgress) {
  const auto dir = temp_dir("medial_progress_none");
  for (const std::string flags : {"--progress json -q", "--progress none"}) {
    const CliRun run = cli("points " + spot() + " --resolution 32 " + flags + " -o " + shell_quote((dir / "p.ply").string()));
    ASSERT_EQ(run.code, 0) << run.err;
    EXPECT_EQ(run.err.find("\"stage\""), std::string::npos) << flags;
  }
  EXPECT_EQ(cli("points " + spot() + " --progress xml -o " + shell_quote((dir / "p.ply").string())).code, 1);
}

TEST(HelpCli, InputAndOutputFirstTuningKnobsLastExitCodesBelow) {
  for (const char* command : {"points", "spheres", "curvature"}) {
    const CliRun run = cli(std::string(command) + " --help");
    ASSERT_EQ(run.code, 0);
    const size_t io = run.out.find("Input and output:"), common = run.out.find("Options:"),
                 advanced = run.out.find("Advanced:"), codes = run.out.find("Exit codes:");
    ASSERT_NE(io, std::string::npos) << command;
    EXPECT_LT(io, run.out.find("-o,--output")) << command;
    EXPECT_LT(run.out.find("-o,--output"), common) << command;
    EXPECT_LT(common, run.out.find("--resolution")) << command;
    EXPECT_LT(advanced, run.out.find("--samples-per-sphere")) << command;
    EXPECT_LT(common, advanced) << command;
    EXPECT_LT(advanced, codes) << command;
  }
}

}  // namespace
}  // namespace medial
