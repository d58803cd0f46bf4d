// Two planners in two threads of one process give byte-identical trajectories to two
// sequential runs (run under ThreadSanitizer by `make sanitize`). Every CBC solve still forks
// the planner process (planner/deadline.cpp); here the fork happens while another thread runs.
#include <catch2/catch.hpp>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "planner/planner.h"
#include "planner/strategy.h"
#include "world/obstacle_boxes.h"
#include "planner/scene.h"

namespace {

// The trajectory's bytes: k, t and the nine doubles of every sample, exactly.
std::string bytes_of(const uavrhc::Trajectory& t) {
  std::string out;
  const auto put = [&out](const void* p, std::size_t n) {
    out.append(static_cast<const char*>(p), n);
  };
  put(&t.dt, sizeof t.dt);
  for (const auto& s : t.samples) {
    put(&s.k, sizeof s.k);
    put(&s.t, sizeof s.t);
    put(s.position.data(), 3 * sizeof(double));
    put(s.velocity.data(), 3 * sizeof(double));
    put(s.acceleration.data(), 3 * sizeof(double));
  }
  return out;
}

struct Job {
  std::string scene;
  int horizon;
};

std::string plan(const Job& job) {
  const uavrhc::Scene scene = uavrhc::load_scene(std::string(UAVRHC_SCENES_DIR) + "/" + job.scene);
  const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
  const uavrhc::RunResult r = uavrhc::run_strategy({"fixed", job.horizon}, scene, boxes);
  REQUIRE(r.reached);  // not vacuous: a real flight of many solves
  REQUIRE(r.trajectory.samples.size() > 10);
  return bytes_of(r.trajectory);
}

}  // namespace

TEST_CASE("two planners in two threads fly byte-identical trajectories to sequential runs",
          "[hardening][threads]") {
  const std::vector<Job> jobs = {{"paper_scene_one.json", 8}, {"paper_scene_one.json", 14}};
  std::vector<std::string> sequential;
  for (const Job& j : jobs) sequential.push_back(plan(j));
  REQUIRE(sequential[0] != sequential[1]);  // two different flights

  std::vector<std::string> threaded(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    threads.emplace_back([&, i] {
      // Catch2's assertions are not thread-safe: catch here, check in the main thread.
      try {
        const uavrhc::Scene scene =
            uavrhc::load_scene(std::string(UAVRHC_SCENES_DIR) + "/" + jobs[i].scene);
        const uavrhc::ObstacleSet boxes = uavrhc::extract_obstacles(scene);
        threaded[i] =
            bytes_of(uavrhc::run_strategy({"fixed", jobs[i].horizon}, scene, boxes).trajectory);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    INFO("job " << i);
    CHECK(errors[i].empty());
    CHECK(threaded[i] == sequential[i]);
  }
}
