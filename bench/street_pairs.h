#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "planner/scene.h"
#include "world/obstacle_boxes.h"

namespace uavrhc::bench {

/// The street benches' independent reference: a 26-connected grid of cell centres (offset half a
/// cell from the planner's lattice points), a cell free when its centre is outside every
/// inflated box shrunk by one cell (so that the slots between touching inflated boxes, where the
/// vehicle's centre may fly at exactly its clearance, stay open: the reference errs short, not
/// long), a move allowed when every cell of the block it spans is free; breadth-first in king
/// moves (the inf-norm: with per-axis limits a diagonal is as fast as an axis). Written apart
/// from planner/cost_to_go.cpp.
class ReferenceGrid {
 public:
  ReferenceGrid(const Scene& scene, const ObstacleSet& obstacles, double cell);

  /// The cell of p (clamped to the grid) in `c`; whether it is free.
  bool cell_of(const Eigen::Vector3d& p, int* c) const;
  /// Hops from the goal's cell to every cell (-1: unreached).
  std::vector<int> hops_from(const Eigen::Vector3d& goal) const;
  /// Inf-norm length from p to the goal: the straight bits to and from the cell centres plus
  /// the king moves; nullopt when unreached.
  std::optional<double> length(const std::vector<int>& hops, const Eigen::Vector3d& p,
                               const Eigen::Vector3d& goal) const;

 private:
  int index(int i, int j, int k) const { return (k * n_[1] + j) * n_[0] + i; }
  Eigen::Vector3d centre(const int* c) const;
  bool block_free(int i, int j, int k, int di, int dj, int dk) const;

  double h_;
  Eigen::Vector3d origin_;
  int n_[3];
  std::vector<unsigned char> free_;
};

/// About 3 million cells over the map: 0.5 m on Delft and Fuerth, 1.25 m on Den Haag.
double reference_cell(const Scene& scene);

/// Time of a rest-to-rest flight of inf-norm length L at v_max and a_max, in steps (not
/// rounded): the grid reference M_ref of a path of that length (a lower bound: it ignores turns).
double reference_steps(double length, const Vehicle& v, double dt);

/// A start/goal pair at street level and its references.
struct StreetPair {
  Eigen::Vector3d start, goal;
  double m_ref = 0.0;        ///< the grid's path at the limits, steps
  std::optional<int> m_kin;  ///< KinoReference's fewest steps (nullopt: none found)
};

/// Up to `count` pairs drawn with a fixed seed (std::mt19937(7)) from the points at the scene's
/// start altitude that are free, 0.5 m clear of every inflated box of every set in `sets`, at
/// least 60 % of the map's x-y diagonal apart, and connected in the grid of the first set; each
/// with its references against the first set. `note` gets a line when fewer are found.
std::vector<StreetPair> draw_street_pairs(const Scene& scene,
                                          const std::vector<const ObstacleSet*>& sets, int count,
                                          std::string* note);

/// The references of `pair` against `obstacles` (another cover of the same tile).
StreetPair with_references(StreetPair pair, const Scene& scene, const ObstacleSet& obstacles);

/// The pair in a flight's record of bench.json: start, goal, m_ref, m_kin (null: none).
nlohmann::json pair_json(const StreetPair& pair);

}  // namespace uavrhc::bench
