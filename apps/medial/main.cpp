// `medial`: certified medial points of closed triangle meshes (docs/cli.md).
#include <CLI/CLI.hpp>

#include <iostream>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli_support.h"

namespace {

// The pipeline allocates and frees large buffers stage after stage (per-level voxel lists,
// per-batch evaluations, hits). glibc returns each to the kernel (mmap above a sliding
// threshold, trimming the heap's top), and every reuse then faults its pages in again: 7 %
// of a run on the three-hole torus at 256. Freed memory up to these sizes stays mapped
// for reuse instead. A process-wide choice, so the CLI makes it, never the library.
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  using namespace medial::cli;
  keep_freed_memory();
  CLI::App app{"medial: certified medial points and medial geometry of closed triangle meshes"};
  app.set_version_flag("--version", std::string("medial ") + MEDIAL_VERSION);
  app.require_subcommand(1);
  std::vector<Command> commands = {add_validate_command(app), add_points_command(app), add_spheres_command(app), add_curvature_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  for (const Command& command : commands) {
    if (command.app->parsed()) return run_guarded(command.run);
  }
  return kExitUsage;
}
