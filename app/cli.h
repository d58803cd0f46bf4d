#pragma once

namespace uavrhc::app {

/// The `uavrhc` program: parses the command line, runs the subcommand, returns the exit status
/// (0 success; 1 the run failed; 2 bad input or usage). A program that registers strategies of
/// its own (register_strategy()) before calling it has them in every subcommand.
int cli_main(int argc, char** argv);

}  // namespace uavrhc::app
