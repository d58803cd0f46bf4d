// `uavrhc sweep run DIR`: snakemake over the plan (local cores or Slurm), then collect.
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/sweep.h"
#include "world/error.h"

extern char** environ;

namespace fs = std::filesystem;

namespace uavrhc::app {

int sweep_run(const fs::path& dir, int cores, const std::optional<std::string>& slurm, int jobs,
              const fs::path& snakefile, bool no_render, bool quiet) {
  if (!fs::exists(dir / "runs.json")) {
    throw Error(fmt::format("{}: not found (run `uavrhc sweep plan SPEC --out {}` first)",
                            (dir / "runs.json").string(), dir.string()));
  }
  if (!fs::exists(snakefile)) {
    throw Error(fmt::format("--snakefile: {} not found", snakefile.string()));
  }
  const fs::path abs = fs::absolute(dir);
  std::vector<std::string> args = {
      "snakemake",           "--snakefile",  fs::absolute(snakefile).string(),
      "--directory",         abs.string(),   "--config",
      "out=" + abs.string(), "--cores",      std::to_string(cores),
      "--rerun-incomplete",  "--keep-going", "--nocolor"};
  if (slurm) {
    fs::create_directories(abs / "logs");
    // Snakemake 7.21's generic cluster mode (its --slurm executor needs Slurm's accounting).
    args.insert(
        args.end(),
        {"--cluster",
         fmt::format("sbatch --parsable --cpus-per-task=1 --job-name=uavrhc-sweep "
                     "--output={}/logs/slurm-%j.out {}",
                     abs.string(), *slurm),
         "--cluster-cancel", "scancel", "--jobs", std::to_string(jobs), "--latency-wait", "30"});
  }
  if (quiet) args.push_back("--quiet");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "snakemake", nullptr, nullptr, argv.data(), environ) != 0) {
    throw Error("snakemake: not found on PATH (Debian: apt-get install snakemake)");
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (rc != 0) {
    std::cerr << fmt::format("uavrhc: snakemake exited with {}; collecting what is done\n", rc);
  }
  const int collected = sweep_collect(dir, no_render, quiet);
  return rc != 0 ? 1 : collected;
}

}  // namespace uavrhc::app
