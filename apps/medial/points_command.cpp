#include "cli_support.h"

namespace medial::cli {
Command add_points_command(CLI::App& parent) {
  Command command;
  command.app = parent.add_subcommand("points", "Certified medial points of a closed mesh");
  command.run = [] { return kExitInternal; };  // (in progress)
  return command;
}
}  // namespace medial::cli
