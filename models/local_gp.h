#pragma once
// The nearest-neighbour local GP (the paper's online reduction, docs/gp.md): for a
// query, the T_NN points of the SoD set nearest in the lengthscale-weighted distance
// sum_i ((a_i - b_i) / l_i)^2, and the GP conditioned on them alone. The factorised local GP
// lives in a workspace that a caller keeps per query site (one per OCP node), so an
// unchanged neighbour set is not factorised again. The point set is fixed, or, with room
// reserved, gains and loses points while it is used (a model that learns online); each
// point has a noise variance of its own, sigma_n^2 unless it was discounted.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "models/gaussian_process.h"

namespace kart {

/// Reusable state of local-GP queries at one site: the neighbour set and the local GP
/// conditioned on it, in the form its mean is evaluated in. Sized at the first selection;
/// later selections and evaluations allocate nothing.
struct LocalGpWorkspace {
  /// The local GP's posterior mean at x (the model's input size), with d mean / dx into
  /// `gradient` if non-null. Requires a selection (ready()).
  double mean(const double* x, double* gradient = nullptr) const;
  /// The local GP's posterior variance of the latent function at x (without the noise),
  /// >= 0, with d variance / dx into `gradient` if non-null. Requires a selection. Where
  /// the variance is at most `floor`, the result may be any value in [0, floor] with a zero
  /// gradient: the solve stops once the set's nearest points alone bring it that low (the
  /// variance given a subset of the points bounds the variance given all from above).
  double variance(const double* x, double* gradient = nullptr, double floor = 0.0) const;
  /// Whether a neighbour set has been selected and factorised.
  bool ready() const { return !neighbours.empty(); }

  /// The rows of scaled_inputs and weights are padded to a multiple of this (one AVX2
  /// vector of doubles), with zero weights, so that the mean's loops have no scalar tail.
  static constexpr Eigen::Index kMeanRowBlock = 4;

  std::vector<Eigen::Index> neighbours;  ///< the current set, sorted
  /// The set's points in the order of the rows below: nearest to the selection first
  /// when factorised afresh; an update of a few points keeps the staying rows' order and
  /// appends the new points.
  std::vector<Eigen::Index> rows;
  /// The points' versions (NearestNeighbourGp::version) when the set was factorised, per
  /// row: a point written since makes the set a new one.
  std::vector<std::uint64_t> versions;
  /// The set's inputs / lengthscales, one row each, then zero rows up to a multiple of
  /// kMeanRowBlock (column-major: the mean runs over all neighbours at once).
  Eigen::MatrixXd scaled_inputs;
  /// s^2 alpha, then zeros (the padding): mean(x) = m + sum_a weights_a
  /// exp(-|x / l - scaled_inputs_a|^2 / 2).
  Eigen::VectorXd weights;
  Eigen::VectorXd inverse_lengthscales;
  double output_mean = 0.0;
  double signal_variance = 0.0;  ///< s^2
  /// The lower factor of K + diag(noise variances) on the set (rows as above), for variances.
  Eigen::MatrixXd cholesky;
  long factorisations = 0;  ///< how often a new set was factorised (afresh or updated)
  /// Of those, the new sets whose factor was updated from the last one's (the points that
  /// left removed, the new ones appended: O(T_NN^2) a point instead of O(T_NN^3)).
  long updates = 0;
  int updates_since_factorisation = 0;       ///< updates since the last fresh factorisation
  std::vector<Eigen::Index> staying;         ///< scratch of an update: positions that stay
  std::vector<Eigen::Index> leaving;         ///< scratch of an update: points that leave
  std::vector<Eigen::Index> arriving;        ///< scratch of an update: points that join
  std::vector<Eigen::Index> search_indices;  ///< scratch of the neighbour search
  std::vector<Eigen::Index> search_sorted;   ///< the same, sorted
  std::vector<double> search_distances;
  Eigen::VectorXd all_distances;         ///< scratch of the exhaustive search: to every point
  std::vector<Eigen::Index> order;       ///< its candidates' indices, partially ordered
  mutable Eigen::VectorXd terms;         ///< scratch of mean(): the kernel terms, one per row
  mutable Eigen::VectorXd kernel_terms;  ///< scratch of variance(): k, one per (padded) row
  mutable Eigen::VectorXd solved;        ///< scratch of variance(): L^-1 k, then K^-1 k
};

/// How a local GP finds a query's nearest points.
enum class NeighbourSearch {
  kAuto,        ///< exhaustive up to kExhaustiveSearchRows points, the k-d tree beyond
  kTree,        ///< nanoflann's k-d tree
  kExhaustive,  ///< every point's distance, then a partial selection
};

/// The local GP over a fixed SoD set.
class NearestNeighbourGp {
 public:
  /// `t_nn` nearest points per query (fewer while the set has fewer). `capacity` > the
  /// data's rows reserves room for points insert()ed later (the search is then exhaustive:
  /// the k-d tree is built once); 0: the data's rows, fixed. Throws std::invalid_argument for
  /// empty or mismatched data, invalid hyperparameters, or kTree with room reserved.
  NearestNeighbourGp(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                     SeArdHyperparameters hyper, double output_mean, int t_nn,
                     NeighbourSearch search = NeighbourSearch::kAuto, Eigen::Index capacity = 0);
  ~NearestNeighbourGp();
  NearestNeighbourGp(const NearestNeighbourGp&) = delete;
  NearestNeighbourGp& operator=(const NearestNeighbourGp&) = delete;

  /// The local posterior mean at x (and d mean / dx for the neighbour set found at x).
  double mean(const Eigen::VectorXd& x, LocalGpWorkspace& workspace,
              Eigen::VectorXd* gradient = nullptr) const;
  /// The local posterior variance at x (and d variance / dx for the set found at x).
  double variance(const Eigen::VectorXd& x, LocalGpWorkspace& workspace,
                  Eigen::VectorXd* gradient = nullptr) const;

  /// Finds x's neighbours and makes the workspace's GP the one on them (factorised only if
  /// the set changed). Returns whether it changed. The LbNMPC selects each node's set this
  /// way once per solve and then evaluates workspace.mean() wherever the iterate goes.
  /// Allocates only the first time a workspace is used.
  bool select(const Eigen::Ref<const Eigen::VectorXd>& x, LocalGpWorkspace& workspace) const;
  /// Sizes (and touches) every buffer select() and mean() use in `workspace`, so that not
  /// even the first selection allocates: a controller does this before its loop.
  void reserve(LocalGpWorkspace& workspace) const;

  /// Adds the point (x, y) (x of the model's input size) as row size() - 1 and returns its
  /// row. Allocates nothing. Throws std::length_error when the set is at its capacity.
  Eigen::Index insert(const double* x, double y);
  /// Removes row `row`: the last row takes its place (its row number changes to `row`).
  /// Allocates nothing.
  void remove(Eigen::Index row);
  /// Points in the set now, and room for at most.
  Eigen::Index size() const { return size_; }
  Eigen::Index capacity() const { return inputs_.rows(); }
  /// The model's input size.
  Eigen::Index inputSize() const { return inputs_.cols(); }
  /// Row `row`'s input (a copy) and target.
  Eigen::VectorXd input(Eigen::Index row) const { return inputs_.row(row).transpose(); }
  double target(Eigen::Index row) const { return targets_(row); }
  /// Row `row`'s noise variance: sigma_n^2 times its noise scale (1 unless discounted).
  double noiseVariance(Eigen::Index row) const { return noise_variances_(row); }
  /// Multiplies row `row`'s noise variance by `factor` >= 1, at most up to `max_scale`
  /// sigma_n^2: the point keeps its place but weighs less against the points near it (a
  /// point a changed plant contradicts). Allocates nothing.
  void discount(Eigen::Index row, double factor, double max_scale);
  /// The order in which points came: larger for a later insert(); remove() moves the last
  /// row's stamp with it.
  std::uint64_t stamp(Eigen::Index row) const { return stamps_[static_cast<std::size_t>(row)]; }
  /// A number that changes whenever row `row` is written (insert(), discount(), or remove()
  /// moving the last row into it): a workspace holding the row factorises again.
  std::uint64_t version(Eigen::Index row) const { return versions_[static_cast<std::size_t>(row)]; }
  /// The squared scaled distance sum_i ((x_i - input_i) / l_i)^2 from x to row `row`.
  double squaredDistance(const double* x, Eigen::Index row) const;

  /// Neighbours per query (the requested T_NN, or the set's size if smaller).
  int neighbourCount() const { return static_cast<int>(std::min<Eigen::Index>(t_nn_, size_)); }
  /// Sets of at most this many points keep their whole kernel matrix (8 * n^2 bytes: 32 MB).
  static constexpr Eigen::Index kPrecomputedKernelRows = 2048;
  /// NeighbourSearch::kAuto searches sets of at most this many points exhaustively. A new
  /// T_NN 50 set among 250 / 500 / 1000 / 2000 points (gp_bench BM_LocalGpSelectT50) took
  /// 0.59-0.86 / 0.78-0.82 / 0.83-0.92 / 1.0 times the k-d tree's time.
  static constexpr Eigen::Index kExhaustiveSearchRows = 1024;
  /// A new set whose points differ from the last one's in at most T_NN / this is updated
  /// from its factor, not factorised afresh; every kRefactorisationPeriod-th new set is
  /// factorised afresh (the updates' rounding does not accumulate, and the rows come
  /// nearest first again, which the variance's early stop needs to stop early).
  static constexpr int kUpdateFraction = 8;
  static constexpr int kRefactorisationPeriod = 16;
  /// Whether the search is exhaustive (otherwise the k-d tree).
  bool exhaustiveSearch() const { return tree_ == nullptr; }
  const SeArdHyperparameters& hyperparameters() const { return hyper_; }

 private:
  /// The set's rows in the first size_ rows of capacity.
  Eigen::MatrixXd inputs_;
  Eigen::VectorXd targets_;
  Eigen::VectorXd noise_variances_;  ///< per row: sigma_n^2 times its noise scale
  std::vector<std::uint64_t> stamps_;
  std::vector<std::uint64_t> versions_;
  std::uint64_t next_stamp_ = 0;
  Eigen::Index size_ = 0;
  SeArdHyperparameters hyper_;
  double output_mean_;
  int t_nn_;  ///< requested
  Eigen::VectorXd inverse_lengthscales_;
  /// K + diag(noise variances) over the whole SoD set (capacity rows) when that is at most
  /// kPrecomputedKernelRows (empty otherwise): a new neighbour set's kernel matrix is then gathered
  /// from it instead of evaluated, which is most of a selection's cost (one exp per pair).
  Eigen::MatrixXd kernel_;
  /// K + diag(noise variances) between rows a and b: from kernel_, or evaluated.
  double kernelEntry(Eigen::Index a, Eigen::Index b) const;
  /// Makes w's factor the one of w.search_sorted's set from the last set's factor when few
  /// points changed; false (w's set then undefined) where a fresh factorisation is due.
  bool updateFactor(LocalGpWorkspace& w) const;
  /// The inputs / lengthscales, column-major: the neighbour sets' rows are copied from it,
  /// and the exhaustive search runs down its columns.
  Eigen::MatrixXd scaled_inputs_;
  class Tree;
  template <int Dim>
  class TreeOf;
  std::unique_ptr<Tree> tree_;  ///< null: exhaustive search
};

}  // namespace kart
