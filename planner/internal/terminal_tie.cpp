// The terminal tie of the cost-to-go formulation (TerminalTarget): node binaries, the stage
// and terminal estimate rows and the visibility boxes (step N + 1) of P(k, N).
#include <algorithm>
#include <cmath>
#include <string>

#include "planner/internal/box_faces.h"
#include "planner/internal/horizon_problem.h"
#include "world/error.h"

namespace uavrhc {

namespace {

// Whether `box` can hide a node from p_N: some node is cleared by no face that every
// reachable p_N (`here`) holds. Sight is by a face only (not by step_clear()'s world axes):
// the next problem's p_N region is not inside this one's, and the shifted plan's end must see
// its node there too.
bool can_hide_a_node(const TerminalTarget& t, const Eigen::AlignedBox3d& here,
                     const TurnedBox& box) {
  for (std::size_t q = 0; q < t.nodes.size(); ++q) {
    bool clear = false;
    for (int f = 0; f < 6 && !clear; ++f) {
      clear = overshoot(here, box, f) <= 0.0 && face_holds(t.nodes[q], box, f, kGeomTol);
    }
    if (!clear) return true;
  }
  return false;
}

// The nodes that face f of `box` does not clear.
std::vector<int> nodes_off_face(const TerminalTarget& t, const TurnedBox& box, int f) {
  std::vector<int> out;
  for (std::size_t q = 0; q < t.nodes.size(); ++q) {
    if (!face_holds(t.nodes[q], box, f, kGeomTol)) out.push_back(static_cast<int>(q));
  }
  return out;
}

}  // namespace

void HorizonProblem::add_terminal_tie(const Scene& scene,
                                      const std::vector<Eigen::AlignedBox3d>& reach,
                                      const PairSet* only, bool remove_faces, bool tight_m) {
  const TerminalTarget& t = *target_;
  const std::size_t nodes = t.nodes.size();
  if (nodes == 0 || t.costs.size() != nodes || t.normals.empty()) {
    throw Error("horizon problem: the terminal target needs nodes, their costs and normals");
  }
  add_node_columns(scene.planner.weights);
  add_estimate_rows(scene.planner.weights);
  // Visibility: p_N and the chosen node outside one face of every box.
  const Eigen::AlignedBox3d& here = reach[static_cast<std::size_t>(horizon_)];
  for (std::size_t o = 0; o < boxes_.size(); ++o) {
    add_visibility(static_cast<int>(o), here, only, remove_faces, tight_m);
  }
}

void HorizonProblem::add_node_columns(const CostWeights& w) {
  const TerminalTarget& t = *target_;
  const std::size_t nodes = t.nodes.size();
  // Every position's estimate includes the node's cost-to-go: n - 1 stages and the terminal.
  const double node_weight = w.a * (horizon_ - 1) + w.c;
  for (std::size_t q = 0; q < nodes; ++q) {
    node_columns_.push_back(model_.add_binary("l_" + std::to_string(q), node_weight * t.costs[q]));
  }
  model_.add_row("l_sum", node_columns_, std::vector<double>(nodes, 1.0), MilpModel::Sense::kEq,
                 1.0);
}

void HorizonProblem::add_estimate_rows(const CostWeights& w) {
  const TerminalTarget& t = *target_;
  const int n = horizon_;
  // d_i >= normal . (p_i - sum_q l_q node_q) for every normal: d_i >= metric(p_i - node).
  for (int i = 1; i <= n; ++i) {
    const int d =
        model_.add_column("d_" + std::to_string(i), 0.0, MilpModel::kInf, i < n ? w.a : w.c);
    for (std::size_t f = 0; f < t.normals.size(); ++f) {
      const Eigen::Vector3d& nf = t.normals[f];
      std::vector<std::pair<int, double>> qs, cols;
      for (int j = 0; j < 3; ++j) {
        if (std::abs(nf[j]) > 1e-15) qs.emplace_back(p_q_[3 * (i - 1) + j], nf[j]);
      }
      for (std::size_t q = 0; q < t.nodes.size(); ++q) {
        const double c = nf.dot(t.nodes[q]);
        if (c != 0.0) cols.emplace_back(node_columns_[q], -c);
      }
      cols.emplace_back(d, -1.0);
      add_row("d_" + std::to_string(i) + "_" + std::to_string(f), qs, cols, MilpModel::Sense::kLe,
              0.0);
    }
  }
}

void HorizonProblem::add_visibility(int o, const Eigen::AlignedBox3d& here, const PairSet* only,
                                    bool remove_faces, bool tight_m) {
  const int n = horizon_;
  const TurnedBox& box = boxes_[static_cast<std::size_t>(o)];
  if (!can_hide_a_node(*target_, here, box)) return;
  BoxStep bs;
  bs.box = o;
  bs.step = n + 1;
  for (int f = 0; f < 6; ++f) {
    if (face_usable(here, box, f) || !remove_faces) bs.faces.push_back(f);
  }
  if (bs.faces.empty()) {
    trivially_infeasible_ = true;
    return;
  }
  if (only != nullptr && !only->contains(bs.box, n + 1)) {
    deferred_visibility_.push_back(bs);
    return;
  }
  if (bs.faces.size() == 1) {
    add_forced_visibility(o, bs.faces.front());
  } else {
    add_visibility_choice(o, here, tight_m, bs);
  }
  visibility_.push_back(bs);
}

void HorizonProblem::add_forced_visibility(int o, int f) {
  const TurnedBox& box = boxes_[static_cast<std::size_t>(o)];
  add_face_bound("c_" + std::to_string(o) + "_" + std::to_string(f), box, f, horizon_);
  for (int q : nodes_off_face(*target_, box, f))
    model_.column(node_columns_[static_cast<std::size_t>(q)]).upper = 0.0;
}

void HorizonProblem::add_visibility_choice(int o, const Eigen::AlignedBox3d& here, bool tight_m,
                                           BoxStep& bs) {
  const TurnedBox& box = boxes_[static_cast<std::size_t>(o)];
  const std::string tag = std::to_string(o);
  std::vector<int> sum_cols;
  for (int f : bs.faces) {
    const int b = model_.add_binary("c_" + tag + "_" + std::to_string(f));
    bs.binaries.push_back(b);
    sum_cols.push_back(b);
    const double over = overshoot(here, box, f);
    if (over > 0.0) {
      const double big_m = tight_m ? over + kBigMSlack : kBaselineBigM;
      add_face_row("c_" + tag + "_" + std::to_string(f), box, f, horizon_, b, big_m);
    }
    const std::vector<int> bad = nodes_off_face(*target_, box, f);
    if (!bad.empty()) {
      std::vector<int> cols;
      std::vector<double> coefs;
      for (int q : bad) {
        cols.push_back(node_columns_[static_cast<std::size_t>(q)]);
        coefs.push_back(1.0);
      }
      cols.push_back(b);
      coefs.push_back(-1.0);
      model_.add_row("cn_" + tag + "_" + std::to_string(f), std::move(cols), std::move(coefs),
                     MilpModel::Sense::kLe, 0.0);
    }
  }
  model_.add_row("cs_" + tag, sum_cols, std::vector<double>(sum_cols.size(), 1.0),
                 MilpModel::Sense::kLe, static_cast<double>(sum_cols.size()) - 1.0);
}

}  // namespace uavrhc
