// Skips that ctest sees (Catch2 v2.13 has no SKIP): a test case that cannot run calls
// uavrhc::test::skip(reason) and returns; when every test case a run of the binary selected
// skipped, the binary exits with kSkipReturnCode, which uavrhc_add_test declares to ctest as
// SKIP_RETURN_CODE (ctest runs one case per process, so a skipped case shows as skipped).
// With UAVRHC_REQUIRE_DATA=1 in the environment (.ci/run sets it: CI has ../shared) a skip is
// a failure instead.
#pragma once

#include <string>

namespace uavrhc::test {

/// Exit status of a test binary whose selected test cases all skipped.
constexpr int kSkipReturnCode = 77;

/// Marks the running test case skipped, printing `reason`; returns true (`if (skip(..))
/// return;`). Under UAVRHC_REQUIRE_DATA=1 it fails the test case instead.
bool skip(const std::string& reason);

/// For a test case that still checks something without the data: prints `reason`, and fails
/// under UAVRHC_REQUIRE_DATA=1.
void note_partial(const std::string& reason);

}  // namespace uavrhc::test
