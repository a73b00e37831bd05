#pragma once
// The nominal model: what the nominal NMPC believes about the kart (KART.md). Planar, three
// wheels (one steered front wheel on the centre line, two driven rear wheels at +-w_r):
//   F_zf = m (g l_r - h a_x) / L,  F_zr = m (g l_f + h a_x) / L  (longitudinal load transfer)
//   F_y = (F_z / g) D sin(C atan(B a - E (B a - atan(B a))))      (per wheel, mass-normalised)
//   rear wheels: F_y scaled by the friction ellipse sqrt(1 - (F_x / F_x,max)^2)
//   dvy/dt = (F_yf cos(delta) + F_yrl + F_yrr) / m - vx r
//   dr/dt  = (l_f F_yf cos(delta) - l_r (F_yrl + F_yrr) + w_r m tv / 2) / Iz
// with delta the wheel angle of the column angle, a_x = acc_cmd, and the rear wheels'
// longitudinal forces m/2 (acc -+ tv/2) (the rear's share of braking when acc < 0).

#include "models/acceleration_model.h"
#include "models/kart_params.h"

namespace kart {

/// The nominal three-wheel model, with the Jacobian from forward-mode automatic
/// differentiation.
class NominalModel final : public AccelerationModel {
 public:
  /// Throws InputError if `params` is not physically possible.
  explicit NominalModel(const KartParams& params);

  AccelerationOutput evaluate(const AccelerationInput& input,
                              AccelerationJacobian* jacobian = nullptr) const override;
  std::string name() const override { return "nominal"; }
  const KartParams& params() const { return params_; }

  /// The model on any scalar type (double, Eigen::AutoDiffScalar): [dvy/dt, dr/dt].
  template <class Scalar>
  void accelerations(const Scalar* input, Scalar* output) const;

  /// The rear axle's lateral force per unit of the kart's mass at `input` [m/s^2, left
  /// positive]: F_yrl + F_yrr of the formulas above, over m.
  double rearLateralAcceleration(const AccelerationInput& input) const;

  /// From now on the rear tyres have `share` (in (0, 1]) of the parameters' peak force D
  /// (the magic formula's other factors kept: every rear lateral force, and the friction
  /// ellipse's room, scaled by it); 1 restores the parameters. For a plant measured to have
  /// lost rear grip (RearGripEstimate). Throws std::invalid_argument outside (0, 1].
  void setRearGripShare(double share);
  double rearGripShare() const { return rear_grip_share_; }

 private:
  /// The front wheel's lateral force in the body frame, F_yf cos(delta), and the rear
  /// wheels', F_yrl and F_yrr [N].
  template <class Scalar>
  void lateralForces(const Scalar* input, Scalar& front_lateral, Scalar& rear_left,
                     Scalar& rear_right) const;

  KartParams params_;
  double rear_grip_share_ = 1.0;
};

}  // namespace kart
