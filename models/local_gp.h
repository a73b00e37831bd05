#pragma once
// The nearest-neighbour local GP (the paper's online reduction, MISSION.md step 4): for a
// query, the T_NN points of the SoD set nearest in the lengthscale-weighted distance
// sum_i ((a_i - b_i) / l_i)^2, and the GP conditioned on them alone. The model is immutable;
// the factorised local GP lives in a workspace that a caller keeps per query site (one per
// OCP node), so an unchanged neighbour set is not factorised again.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "models/gaussian_process.h"

namespace kart {

/// Reusable state of local-GP queries at one site.
struct LocalGpWorkspace {
  std::vector<Eigen::Index> neighbours;      ///< the current set, sorted
  std::optional<GaussianProcess> local;      ///< the GP on it
  long factorisations = 0;                   ///< how often a new set was factorised
  std::vector<Eigen::Index> search_indices;  ///< scratch of the k-d tree search
  std::vector<double> search_distances;
};

/// The local GP over a fixed SoD set.
class NearestNeighbourGp {
 public:
  /// `t_nn` nearest points per query (clamped to the set's size). Throws
  /// std::invalid_argument for empty or mismatched data or invalid hyperparameters.
  NearestNeighbourGp(Eigen::MatrixXd inputs, Eigen::VectorXd targets, SeArdHyperparameters hyper,
                     double output_mean, int t_nn);
  ~NearestNeighbourGp();
  NearestNeighbourGp(const NearestNeighbourGp&) = delete;
  NearestNeighbourGp& operator=(const NearestNeighbourGp&) = delete;

  /// The local posterior mean at x (and d mean / dx for the neighbour set found at x).
  double mean(const Eigen::VectorXd& x, LocalGpWorkspace& workspace,
              Eigen::VectorXd* gradient = nullptr) const;
  /// The local posterior variance at x.
  double variance(const Eigen::VectorXd& x, LocalGpWorkspace& workspace) const;

  /// Finds x's neighbours and makes workspace.local the GP on them (factorised only if the
  /// set changed). Returns whether it changed. The LbNMPC selects each node's set this way
  /// once per solve and then evaluates workspace.local wherever the iterate goes.
  bool select(const Eigen::VectorXd& x, LocalGpWorkspace& workspace) const;

  int neighbourCount() const { return t_nn_; }
  const SeArdHyperparameters& hyperparameters() const { return hyper_; }

 private:
  Eigen::MatrixXd inputs_;
  Eigen::VectorXd targets_;
  SeArdHyperparameters hyper_;
  double output_mean_;
  int t_nn_;
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace kart
