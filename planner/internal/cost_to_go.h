#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <utility>
#include <vector>

#include "planner/scene.h"

namespace uavrhc {

/// The cost-to-go of issue 10 (Bellingham, Richards & How, ACC 2002): shortest-path distances
/// to the goal through the free space around the inflated boxes, used as the terminal cost of
/// the horizon problem so that it never rewards a point behind a wall.
///
/// The graph is a 26-connected lattice over the map (cell `cell()` m). A lattice point is a
/// node when it is outside every box; two neighbouring nodes are joined when the axis-aligned
/// bounding box of the two points lies outside one face of every box, the same "both ends
/// outside the same face" test the MILP uses for segments (for a turned box the whole element
/// outside one face: stricter than its two ends), so every edge is a clear segment the MILP
/// accepts. Edge lengths are in
/// the metric the vehicle's limits make cheapest: with per-axis (`inf`) limits the time to cover
/// d at full speed is |d|_inf / v_max, diagonals are as fast as axes, and on a 26-connected
/// lattice the Chebyshev distance is exactly the number of king moves times the cell, so free
/// space is measured without lattice error; with `poly` limits the 2-norm (edges h, h sqrt 2,
/// h sqrt 3; the lattice then overestimates by at most 8 %). Distances are built once per scene,
/// rooted at the goal (breadth-first for `inf`, Dijkstra for `poly`).
///
/// Waypoint nodes: the corners of the boxes (their vertical edges also at the start's and the
/// goal's altitude), a coarser sub-lattice and the goal, each with its cost-to-go, are what a
/// horizon's terminal state is tied to (candidates()).
///
/// Non-copyable (it holds the lattice); movable.
class CostToGo {
 public:
  struct Node {
    Eigen::Vector3d position;
    double cost = 0.0;  ///< to the goal, m in the metric
  };

  struct Stats {
    int lattice_points = 0;
    int free_points = 0;
    int reached_points = 0;  ///< free points with a path to the goal
    long edges = 0;          ///< undirected free edges
    int waypoints = 0;
    double cell_m = 0.0;
    double build_s = 0.0;
  };

  /// @param boxes the boxes the planner avoids (inflated), as `avoidance_boxes` gives them.
  /// @param cell_m lattice cell; 0 chooses 1 m, coarser for maps over 4 million points.
  CostToGo(const Scene& scene, std::vector<TurnedBox> boxes, double cell_m = 0.0);
  CostToGo(const CostToGo&) = delete;
  CostToGo& operator=(const CostToGo&) = delete;
  CostToGo(CostToGo&&) = default;
  CostToGo& operator=(CostToGo&&) = default;

  /// The metric's length of d.
  double metric(const Eigen::Vector3d& d) const;
  /// The metric as facet normals: metric(d) >= max_f n_f . d, with equality for `inf`.
  const std::vector<Eigen::Vector3d>& metric_normals() const { return normals_; }

  /// Both points outside the same face of every box: the segment between them is clear.
  bool sees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  /// Cost-to-go of any point: the least metric(p - q) + cost(q) over the lattice points q of
  /// the cells around p that p sees. nullopt when p sees none with a path (walled in).
  std::optional<double> cost_from(const Eigen::Vector3d& p) const;

  /// A clear polyline from p to the goal (p first, the goal last); empty when cost_from(p)
  /// has no value.
  std::vector<Eigen::Vector3d> path_from(const Eigen::Vector3d& p) const;

  /// The path with every point dropped that its predecessor's sight line passes (sees()):
  /// fewer, longer clear segments, for the time at the limits and for MIP starts.
  std::vector<Eigen::Vector3d> shortcut(const std::vector<Eigen::Vector3d>& path) const;

  /// Waypoint nodes with a finite cost whose position lies in `region`.
  std::vector<int> waypoints_in(const Eigen::AlignedBox3d& region) const;
  const Node& waypoint(int i) const { return waypoints_[static_cast<std::size_t>(i)]; }
  /// Nodes on the vertical edges of the boxes that meet `region`, at altitude z (where the
  /// edge spans it), with their cost-to-go: a horizon's terminal state at that altitude can
  /// round a corner without a detour to the static corner levels.
  std::vector<Node> edge_nodes(const Eigen::AlignedBox3d& region, double z) const;
  /// Nodes on the top edges of the boxes that meet `region`, nearest to `from` along each edge,
  /// with their cost-to-go: the way over a low building from where the vehicle is.
  std::vector<Node> top_edge_nodes(const Eigen::AlignedBox3d& region,
                                   const Eigen::Vector3d& from) const;
  /// Nodes on the lattice's shortest path from p (the path_from() points after p) that p sees,
  /// in `region`: the farthest of the first run in sight, and the one halfway to it. They keep
  /// the next stretch of the path among a horizon's candidates where no waypoint lies on it
  /// (over a roof whose top is above the 5 m sub-lattice's level, or on a diagonal that no
  /// corner is on: with `inf_l1` a detour by a corner costs more than standing still).
  std::vector<Node> path_nodes_in_sight(const Eigen::Vector3d& p,
                                        const Eigen::AlignedBox3d& region) const;
  int goal_waypoint() const { return 0; }

  const Stats& stats() const { return stats_; }
  const std::vector<TurnedBox>& boxes() const { return boxes_; }

 private:
  int point_index(int i, int j, int k) const { return (k * ny_ + j) * nx_ + i; }
  Eigen::Vector3d point(int index) const;
  bool element_blocked(int i, int j, int k, int type) const;
  bool edge_free(int i, int j, int k, int di, int dj, int dk) const;
  void rasterise();
  void rasterise_turned(const TurnedBox& box);
  void build_index();
  // The index cell (column, row) of an x or a y, clamped to the map.
  int cell_x(double x) const;
  int cell_y(double y) const;
  // The distances to the goal, in phases: the lattice points the goal sees, the moves, and
  // Dijkstra (a first-in first-out queue when every move costs one cell, buckets otherwise);
  // each search returns the edges it relaxed.
  void search(const Eigen::Vector3d& goal);
  struct Move;
  std::vector<std::pair<int, double>> goal_seeds(const Eigen::Vector3d& goal) const;
  std::vector<Move> lattice_moves() const;
  template <typename Visit>
  void visit_neighbours(int idx, const std::vector<Move>& moves, Visit&& visit) const;
  long search_unit_moves(std::vector<std::pair<int, double>> seeds, const std::vector<Move>& moves);
  long search_buckets(const std::vector<std::pair<int, double>>& seeds,
                      const std::vector<Move>& moves);
  std::optional<std::pair<int, double>> best_lattice_link(const Eigen::Vector3d& p) const;
  void add_waypoints(const Scene& scene);
  std::vector<int> boxes_meeting(const Eigen::AlignedBox3d& region) const;
  // p is in no face's outside of some box (within the sight rule's tolerance).
  bool inside_box(const Eigen::Vector3d& p) const;

  std::vector<TurnedBox> boxes_;
  Eigen::AlignedBox3d map_;
  bool chebyshev_ = true;
  bool manhattan_ = false;
  double blend_ = 0.0;  ///< e of inf_l1 (0: another metric)
  std::vector<Eigen::Vector3d> normals_;
  double h_ = 1.0;
  Eigen::Vector3d origin_;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  // Per lattice point, bit t (t = 0..7, bit j of t: the element spans the interval from this
  // point along axis j) set when that element meets a box's interior.
  std::vector<unsigned char> blocked_;
  std::vector<float> cost_;  // to the goal; infinity where unreached
  std::vector<int> parent_;  // next point toward the goal; -1 at a seed or unreached
  Eigen::Vector3d goal_;
  // Box indexes over x-y: cells of index_cell_ m, box ids per cell; each box is in one of
  // them (sees() looks turned boxes up over a wider region than axis-aligned ones).
  double index_cell_ = 20.0;
  int ix_ = 0, iy_ = 0;
  std::vector<std::vector<int>> aligned_index_;
  std::vector<std::vector<int>> turned_index_;
  std::vector<Node> waypoints_;
  // Waypoints bucketed over x-y like the box index.
  std::vector<std::vector<int>> waypoint_index_;
  Stats stats_;
};

}  // namespace uavrhc
