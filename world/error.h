#pragma once

#include <stdexcept>

namespace uavrhc {

/// The one exception type of the project: misuse and bad input (a scene file, a mesh, a
/// trajectory file, a command-line value). The message names the file, the field and what
/// was expected. Expected outcomes (a goal not reached, an infeasible MILP, a collision) are
/// values, never exceptions.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The solver itself failed (crashed, aborted, returned garbage): not bad input. The program
/// reports it as a failed run (exit 1).
class SolverFailure : public Error {
 public:
  using Error::Error;
};

}  // namespace uavrhc
