#pragma once
// The OCP's cost as a list of terms (as Crocoddyl's cost models or acados' cost modules):
// each term is a function of one node's state and input, evaluated once per node for its
// value, its gradient and its Gauss-Newton curvature. The OCP sums them (Ocp::cost,
// Ocp::costGradient), and both solvers loop over them for their Hessians: a new term is a
// new file in controller/costs/ and one line in controller/costs/cost_terms.cpp, and no
// solver changes.

#include <string_view>

#include "models/spatial_dynamics.h"

namespace kart {

class Ocp;
class OcpData;

/// The nodes a term is evaluated at, of the OCP's N + 1.
enum class CostNodes {
  kStages,       ///< j = 0..N-1 (state and input)
  kInnerStages,  ///< j = 1..N-1 (node 0 is the measurement: nothing there to choose)
  kTerminal,     ///< j = N (state only)
};

/// What a term sees of the problem: the OCP, its per-solve data, the horizon's start.
struct CostContext {
  const Ocp& ocp;
  const OcpData& data;
  double s0;  ///< the horizon's start on the track [m]
};

/// The state block of a node's Hessian.
using StateHessian = Eigen::Matrix<double, kStateSize, kStateSize>;

/// Where a term adds its derivatives at a node; null members are not wanted.
struct NodeDerivatives {
  StateVector* gradient_x = nullptr;  ///< d value / d x_j, added
  InputVector* gradient_u = nullptr;  ///< d value / d u_j, added (stage nodes)
  /// The Gauss-Newton curvature J' J on the state, added; only terms without a constant
  /// diagonal (CostTerm::diagonal) add theirs here.
  StateHessian* curvature_xx = nullptr;
};

/// A term's curvature when it is a constant diagonal: a weighted square of the node's
/// variables. The solvers fold it into the diagonal of their Hessian.
struct DiagonalCurvature {
  StateVector state = StateVector::Zero();
  InputVector input = InputVector::Zero();
};

/// One term of the cost, a sum over its nodes of a function of the node's state and input.
class CostTerm {
 public:
  virtual ~CostTerm() = default;
  /// A short name for messages and docs ("input rates", "uncertainty").
  virtual std::string_view name() const = 0;
  /// The nodes it is evaluated at.
  virtual CostNodes nodes() const = 0;
  /// Its value at node j with state x and input u (null at the terminal node); adds its
  /// gradient, and (without a constant diagonal) its Gauss-Newton curvature, where `out`
  /// asks.
  virtual double evaluate(const CostContext& context, int j, const StateVector& x,
                          const InputVector* u, const NodeDerivatives& out) const = 0;
  /// Its curvature if it is a constant diagonal (then evaluate() adds none), else null. A
  /// terminal term must have one.
  virtual const DiagonalCurvature* diagonal() const { return nullptr; }
};

/// A term that is a weighted square of the node's variables: its curvature is the constant
/// diagonal it holds.
class DiagonalCostTerm : public CostTerm {
 public:
  const DiagonalCurvature* diagonal() const final { return &curvature_; }

 protected:
  DiagonalCurvature curvature_;
};

}  // namespace kart
