// `medial`: certified medial points of closed triangle meshes (docs/cli.md).
#include <CLI/CLI.hpp>

#include <iostream>
#include <vector>

#include "cli_support.h"

int main(int argc, char** argv) {
  using namespace medial::cli;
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
