// uavrhc-solver-worker: the CBC solver in its own process, started once by the planner
// library (planner/internal/cbc_worker_solver.cpp) and fed models over a pipe. Requests on
// fd 0, replies on fd 3 (fd 1 stays CBC's log). Not a user command.
//
// Test hook: UAVRHC_SOLVER_WORKER_TEST_KILL_AT=N makes the worker kill itself (SIGKILL) on
// receiving its N-th model, as a crash of CBC would end it.
#include <malloc.h>
#include <signal.h>

#include <cstdint>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string>

#include "planner/internal/cbc_in_process.h"
#include "planner/internal/milp_wire.h"
#include "world/internal/fd_io.h"

namespace {

using namespace uavrhc;

constexpr int kReplyFd = 3;
constexpr std::uint64_t kMaxRequestBytes = std::uint64_t{1} << 34;

void write_frame(internal::FrameKind kind, const std::string& bytes) {
  std::string out(1, static_cast<char>(kind));
  const std::uint64_t length = bytes.size();
  out.append(reinterpret_cast<const char*>(&length), sizeof length);
  out += bytes;
  if (!internal::write_all(kReplyFd, out)) std::_Exit(3);  // the planner is gone
}

}  // namespace

int main() {
  using internal::FrameKind;
  // glibc's defaults (blocks of 128 KiB and more mmapped, a free heap top over 128 KiB given
  // back) make a fresh process pay page faults and zeroed pages on every array CBC allocates
  // and frees in its node loop, until its dynamic thresholds have grown: scene one's `full`
  // took 0.36 s of CPU in a new worker and 0.20 s in one that had solved before
  // (`planner_bench --only solver`, "Cold start"). Fixed thresholds keep that memory.
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  mallopt(M_TRIM_THRESHOLD, 32 << 20);
  const char* kill_at_env = std::getenv("UAVRHC_SOLVER_WORKER_TEST_KILL_AT");
  const long kill_at = kill_at_env != nullptr ? std::strtol(kill_at_env, nullptr, 10) : 0;
  write_frame(FrameKind::kHello, internal::encode_hello());
  long received = 0;
  for (;;) {
    std::uint64_t length = 0;
    if (!internal::read_exactly(0, &length, sizeof length)) return 0;  // done
    if (length > kMaxRequestBytes) return 4;
    std::string request(static_cast<std::size_t>(length), '\0');
    if (!internal::read_exactly(0, request.data(), request.size())) return 4;
    if (++received == kill_at) ::raise(SIGKILL);
    MilpSolution result;
    try {
      MilpModel model;
      SolveOptions options;
      internal::decode_request(request, model, options);
      // CBC with several threads may report from two at once: one frame at a time.
      std::mutex writing;
      result = internal::solve_cbc_in_process(
          model, options,
          [&writing](const std::vector<double>& values, double objective, long nodes) {
            const std::lock_guard<std::mutex> lock(writing);
            write_frame(FrameKind::kIncumbent,
                        internal::encode_incumbent(values, objective, nodes));
          });
    } catch (const std::exception& e) {
      result = MilpSolution{};
      result.status = SolveStatus::kError;
      result.message = std::string("solver worker: ") + e.what();
    }
    write_frame(FrameKind::kResult, internal::encode_solution(result));
  }
}
