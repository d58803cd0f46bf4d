// A uavrhc program with one more strategy, defined only here and registered through the
// strategy table (issue 31): no line of the app names it. The strategy flies Algorithm 1 with
// N = 7 and says so in its label. Built as tests/app/with_test_strategy/uavrhc, so that a sweep
// planned by it runs it too.
#include <memory>
#include <optional>

#include "app/cli.h"
#include "planner/internal/flight.h"
#include "planner/strategy.h"

namespace {

class SevenSteps final : public uavrhc::Strategy {
 public:
  std::optional<int> fixed_horizon() const override { return 7; }

 private:
  void fly(Flight& f) const override {
    f.result.horizon = 7;
    f.fly(7, [](int, int, const uavrhc::HorizonSolve&) { return 7; });
  }
};

}  // namespace

int main(int argc, char** argv) {
  uavrhc::StrategyInfo row;
  row.name = "seven";
  row.label = "Seven (N = {N})";
  row.compare_order = 5;
  row.make = [](int) { return std::make_unique<SevenSteps>(); };
  uavrhc::register_strategy(std::move(row));
  return uavrhc::app::cli_main(argc, argv);
}
