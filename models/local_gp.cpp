#include "models/local_gp.h"

#include <algorithm>
#include <nanoflann.hpp>
#include <stdexcept>

namespace kart {

/// The k-d tree over the lengthscale-scaled inputs (plain L2 there is the weighted metric).
struct NearestNeighbourGp::Tree {
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Index = nanoflann::KDTreeEigenMatrixAdaptor<Matrix>;
  explicit Tree(Matrix points)
      : scaled(std::move(points)),
        index(static_cast<Index::Dimension>(scaled.cols()), std::cref(scaled), 10) {
    index.index->buildIndex();
  }
  Matrix scaled;
  Index index;
};

NearestNeighbourGp::NearestNeighbourGp(Eigen::MatrixXd inputs, Eigen::VectorXd targets,
                                       SeArdHyperparameters hyper, double output_mean, int t_nn)
    : inputs_(std::move(inputs)),
      targets_(std::move(targets)),
      hyper_(std::move(hyper)),
      output_mean_(output_mean) {
  if (inputs_.rows() == 0 || inputs_.rows() != targets_.size()) {
    throw std::invalid_argument("local GP: one target per input row, at least one row");
  }
  if (hyper_.lengthscales.size() != inputs_.cols() || !(hyper_.lengthscales.array() > 0.0).all()) {
    throw std::invalid_argument("local GP: one positive lengthscale per input needed");
  }
  if (t_nn < 1) throw std::invalid_argument("local GP: T_NN must be at least 1");
  t_nn_ = static_cast<int>(std::min<Eigen::Index>(t_nn, inputs_.rows()));
  tree_ = std::make_unique<Tree>(inputs_ * hyper_.lengthscales.cwiseInverse().asDiagonal());
}

NearestNeighbourGp::~NearestNeighbourGp() = default;

bool NearestNeighbourGp::select(const Eigen::VectorXd& x, LocalGpWorkspace& w) const {
  const Eigen::VectorXd scaled = x.cwiseQuotient(hyper_.lengthscales);
  const auto k = static_cast<std::size_t>(t_nn_);
  w.search_indices.resize(k);
  w.search_distances.resize(k);
  tree_->index.query(scaled.data(), k, w.search_indices.data(), w.search_distances.data());
  std::sort(w.search_indices.begin(), w.search_indices.end());
  if (w.local && w.search_indices == w.neighbours) return false;
  w.neighbours = w.search_indices;
  Eigen::MatrixXd inputs(t_nn_, inputs_.cols());
  Eigen::VectorXd targets(t_nn_);
  for (int i = 0; i < t_nn_; ++i) {
    inputs.row(i) = inputs_.row(w.neighbours[i]);
    targets(i) = targets_(w.neighbours[i]);
  }
  w.local.emplace(std::move(inputs), targets, hyper_, output_mean_);
  ++w.factorisations;
  return true;
}

double NearestNeighbourGp::mean(const Eigen::VectorXd& x, LocalGpWorkspace& workspace,
                                Eigen::VectorXd* gradient) const {
  select(x, workspace);
  return workspace.local->mean(x, gradient);
}

double NearestNeighbourGp::variance(const Eigen::VectorXd& x, LocalGpWorkspace& workspace) const {
  select(x, workspace);
  return workspace.local->variance(x);
}

}  // namespace kart
