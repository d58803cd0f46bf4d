#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner/milp_model.h"
#include "planner/milp_solver.h"

namespace uavrhc::internal {

/// The solver worker's protocol: a compact binary encoding of models, options and solutions
/// (native byte order and doubles: both ends are the same build on the same machine; the
/// worker's hello carries kWireVersion).
///
/// Planner -> worker: frames of a u64 length then that many bytes (a solve request).
/// Worker -> planner: frames of a u8 kind, a u64 length, the bytes.
constexpr std::uint32_t kWireVersion = 1;
enum class FrameKind : std::uint8_t { kHello = 'H', kIncumbent = 'I', kResult = 'R' };

/// A frame that does not decode (truncated, counts past its end).
class WireError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string encode_request(const MilpModel& model, const SolveOptions& options);
/// @throws WireError
void decode_request(const std::string& bytes, MilpModel& model, SolveOptions& options);

std::string encode_solution(const MilpSolution& s);
/// @throws WireError
MilpSolution decode_solution(const std::string& bytes);

/// An incumbent: objective, nodes so far, values.
std::string encode_incumbent(const std::vector<double>& values, double objective, long nodes);
/// @throws WireError
void decode_incumbent(const std::string& bytes, std::vector<double>& values, double& objective,
                      long& nodes);

std::string encode_hello();
/// @throws WireError (also for another version)
void decode_hello(const std::string& bytes);

}  // namespace uavrhc::internal
