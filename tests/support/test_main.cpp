// The Catch2 main of every test binary: Catch2's own, plus the skip protocol of skip.h.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "skip.h"

namespace {

int g_cases_run = 0;
int g_cases_skipped = 0;
bool g_current_skipped = false;

bool data_required() {
  const char* v = std::getenv("UAVRHC_REQUIRE_DATA");
  return v != nullptr && std::string(v) == "1";
}

struct SkipListener : Catch::TestEventListenerBase {
  using TestEventListenerBase::TestEventListenerBase;
  void testCaseStarting(const Catch::TestCaseInfo& info) override {
    TestEventListenerBase::testCaseStarting(info);
    g_current_skipped = false;
  }
  void testCaseEnded(const Catch::TestCaseStats& stats) override {
    TestEventListenerBase::testCaseEnded(stats);
    ++g_cases_run;
    if (g_current_skipped) ++g_cases_skipped;
  }
};

}  // namespace

CATCH_REGISTER_LISTENER(SkipListener)

namespace uavrhc::test {

bool skip(const std::string& reason) {
  if (data_required()) FAIL("cannot run (UAVRHC_REQUIRE_DATA=1): " << reason);
  WARN("SKIPPED: " << reason);
  g_current_skipped = true;
  return true;
}

void note_partial(const std::string& reason) {
  if (data_required()) FAIL("cannot run in full (UAVRHC_REQUIRE_DATA=1): " << reason);
  WARN("partly skipped: " << reason);
}

}  // namespace uavrhc::test

int main(int argc, char* argv[]) {
  Catch::Session session;
  if (const int bad = session.applyCommandLine(argc, argv); bad != 0) return bad;
  const Catch::ConfigData& c = session.configData();
  const bool listing = c.listTests || c.listTestNamesOnly || c.listTags || c.listReporters;
  const int failures = session.run();
  // A filter that matches no case (a name ctest split at a ';', a renamed case) ran nothing:
  // that is a failure, never a pass.
  if (!listing && !c.showHelp && !c.libIdentify && g_cases_run == 0) {
    std::fprintf(stderr, "no test case matched the filter: nothing ran\n");
    return 1;
  }
  if (failures == 0 && g_cases_run > 0 && g_cases_skipped == g_cases_run) {
    return uavrhc::test::kSkipReturnCode;
  }
  return failures;
}
