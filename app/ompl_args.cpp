#include "app/ompl_args.h"

#include <iterator>
#include <vector>

#include "app/cli_checks.h"
#include "app/sweep.h"

namespace uavrhc::app {

void add_ompl_options(CLI::App* cli, OmplArgs* args) {
  const std::vector<std::string> names(std::begin(kOmplPlanners), std::end(kOmplPlanners));
  cli->add_option("SCENE", args->scene_file, "scene file (JSON)")->required();
  cli->add_option("--planner", args->planner, "OMPL planner")->check(CLI::IsMember(names));
  cli->add_option("--time", args->time_s, "planning time, s")
      ->check(number_in(kMinOmplTime, kMaxOmplTime));
  // OMPL 1.5.2 keeps 32 bits of the seed and takes 0 as 1: the seeds it tells apart.
  cli->add_option("--seed", args->seed, "OMPL's RNG seed")->transform(unsigned_in(1, kMaxOmplSeed));
  cli->add_option("--patch", args->patch, "JSON merge patch (RFC 7386) applied to the scene first");
  cli->add_option("--out", args->out, "output folder")->required();
  cli->add_flag("--quiet", args->quiet, "print nothing on success");
  cli->add_flag("--verbose", args->verbose, "OMPL's log");
}

}  // namespace uavrhc::app
