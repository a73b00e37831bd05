#include "models/local_gp.h"

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>
#include <numeric>
#include <stdexcept>

namespace kart {

namespace {

/// s^2 exp(-|za - zb|^2 / 2) of two lengthscale-scaled points.
template <class A, class B>
double scaledKernel(double signal_variance, const A& za, const B& zb) {
  return signal_variance * std::exp(-0.5 * (za - zb).squaredNorm());
}

constexpr Eigen::Index kMaxInputs = 16;
constexpr Eigen::Index kRowBlock = LocalGpWorkspace::kMeanRowBlock;
using RowBlock = Eigen::Array<double, kRowBlock, 1>;

/// A neighbour set's row count padded to whole blocks of kRowBlock (with zero weights).
Eigen::Index paddedRows(int t_nn) { return (t_nn + kRowBlock - 1) / kRowBlock * kRowBlock; }

/// The first n rows' squared distances to z, `out[a] = |points.row(a) - z|^2`, for points of `Dim`
/// columns (-1: any; column-major): a block of kRowBlock rows (one AVX2 vector) at a time,
/// with the sum over the columns unrolled when Dim is known, then the rows left one by one.
/// Inlined: a call from the mean, which runs at every RK4 stage, cost a fifth of its time.
template <int Dim>
[[gnu::always_inline]] inline void squaredDistancesOf(const Eigen::MatrixXd& points,
                                                      const double* z, double* __restrict out,
                                                      Eigen::Index n) {
  const Eigen::Index d = Dim > 0 ? Dim : points.cols();
  const double* column[kMaxInputs];
  for (Eigen::Index i = 0; i < d; ++i) column[i] = points.col(i).data();
  Eigen::Index a = 0;
  for (; a + kRowBlock <= n; a += kRowBlock) {
    RowBlock squared = RowBlock::Zero();
    for (Eigen::Index i = 0; i < (Dim > 0 ? Dim : d); ++i) {
      squared += (Eigen::Map<const RowBlock>(column[i] + a) - z[i]).square();
    }
    Eigen::Map<RowBlock>(out + a) = squared;
  }
  for (; a < n; ++a) {
    double squared = 0.0;
    for (Eigen::Index i = 0; i < d; ++i) squared += (column[i][a] - z[i]) * (column[i][a] - z[i]);
    out[a] = squared;
  }
}

/// The same; the acceleration models' six inputs unrolled.
void squaredDistancesOfRows(const Eigen::MatrixXd& points, const double* z, double* out,
                            Eigen::Index n) {
  if (points.cols() == 6) {
    squaredDistancesOf<6>(points, z, out, n);
  } else {
    squaredDistancesOf<-1>(points, z, out, n);
  }
}

/// The lower Cholesky factor of `a`'s lower triangle, in place (the strict upper triangle
/// is left alone); false if `a` is not positive definite. Left-looking: each column less
/// one matrix-vector product with the columns before it. For the local GPs' 30 and 50
/// points it takes half the time of Eigen's blocked LLT (1.0 against 1.3 us, 3.2 against
/// 6.6 us), whose blocking and packing do not pay at these sizes.
bool choleskyInPlace(Eigen::Ref<Eigen::MatrixXd> a) {
  const Eigen::Index n = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    if (j > 0) {
      a.col(j).tail(n - j).noalias() -= a.block(j, 0, n - j, j) * a.row(j).head(j).transpose();
    }
    const double pivot = a(j, j);
    if (!(pivot > 0.0)) return false;
    a(j, j) = std::sqrt(pivot);
    a.col(j).tail(n - j - 1) /= a(j, j);
  }
  return true;
}

/// Removes row and column p from the lower factor L of an n x n matrix (in the top-left of
/// `l`), in place: the rows below p lose its column, which a rank-one update of the
/// trailing factor puts back (L33' L33'^T = L33 L33^T + l32 l32^T), then the rows and
/// columns after p move up and left by one. `x`: scratch of n entries. O((n - p)^2).
void removeFromFactor(Eigen::MatrixXd& l, Eigen::Index n, Eigen::Index p, double* __restrict x) {
  const Eigen::Index m = n - p - 1;
  std::copy_n(l.col(p).data() + p + 1, m, x);
  for (Eigen::Index c = p + 1; c < n; ++c) {  // plane rotations, column by column
    double* __restrict column = l.col(c).data();
    const double diagonal = column[c];
    const double xc = x[c - p - 1];
    const double r = std::sqrt(diagonal * diagonal + xc * xc);
    const double cosine = r / diagonal, sine = xc / diagonal, inverse_cosine = diagonal / r;
    column[c] = r;
    double* __restrict rest = x + (c - p);  // x of rows c + 1..n-1
    for (Eigen::Index i = 0; i < n - c - 1; ++i) {
      const double updated = (column[c + 1 + i] + sine * rest[i]) * inverse_cosine;
      column[c + 1 + i] = updated;
      rest[i] = cosine * rest[i] - sine * updated;
    }
  }
  for (Eigen::Index c = 0; c < p; ++c) {
    double* column = l.col(c).data();
    std::copy(column + p + 1, column + n, column + p);
  }
  for (Eigen::Index c = p; c + 1 < n; ++c) {
    const double* next = l.col(c + 1).data();
    std::copy(next + c + 1, next + n, l.col(c).data() + c);
  }
}

}  // namespace

/// The k-d tree over the lengthscale-scaled inputs (plain L2 there is the weighted metric).
class NearestNeighbourGp::Tree {
 public:
  virtual ~Tree() = default;
  /// The k nearest points to `query` (scaled): indices and squared distances.
  virtual void query(const double* query, std::size_t k, Eigen::Index* indices,
                     double* distances) const = 0;
};

/// The tree for inputs of `Dim` dimensions (-1: any): nanoflann allocates its per-query
/// distance vector unless the matrix's column count is known at compile time.
template <int Dim>
class NearestNeighbourGp::TreeOf final : public NearestNeighbourGp::Tree {
 public:
  using Matrix = Eigen::Matrix < double, Eigen::Dynamic,
        Dim<0 ? Eigen::Dynamic : Dim, Eigen::RowMajor>;
  using Index = nanoflann::KDTreeEigenMatrixAdaptor<Matrix, Dim>;
  explicit TreeOf(Matrix points)
      : scaled_(std::move(points)),
        index_(static_cast<typename Index::Dimension>(scaled_.cols()), std::cref(scaled_), 10) {
    index_.index->buildIndex();
  }
  void query(const double* query, std::size_t k, Eigen::Index* indices,
             double* distances) const override {
    index_.query(query, k, indices, distances);
  }

 private:
  Matrix scaled_;
  Index index_;
};

namespace {

/// The local GP's mean (and gradient) for inputs of `Dim` dimensions (-1: any), in three
/// passes over the neighbours, each vectorised over them: the squared scaled distances, the
/// kernel terms t_a = weights_a exp(-|z - s_a|^2 / 2), then their sum and moments
/// sum_a t_a s_ai, a block of kRowBlock rows (one AVX2 vector) at a time. The rows are
/// padded to whole blocks with zero weights, so no pass has a scalar tail; with Dim known
/// the sums over the inputs unroll. (One fused pass runs as many instructions in 1.5 times
/// the time: each block's chain, distance then exp, is long, and few blocks overlap.)
template <int Dim>
double meanOf(const LocalGpWorkspace& w, const double* x, double* gradient) {
  const Eigen::Index d = Dim > 0 ? Dim : w.scaled_inputs.cols();
  const Eigen::Index n = w.scaled_inputs.rows();
  double z[kMaxInputs];
  for (Eigen::Index i = 0; i < d; ++i) z[i] = x[i] * w.inverse_lengthscales(i);
  squaredDistancesOf<Dim>(w.scaled_inputs, z, w.terms.data(), n);
  w.terms = w.weights.array() * (-0.5 * w.terms.array()).exp();
  const double* terms = w.terms.data();
  RowBlock total = RowBlock::Zero();
  RowBlock moment[kMaxInputs];
  for (Eigen::Index i = 0; i < d; ++i) moment[i].setZero();
  for (Eigen::Index a = 0; a < n; a += kRowBlock) {
    const RowBlock t = Eigen::Map<const RowBlock>(terms + a);
    total += t;
    if (gradient == nullptr) continue;
    for (Eigen::Index i = 0; i < (Dim > 0 ? Dim : d); ++i) {
      moment[i] += Eigen::Map<const RowBlock>(w.scaled_inputs.col(i).data() + a) * t;
    }
  }
  const double sum = total.sum();
  if (gradient != nullptr) {
    // d/dz_i sum_a t_a = sum_a t_a (s_ai - z_i).
    for (Eigen::Index i = 0; i < d; ++i) {
      gradient[i] = (moment[i].sum() - z[i] * sum) * w.inverse_lengthscales(i);
    }
  }
  return w.output_mean + sum;
}

}  // namespace

double LocalGpWorkspace::mean(const double* x, double* gradient) const {
  switch (scaled_inputs.cols()) {
    case 6:  // the acceleration models' inputs
      return meanOf<6>(*this, x, gradient);
    default:
      if (scaled_inputs.cols() > kMaxInputs) {
        throw std::invalid_argument("local GP: at most 16 inputs");
      }
      return meanOf<-1>(*this, x, gradient);
  }
}

double LocalGpWorkspace::variance(const double* x, double* gradient, double floor) const {
  if (!ready()) throw std::logic_error("local GP: variance before a selection");
  const auto n = static_cast<Eigen::Index>(neighbours.size());
  const Eigen::Index d = scaled_inputs.cols();
  double z[kMaxInputs];
  for (Eigen::Index i = 0; i < d; ++i) z[i] = x[i] * inverse_lengthscales(i);
  // k over every row, padding included, as the mean's kernel terms (vectorised distances
  // and exp); the solves below use the first n.
  squaredDistancesOfRows(scaled_inputs, z, kernel_terms.data(), scaled_inputs.rows());
  kernel_terms = signal_variance * (-0.5 * kernel_terms.array()).exp();
  auto k = kernel_terms.head(n);
  // L v = k by columns (each an axpy down the factor's column-major storage). v_c is
  // final at column c, and s^2 - |v_0..c|^2 is the variance given the c + 1 nearest
  // points, which only falls as points are added: below the floor the rest cannot matter.
  auto v = solved.head(n);
  v = k;
  floor = std::max(floor, 0.0);  // so that a variance past the loop is positive
  double variance = signal_variance;
  for (Eigen::Index c = 0; c < n; ++c) {
    v(c) /= cholesky(c, c);
    variance -= v(c) * v(c);
    if (variance <= floor) {
      if (gradient != nullptr) std::fill(gradient, gradient + d, 0.0);
      return std::max(0.0, variance);
    }
    v.tail(n - c - 1).noalias() -= v(c) * cholesky.col(c).tail(n - c - 1);
  }
  if (gradient != nullptr) {
    // d/dx (s^2 - k' K^-1 k) = -2 sum_a w_a dk_a/dx with w = K^-1 k and dk_a/dz_i =
    // k_a (s_ai - z_i): 2 sum_a w_a k_a (z_i - s_ai) / l_i. L' w = v by columns (dots).
    for (Eigen::Index c = n - 1; c >= 0; --c) {
      v(c) = (v(c) - cholesky.col(c).tail(n - c - 1).dot(v.tail(n - c - 1))) / cholesky(c, c);
    }
    v.array() *= k.array();
    const double total = v.sum();
    for (Eigen::Index i = 0; i < d; ++i) {
      gradient[i] =
          2.0 * (total * z[i] - scaled_inputs.col(i).head(n).dot(v)) * inverse_lengthscales(i);
    }
  }
  return variance;
}

NearestNeighbourGp::NearestNeighbourGp(const Eigen::MatrixXd& inputs,
                                       const Eigen::VectorXd& targets, SeArdHyperparameters hyper,
                                       double output_mean, int t_nn, NeighbourSearch search,
                                       Eigen::Index capacity)
    : hyper_(std::move(hyper)), output_mean_(output_mean) {
  const Eigen::Index n = inputs.rows();
  if (n == 0 || n != targets.size()) {
    throw std::invalid_argument("local GP: one target per input row, at least one row");
  }
  if (hyper_.lengthscales.size() != inputs.cols() || !(hyper_.lengthscales.array() > 0.0).all()) {
    throw std::invalid_argument("local GP: one positive lengthscale per input needed");
  }
  if (t_nn < 1) throw std::invalid_argument("local GP: T_NN must be at least 1");
  if (inputs.cols() > kMaxInputs) throw std::invalid_argument("local GP: at most 16 inputs");
  const bool growing = capacity > n;
  if (growing && search == NeighbourSearch::kTree) {
    throw std::invalid_argument("local GP: a set that grows is searched exhaustively");
  }
  capacity = std::max(capacity, n);
  t_nn_ = t_nn;
  inputs_.setZero(capacity, inputs.cols());
  inputs_.topRows(n) = inputs;
  targets_.setZero(capacity);
  targets_.head(n) = targets;
  size_ = n;
  noise_variances_.setConstant(capacity, hyper_.noise_std * hyper_.noise_std);
  stamps_.resize(static_cast<std::size_t>(capacity));
  for (Eigen::Index a = 0; a < n; ++a) stamps_[static_cast<std::size_t>(a)] = next_stamp_++;
  versions_ = stamps_;
  inverse_lengthscales_ = hyper_.lengthscales.cwiseInverse();
  scaled_inputs_.setZero(capacity, inputs.cols());  // column-major: the sets' rows, the search
  scaled_inputs_.topRows(n) = inputs * inverse_lengthscales_.asDiagonal();
  if (capacity <= kPrecomputedKernelRows) {
    const double signal = hyper_.signal_std * hyper_.signal_std;
    const double noise = hyper_.noise_std * hyper_.noise_std;
    kernel_.setZero(capacity, capacity);
    for (Eigen::Index b = 0; b < n; ++b) {
      for (Eigen::Index a = b; a < n; ++a) {
        kernel_(a, b) = kernel_(b, a) =
            scaledKernel(signal, scaled_inputs_.row(a), scaled_inputs_.row(b)) +
            (a == b ? noise : 0.0);
      }
    }
  }
  const bool exhaustive = growing || search == NeighbourSearch::kExhaustive ||
                          (search == NeighbourSearch::kAuto && n <= kExhaustiveSearchRows);
  if (!exhaustive) {
    TreeOf<-1>::Matrix scaled = scaled_inputs_.topRows(n);
    if (inputs_.cols() == 6) {  // the acceleration model's inputs: the allocation-free tree
      tree_ = std::make_unique<TreeOf<6>>(std::move(scaled));
    } else {
      tree_ = std::make_unique<TreeOf<-1>>(std::move(scaled));
    }
  }
}

double NearestNeighbourGp::squaredDistance(const double* x, Eigen::Index row) const {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < inputs_.cols(); ++i) {
    const double difference = x[i] * inverse_lengthscales_(i) - scaled_inputs_(row, i);
    sum += difference * difference;
  }
  return sum;
}

Eigen::Index NearestNeighbourGp::insert(const double* x, double y) {
  if (size_ == capacity()) throw std::length_error("local GP: the set is at its capacity");
  if (tree_) throw std::logic_error("local GP: a set with a k-d tree cannot grow");
  const Eigen::Index row = size_++;
  const Eigen::Index d = inputs_.cols();
  for (Eigen::Index i = 0; i < d; ++i) {
    inputs_(row, i) = x[i];
    scaled_inputs_(row, i) = x[i] * inverse_lengthscales_(i);
  }
  targets_(row) = y;
  noise_variances_(row) = hyper_.noise_std * hyper_.noise_std;
  stamps_[static_cast<std::size_t>(row)] = next_stamp_;
  versions_[static_cast<std::size_t>(row)] = next_stamp_++;
  if (kernel_.size() > 0) {
    const double signal = hyper_.signal_std * hyper_.signal_std;
    for (Eigen::Index a = 0; a < size_; ++a) {
      kernel_(a, row) = kernel_(row, a) =
          scaledKernel(signal, scaled_inputs_.row(a), scaled_inputs_.row(row)) +
          (a == row ? noise_variances_(row) : 0.0);
    }
  }
  return row;
}

void NearestNeighbourGp::discount(Eigen::Index row, double factor, double max_scale) {
  if (row < 0 || row >= size_) throw std::out_of_range("local GP: no such row");
  const double base = hyper_.noise_std * hyper_.noise_std;
  const double scaled = std::min(noise_variances_(row) * std::max(factor, 1.0), base * max_scale);
  if (!(scaled > noise_variances_(row))) return;
  if (kernel_.size() > 0) kernel_(row, row) += scaled - noise_variances_(row);
  noise_variances_(row) = scaled;
  versions_[static_cast<std::size_t>(row)] = next_stamp_++;
}

void NearestNeighbourGp::remove(Eigen::Index row) {
  if (row < 0 || row >= size_) throw std::out_of_range("local GP: no such row");
  if (tree_) throw std::logic_error("local GP: a set with a k-d tree cannot shrink");
  const Eigen::Index last = --size_;
  if (row == last) return;
  inputs_.row(row) = inputs_.row(last);
  scaled_inputs_.row(row) = scaled_inputs_.row(last);
  targets_(row) = targets_(last);
  noise_variances_(row) = noise_variances_(last);
  stamps_[static_cast<std::size_t>(row)] = stamps_[static_cast<std::size_t>(last)];
  versions_[static_cast<std::size_t>(row)] = next_stamp_++;
  if (kernel_.size() > 0) {
    for (Eigen::Index a = 0; a < size_; ++a) {
      kernel_(a, row) = kernel_(row, a) = kernel_(a == row ? last : a, last);
    }
  }
}

NearestNeighbourGp::~NearestNeighbourGp() = default;

void NearestNeighbourGp::reserve(LocalGpWorkspace& w) const {
  const auto k = static_cast<std::size_t>(neighbourCount());
  const auto room = static_cast<std::size_t>(t_nn_);  // the sets' size once the set has grown
  const Eigen::Index padded = paddedRows(neighbourCount());
  w.search_indices.reserve(room);
  w.search_sorted.reserve(room);
  w.search_distances.reserve(room);
  w.neighbours.reserve(room);
  w.rows.reserve(room);
  w.versions.reserve(room);
  w.staying.reserve(room);
  w.leaving.reserve(room);
  w.arriving.reserve(room);
  w.search_indices.assign(k, 0);
  w.search_sorted.assign(k, 0);
  w.search_distances.assign(k, 0.0);
  if (!tree_) {
    w.all_distances.setZero(capacity());
    w.order.reserve(static_cast<std::size_t>(capacity()));
    w.order.assign(static_cast<std::size_t>(size_), 0);
  }
  w.scaled_inputs.setZero(padded, inputs_.cols());
  w.weights.setZero(padded);
  w.terms.setZero(padded);
  w.cholesky.setZero(neighbourCount(), neighbourCount());
  w.kernel_terms.setZero(padded);
  w.solved.setZero(neighbourCount());
  w.inverse_lengthscales = inverse_lengthscales_;
}

bool NearestNeighbourGp::select(const Eigen::Ref<const Eigen::VectorXd>& x,
                                LocalGpWorkspace& w) const {
  const Eigen::Index d = inputs_.cols();
  if (x.size() != d) throw std::invalid_argument("local GP: query of the wrong size");
  double scaled[kMaxInputs];
  for (Eigen::Index i = 0; i < d; ++i) scaled[i] = x(i) * inverse_lengthscales_(i);
  const int t_nn = neighbourCount();
  const auto k = static_cast<std::size_t>(t_nn);
  w.search_indices.resize(k);
  w.search_distances.resize(k);
  if (tree_) {
    tree_->query(scaled, k, w.search_indices.data(), w.search_distances.data());
  } else {
    // Every point's squared distance, then the k smallest (ties to the lower index, so the
    // set is exactly defined). Any k points bound the k-th smallest distance by their
    // farthest one's; with the previous set's only the points no farther are candidates (a
    // few more than k where the query moved little, as between solves).
    const Eigen::Index n = size_;
    if (w.all_distances.size() < capacity()) w.all_distances.resize(capacity());
    squaredDistancesOfRows(scaled_inputs_, scaled, w.all_distances.data(), n);
    const double* distance = w.all_distances.data();
    w.order.resize(static_cast<std::size_t>(n));  // within the room reserve() made
    std::size_t candidates = 0;
    if (w.ready() && w.neighbours.size() == k && w.neighbours.back() < n) {  // sorted
      double bound = 0.0;
      for (const Eigen::Index a : w.neighbours) bound = std::max(bound, distance[a]);
      for (Eigen::Index a = 0; a < n; ++a) {
        if (distance[a] <= bound) w.order[candidates++] = a;
      }
    }
    if (candidates < k) {  // no previous set (or distances not finite): every point
      std::iota(w.order.begin(), w.order.end(), Eigen::Index{0});
      candidates = static_cast<std::size_t>(n);
    }
    const auto nearer = [distance](Eigen::Index a, Eigen::Index b) {
      return distance[a] < distance[b] || (distance[a] == distance[b] && a < b);
    };
    const auto kth = w.order.begin() + static_cast<std::ptrdiff_t>(k) - 1;
    std::nth_element(w.order.begin(), kth,
                     w.order.begin() + static_cast<std::ptrdiff_t>(candidates), nearer);
    std::sort(w.order.begin(), kth + 1, nearer);
    std::copy(w.order.begin(), kth + 1, w.search_indices.begin());
  }
  // The k-d tree's and the search's points come nearest first: the rows' order. The set is
  // compared sorted.
  w.search_sorted = w.search_indices;
  std::sort(w.search_sorted.begin(), w.search_sorted.end());
  if (w.ready() && w.search_sorted == w.neighbours && w.versions.size() == w.rows.size()) {
    bool unchanged = true;  // no point of the set written since it was factorised
    for (std::size_t a = 0; a < w.rows.size() && unchanged; ++a) {
      unchanged = versions_[static_cast<std::size_t>(w.rows[a])] == w.versions[a];
    }
    if (unchanged) return false;
  }
  // The local GP on the set: K + diag(noise variances) factorised (or its last factor
  // updated), alpha, and the scaled inputs the mean is evaluated from.
  const double signal = hyper_.signal_std * hyper_.signal_std;
  const Eigen::Index padded = paddedRows(t_nn);
  w.scaled_inputs.resize(padded, d);
  w.scaled_inputs.bottomRows(padded - t_nn).setZero();
  w.weights.resize(padded);
  w.weights.tail(padded - t_nn).setZero();
  w.terms.resize(padded);
  w.kernel_terms.resize(padded);
  w.solved.resize(t_nn);
  w.inverse_lengthscales = inverse_lengthscales_;
  w.output_mean = output_mean_;
  w.signal_variance = signal;
  const bool updated = updateFactor(w);
  w.neighbours = w.search_sorted;
  if (updated) {
    ++w.updates;
    ++w.updates_since_factorisation;
  } else {
    w.updates_since_factorisation = 0;
    w.rows = w.search_indices;
    w.versions.resize(w.rows.size());
    for (std::size_t a = 0; a < w.rows.size(); ++a) {
      w.versions[a] = versions_[static_cast<std::size_t>(w.rows[a])];
    }
    // The lower triangle: gathered down the whole set's columns, or evaluated.
    w.cholesky.resize(t_nn, t_nn);
    const Eigen::Index* set = w.rows.data();
    for (int b = 0; b < t_nn; ++b) {
      double* out = w.cholesky.col(b).data();
      if (kernel_.size() > 0) {
        const double* column = kernel_.col(set[b]).data();
        for (int a = b; a < t_nn; ++a) out[a] = column[set[a]];
      } else {
        for (int a = b; a < t_nn; ++a) out[a] = kernelEntry(set[a], set[b]);
      }
    }
    if (!choleskyInPlace(w.cholesky)) {
      w.neighbours.clear();
      throw std::runtime_error(
          "local GP: the kernel matrix of a neighbour set is not positive definite");
    }
  }
  for (int a = 0; a < t_nn; ++a) {
    w.scaled_inputs.row(a) = scaled_inputs_.row(w.rows[a]);
    w.weights(a) = targets_(w.rows[a]) - output_mean_;
  }
  auto alpha = w.weights.head(t_nn);
  w.cholesky.triangularView<Eigen::Lower>().solveInPlace(alpha);  // L L' alpha = y
  w.cholesky.triangularView<Eigen::Lower>().adjoint().solveInPlace(alpha);
  alpha *= signal;
  ++w.factorisations;
  return true;
}

double NearestNeighbourGp::kernelEntry(Eigen::Index a, Eigen::Index b) const {
  if (kernel_.size() > 0) return kernel_(a, b);
  const double signal = hyper_.signal_std * hyper_.signal_std;
  return scaledKernel(signal, scaled_inputs_.row(a), scaled_inputs_.row(b)) +
         (a == b ? noise_variances_(a) : 0.0);
}

bool NearestNeighbourGp::updateFactor(LocalGpWorkspace& w) const {
  const std::size_t k = w.search_sorted.size();
  if (!w.ready() || w.rows.size() != k || w.versions.size() != k ||
      w.cholesky.rows() != static_cast<Eigen::Index>(k) ||
      w.updates_since_factorisation + 1 >= kRefactorisationPeriod) {
    return false;
  }
  // The points that leave (in the old set only, or written since the factorisation) and
  // those that join (in the new set only, or written since), from the sorted sets.
  w.leaving.clear();
  w.arriving.clear();
  std::set_difference(w.neighbours.begin(), w.neighbours.end(), w.search_sorted.begin(),
                      w.search_sorted.end(), std::back_inserter(w.leaving));
  std::set_difference(w.search_sorted.begin(), w.search_sorted.end(), w.neighbours.begin(),
                      w.neighbours.end(), std::back_inserter(w.arriving));
  if (w.arriving.size() * kUpdateFraction > k) return false;
  w.staying.clear();
  for (std::size_t p = 0; p < k; ++p) {
    const Eigen::Index row = w.rows[p];
    const bool leaves = std::find(w.leaving.begin(), w.leaving.end(), row) != w.leaving.end();
    if (leaves) continue;
    if (versions_[static_cast<std::size_t>(row)] != w.versions[p]) {  // rewritten: rejoins
      if ((w.arriving.size() + 1) * kUpdateFraction > k) return false;
      w.arriving.push_back(row);
      continue;
    }
    w.staying.push_back(static_cast<Eigen::Index>(p));
  }
  // Remove the leaving rows from the highest position down (a removal moves only the rows
  // after it), then append the joining points.
  auto n = static_cast<Eigen::Index>(k);
  std::size_t next_staying = w.staying.size();
  for (auto p = static_cast<Eigen::Index>(k) - 1; p >= 0; --p) {
    if (next_staying > 0 && w.staying[next_staying - 1] == p) {
      --next_staying;
      continue;
    }
    removeFromFactor(w.cholesky, n, p, w.solved.data());
    w.rows.erase(w.rows.begin() + p);
    w.versions.erase(w.versions.begin() + p);
    --n;
  }
  for (const Eigen::Index point : w.arriving) {
    // The new row v' = (L^-1 k)' with k the kernel to the rows before; its diagonal
    // sqrt(K(q, q) - |v|^2).
    double* __restrict v = w.solved.data();
    for (Eigen::Index a = 0; a < n; ++a) {
      v[a] = kernelEntry(point, w.rows[static_cast<std::size_t>(a)]);
    }
    const double diagonal = kernelEntry(point, point);
    double pivot = diagonal;
    for (Eigen::Index c = 0; c < n; ++c) {
      const double* __restrict column = w.cholesky.col(c).data();
      const double vc = v[c] / column[c];
      v[c] = vc;
      pivot -= vc * vc;
      for (Eigen::Index a = c + 1; a < n; ++a) v[a] -= vc * column[a];
    }
    // Rounding has eaten the pivot: the set is near singular, factorise it afresh.
    if (!(pivot > 1e-10 * diagonal)) return false;
    for (Eigen::Index c = 0; c < n; ++c) w.cholesky(n, c) = v[c];
    w.cholesky(n, n) = std::sqrt(pivot);
    w.rows.push_back(point);
    w.versions.push_back(versions_[static_cast<std::size_t>(point)]);
    ++n;
  }
  return true;
}

double NearestNeighbourGp::mean(const Eigen::VectorXd& x, LocalGpWorkspace& workspace,
                                Eigen::VectorXd* gradient) const {
  select(x, workspace);
  if (gradient != nullptr) gradient->resize(x.size());
  return workspace.mean(x.data(), gradient != nullptr ? gradient->data() : nullptr);
}

double NearestNeighbourGp::variance(const Eigen::VectorXd& x, LocalGpWorkspace& workspace,
                                    Eigen::VectorXd* gradient) const {
  select(x, workspace);
  if (gradient != nullptr) gradient->resize(x.size());
  return workspace.variance(x.data(), gradient != nullptr ? gradient->data() : nullptr);
}

}  // namespace kart
