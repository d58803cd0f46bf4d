// libFuzzer harness: uavrhc-ompl's command line (app/ompl_args.cpp, the parser the program
// uses; OMPL itself is not linked): the input split at NUL bytes into arguments. Any exception
// other than CLI11's parse errors and uavrhc::Error is a finding, and so is an accepted command
// line whose --time or --seed lies outside its documented range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "app/names.h"
#include "app/ompl_args.h"
#include "app/sweep.h"
#include "world/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"uavrhc-ompl"};
  std::string current;
  for (std::size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  args.push_back(current);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  CLI::App cli{"uavrhc-ompl"};
  uavrhc::app::OmplArgs parsed;
  uavrhc::app::add_ompl_options(&cli, &parsed);
  try {
    cli.parse(static_cast<int>(argv.size()), argv.data());
    uavrhc::app::require_utf8_arguments(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::Error&) {
    return 0;
  } catch (const uavrhc::Error&) {
    return 0;
  }
  const bool time_ok = std::isfinite(parsed.time_s) && parsed.time_s >= uavrhc::app::kMinOmplTime &&
                       parsed.time_s <= uavrhc::app::kMaxOmplTime;
  const bool seed_ok = parsed.seed >= 1 && parsed.seed <= uavrhc::app::kMaxOmplSeed;
  if (!time_ok || !seed_ok) __builtin_trap();
  return 0;
}
