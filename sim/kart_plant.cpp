#include "sim/kart_plant.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>

#include "common/gravity.h"
#include "common/input_error.h"
#include "sim/tyre.h"

namespace kart::sim {
namespace {

btVector3 toBt(double x, double y, double z) { return {x, y, z}; }

/// One wheel's fixed data: where it hangs, its spring and its tyre.
struct WheelGeometry {
  btVector3 hard_point;      // body frame, relative to the CoG
  double radius = 0.0;       // [m]
  double rest_length = 0.0;  // hard point to wheel centre, spring unloaded [m]
  double bump_length = 0.0;  // shorter than this and the bump stop acts [m]
  double stiffness = 0.0;    // [N/m]
  double damping = 0.0;      // [N s/m]
  double inertia = 0.0;      // spin inertia [kg m^2]
  TyreModel tyre;
};

/// One wheel's state between steps.
struct WheelDynamics {
  double spin = 0.0;  // [rad/s]
  TyreDeflection deflection;
};

/// A first-order lag of time constant `tau` sampled every `dt` (exact for a held target).
struct FirstOrderLag {
  double keep = 0.0;  // exp(-dt / tau); 0 for no lag
  FirstOrderLag() = default;
  FirstOrderLag(double tau, double dt) : keep(tau > 0.0 ? std::exp(-dt / tau) : 0.0) {}
  /// `value` one step later, moving toward `target`.
  double step(double value, double target) const { return target + (value - target) * keep; }
};

/// Reduces |spin| by a friction torque `torque` >= 0 acting over `dt`, never past zero.
double applyFrictionTorque(double spin, double torque, double inertia, double dt) {
  const double change = dt * torque / inertia;
  if (std::abs(spin) <= change) return 0.0;
  return spin - std::copysign(change, spin);
}

TyreModel plantTyre(const PacejkaParams& axle, const TyreConfig& config) {
  TyreModel tyre;
  // KartParams' D is mass-normalised [m/s^2]; the plant's tyre works per unit normal load.
  tyre.lateral = {axle.b, axle.c, axle.d / kGravity, axle.e};
  tyre.longitudinal = {config.longitudinal_b, config.longitudinal_c, axle.d / kGravity,
                       config.longitudinal_e};
  tyre.rbx1 = config.combined_rbx1;
  tyre.rbx2 = config.combined_rbx2;
  tyre.rby1 = config.combined_rby1;
  tyre.rby2 = config.combined_rby2;
  return tyre;
}

}  // namespace

struct KartPlant::Impl {
  KartParams nominal_params;  // the parameters the mismatch is applied to
  KartParams params;
  SimConfig config;
  double dt = 0.001;
  double mass = 0.0;
  double effective_mass = 0.0;  // chassis plus the wheels' spin inertia
  Relaxation relaxation;
  FirstOrderLag steering_lag, motor_lag, acceleration_filter;

  // Bullet: the world, a ground plane and the chassis.
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<btBoxShape> chassis_shape;
  std::unique_ptr<btRigidBody> chassis;

  std::array<WheelGeometry, kWheelCount> geometry{};
  std::array<WheelDynamics, kWheelCount> wheels{};

  Command command;
  double column_angle = 0.0;
  double motor_torque[2] = {0.0, 0.0};  // rear left, rear right
  double brake_force = 0.0;
  double tracking_integral = 0.0;
  double measured_acceleration = 0.0;

  PlantState state;
  long steps = 0;
  btVector3 last_velocity{0, 0, 0};

  Impl(const KartParams& nominal, const SimConfig& sim_config, const StartState& start);
  ~Impl() {
    world.removeRigidBody(chassis.get());
    world.removeRigidBody(ground.get());
  }
  /// The wheels' geometry and tyres from params; `at_rest`: also their state at rest.
  void buildWheels(bool at_rest);
  /// The chassis's mass, inertia and effective mass from params.
  void updateMass();
  void updateSteering();
  void updateDrive();
  void applyWheel(int i, const btTransform& pose, const btVector3& velocity,
                  const btVector3& angular_velocity);
  void applyAero(const btVector3& velocity);
  void updateState(bool first);
};

KartPlant::Impl::Impl(const KartParams& nominal, const SimConfig& sim_config,
                      const StartState& start)
    : nominal_params(nominal),
      params(plantParams(nominal, sim_config.mismatch)),
      config(sim_config) {
  validateSimConfig(config, "sim config");
  validateKartParams(params, "plant parameters (nominal with mismatch)");
  dt = 1.0 / config.physics_rate_hz;
  mass = params.chassis.mass_kg;
  relaxation.lateral_m = config.tyre.relaxation_lateral_m;
  relaxation.longitudinal_m = config.tyre.relaxation_longitudinal_m;
  steering_lag = {config.actuators.steering_lag_s, dt};
  motor_lag = {config.actuators.motor_lag_s, dt};
  acceleration_filter = {config.actuators.tracking_filter_s, dt};
  buildWheels(true);

  world.setGravity(toBt(0, 0, -kGravity));
  ground = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0.0, nullptr, &ground_shape));
  world.addRigidBody(ground.get());

  const ChassisBodyConfig& body = config.body;
  chassis_shape =
      std::make_unique<btBoxShape>(toBt(body.half_length_m, body.half_width_m, body.half_height_m));
  const btVector3 inertia(body.roll_inertia_kgm2, body.pitch_inertia_kgm2,
                          params.chassis.yaw_inertia_kgm2);
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, chassis_shape.get(), inertia);
  info.m_startWorldTransform.setOrigin(
      toBt(start.pose.x, start.pose.y, params.chassis.cog_height_m));
  info.m_startWorldTransform.setRotation(btQuaternion(btVector3(0, 0, 1), start.pose.yaw));
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  chassis = std::make_unique<btRigidBody>(info);
  chassis->setActivationState(DISABLE_DEACTIVATION);
  const btVector3 velocity = toBt(start.speed_m_per_s * std::cos(start.pose.yaw),
                                  start.speed_m_per_s * std::sin(start.pose.yaw), 0.0);
  chassis->setLinearVelocity(velocity);
  world.addRigidBody(chassis.get());

  for (int i = 0; i < kWheelCount; ++i) {
    wheels[i].spin = start.speed_m_per_s / geometry[i].radius;
    state.wheels[i].spin_rad_per_s = wheels[i].spin;
  }
  updateMass();
  last_velocity = velocity;
  updateState(true);
}

void KartPlant::Impl::updateMass() {
  mass = params.chassis.mass_kg;
  const ChassisBodyConfig& body = config.body;
  chassis->setMassProps(mass, btVector3(body.roll_inertia_kgm2, body.pitch_inertia_kgm2,
                                        params.chassis.yaw_inertia_kgm2));
  chassis->updateInertiaTensor();
  chassis->setGravity(world.getGravity());  // Bullet keeps the weight, not g
  effective_mass = mass;
  for (const WheelGeometry& g : geometry) effective_mass += g.inertia / (g.radius * g.radius);
}

void KartPlant::Impl::buildWheels(bool at_rest) {
  const ChassisParams& c = params.chassis;
  const double wheelbase = params.wheelbase();
  const SuspensionConfig& s = config.suspension;
  // Three contacts are statically determinate: the loads at rest follow from the geometry.
  const double static_front = mass * kGravity * c.cog_to_rear_m / wheelbase;
  const double static_rear = 0.5 * mass * kGravity * c.cog_to_front_m / wheelbase;
  const struct {
    btVector3 hard_point;
    double radius, stiffness, damping, static_load, inertia;
    const PacejkaParams* axle;
  } layout[kWheelCount] = {
      {toBt(c.cog_to_front_m, 0, 0), params.wheels.radius_front_m, s.stiffness_front_n_per_m,
       s.damping_front_ns_per_m, static_front, config.tyre.wheel_inertia_front_kgm2,
       &params.tyre_front},
      {toBt(-c.cog_to_rear_m, c.half_track_rear_m, 0), params.wheels.radius_rear_m,
       s.stiffness_rear_n_per_m, s.damping_rear_ns_per_m, static_rear,
       config.tyre.wheel_inertia_rear_kgm2, &params.tyre_rear},
      {toBt(-c.cog_to_rear_m, -c.half_track_rear_m, 0), params.wheels.radius_rear_m,
       s.stiffness_rear_n_per_m, s.damping_rear_ns_per_m, static_rear,
       config.tyre.wheel_inertia_rear_kgm2, &params.tyre_rear},
  };
  for (int i = 0; i < kWheelCount; ++i) {
    const auto& l = layout[i];
    WheelGeometry& g = geometry[i];
    g.hard_point = l.hard_point;
    g.radius = l.radius;
    g.stiffness = l.stiffness;
    g.damping = l.damping;
    g.inertia = l.inertia;
    const double static_length = c.cog_height_m - l.radius;
    const double static_compression = l.static_load / l.stiffness;
    g.rest_length = static_length + static_compression;
    g.bump_length = static_length - s.travel_m;
    g.tyre = plantTyre(*l.axle, config.tyre);
    if (!at_rest) continue;
    state.wheels[i].in_contact = true;
    state.wheels[i].normal_load_n = l.static_load;
    state.wheels[i].compression_m = static_compression;
  }
}

void KartPlant::Impl::updateSteering() {
  const ActuatorConfig& a = config.actuators;
  const double lagged = steering_lag.step(column_angle, command.steer);
  const double max_change = a.steering_rate_max_rad_per_s * dt;
  column_angle += std::clamp(lagged - column_angle, -max_change, max_change);
}

void KartPlant::Impl::updateDrive() {
  const ActuatorConfig& a = config.actuators;
  const double speed = std::max(0.0, state.vx);
  double requested = command.acc;
  if (requested > 0.0) requested = std::min(requested, maxForwardAcceleration(params, speed));

  double total_force = mass * requested;
  if (a.acceleration_tracking) {
    // What the kart's motor controller knows of itself: the wheels' inertia, air drag and
    // rolling resistance, plus a PI loop on the measured acceleration.
    const double drag =
        0.5 * config.aero.air_density_kg_per_m3 * config.aero.drag_area_m2 * speed * speed;
    const double rolling = speed > 0.1 ? config.tyre.rolling_resistance * mass * kGravity : 0.0;
    measured_acceleration = acceleration_filter.step(measured_acceleration, state.dvx_dt);
    const double error = requested - measured_acceleration;
    // At a standstill with no drive asked the brakes hold the kart: no windup.
    if (speed < 0.1 && requested <= 0.0) tracking_integral = 0.0;
    tracking_integral = std::clamp(tracking_integral + error * dt, -1.0 / a.tracking_ki_per_s,
                                   1.0 / a.tracking_ki_per_s);
    const double correction = a.tracking_kp * error + a.tracking_ki_per_s * tracking_integral;
    total_force = effective_mass * requested + drag + rolling + mass * correction;
  }
  // Friction brakes take what the motors do not; torque vectoring splits the motors' share.
  const double differential = 0.25 * mass * command.tv;
  const double motor_share = std::max(total_force, 0.0);
  const double brake_target = std::max(-total_force, 0.0);
  brake_force = motor_lag.step(brake_force, brake_target);

  const double radius = params.wheels.radius_rear_m;
  const double targets[2] = {(0.5 * motor_share - differential) * radius,
                             (0.5 * motor_share + differential) * radius};
  const double regen = std::clamp(speed / a.regen_fade_m_per_s, 0.0, 1.0);
  for (int side = 0; side < 2; ++side) {
    const double spin = std::abs(wheels[kRearLeft + side].spin);
    double limit = params.drive.motor_torque_nm;
    if (spin > 1e-6) limit = std::min(limit, params.drive.motor_power_w / spin);
    double target = std::clamp(targets[side], -limit, limit);
    if (target < 0.0) target *= regen;
    motor_torque[side] = motor_lag.step(motor_torque[side], target);
  }
}

void KartPlant::Impl::applyWheel(int i, const btTransform& pose, const btVector3& velocity,
                                 const btVector3& angular_velocity) {
  const WheelGeometry& g = geometry[i];
  WheelDynamics& w = wheels[i];
  WheelState& out = state.wheels[i];
  const btMatrix3x3& basis = pose.getBasis();
  const btVector3 centre = pose.getOrigin();
  const btVector3 hard_point = pose * g.hard_point;
  const btVector3 down = -basis.getColumn(2);
  const double ray_length = g.rest_length + g.radius;

  btTransform from(btQuaternion::getIdentity(), hard_point);
  btTransform to(btQuaternion::getIdentity(), hard_point + down * ray_length);
  btCollisionWorld::ClosestRayResultCallback hit(from.getOrigin(), to.getOrigin());
  btCollisionWorld::rayTestSingle(from, to, ground.get(), &ground_shape,
                                  ground->getWorldTransform(), hit);

  // The wheel's drive and friction torques act whether or not it touches the ground.
  double drive = 0.0;
  double friction = 0.0;
  const double brake_share =
      i == kFront ? params.drive.brake_front_share : 0.5 * (1.0 - params.drive.brake_front_share);
  friction += brake_share * brake_force * g.radius;
  if (i != kFront) drive = motor_torque[i - kRearLeft];

  out = WheelState{};
  out.in_contact = hit.hasHit();
  double longitudinal_force = 0.0;
  if (out.in_contact) {
    const btVector3 normal = hit.m_hitNormalWorld;
    const double length = hit.m_closestHitFraction * ray_length - g.radius;
    const btVector3 lever_hard = hard_point - centre;
    const btVector3 hard_velocity = velocity + angular_velocity.cross(lever_hard);
    const double cos_tilt = std::max(-down.dot(normal), 0.2);
    const double length_rate = hard_velocity.dot(normal) / cos_tilt;
    double spring = g.stiffness * (g.rest_length - length);
    if (length < g.bump_length) {
      spring += config.suspension.bump_stop_factor * g.stiffness * (g.bump_length - length);
    }
    const double load = std::max(0.0, spring - g.damping * length_rate);

    // The wheel's heading on the ground plane.
    const double steer = i == kFront ? state.wheel_angle_rad : 0.0;
    btVector3 forward = basis * toBt(std::cos(steer), std::sin(steer), 0.0);
    forward = (forward - normal * forward.dot(normal)).normalized();
    const btVector3 left = normal.cross(forward);
    const btVector3 contact = hit.m_hitPointWorld;
    const btVector3 contact_velocity = velocity + angular_velocity.cross(contact - centre);
    const double forward_speed = contact_velocity.dot(forward);
    const double lateral_speed = contact_velocity.dot(left);
    const double slip_forward = w.spin * g.radius - forward_speed;
    relaxSlip(w.deflection, relaxation, forward_speed, slip_forward, lateral_speed, dt);
    out.slip_angle_rad = slipAngle(w.deflection, relaxation);
    out.slip_ratio = slipRatio(w.deflection, relaxation);
    TyreForce force = tyreForce(g.tyre, out.slip_angle_rad, out.slip_ratio, load);
    // Near standstill the relaxed tyre is an undamped spring: damp the patch there. The
    // patch's whole speed decides (a wheel sliding sideways is not standing still), and no
    // damping takes the force past what the tyre can transmit.
    const double patch_speed = std::hypot(forward_speed, lateral_speed);
    const double fade = std::max(0.0, 1.0 - patch_speed / config.tyre.low_speed_m_per_s);
    const double patch_damping = config.tyre.low_speed_damping_ns_per_m * fade;
    force.lateral -= patch_damping * lateral_speed;
    force.longitudinal += patch_damping * slip_forward;
    force = limitToFrictionEllipse(g.tyre, force, load);

    chassis->applyForce(forward * force.longitudinal + left * force.lateral + normal * load,
                        contact - centre);
    longitudinal_force = force.longitudinal;
    friction += config.tyre.rolling_resistance * load * g.radius;
    out.normal_load_n = load;
    out.force_longitudinal_n = force.longitudinal;
    out.force_lateral_n = force.lateral;
    out.compression_m = g.rest_length - length;
  } else {
    // In the air the patch relaxes as the tyre turns.
    relaxSlip(w.deflection, relaxation, std::abs(w.spin * g.radius) + 1.0, 0.0, 0.0, dt);
  }
  w.spin += dt * (drive - longitudinal_force * g.radius) / g.inertia;
  w.spin = applyFrictionTorque(w.spin, friction, g.inertia, dt);
  out.spin_rad_per_s = w.spin;
}

void KartPlant::Impl::applyAero(const btVector3& velocity) {
  const double speed = velocity.length();
  const double scale = 0.5 * config.aero.air_density_kg_per_m3 * config.aero.drag_area_m2 * speed;
  chassis->applyCentralForce(-scale * velocity);
}

void KartPlant::Impl::updateState(bool first) {
  const btTransform& pose = chassis->getCenterOfMassTransform();
  const btVector3 velocity = chassis->getLinearVelocity();
  const btVector3 angular_velocity = chassis->getAngularVelocity();
  PlantState& s = state;
  const double previous_vx = s.vx;
  const double previous_vy = s.vy;
  const double previous_yaw_rate = s.yaw_rate;

  s.x = pose.getOrigin().x();
  s.y = pose.getOrigin().y();
  s.z = pose.getOrigin().z();
  btScalar yaw = 0, pitch = 0, roll = 0;
  pose.getBasis().getEulerYPR(yaw, pitch, roll);
  s.yaw = yaw;
  s.pitch = pitch;
  s.roll = roll;
  const double c = std::cos(s.yaw);
  const double sn = std::sin(s.yaw);
  s.vx = c * velocity.x() + sn * velocity.y();
  s.vy = -sn * velocity.x() + c * velocity.y();
  s.yaw_rate = angular_velocity.z();

  const btVector3 acceleration = first ? btVector3(0, 0, 0) : (velocity - last_velocity) / dt;
  const btVector3 specific_force =
      pose.getBasis().transpose() * (acceleration + toBt(0, 0, kGravity));
  s.ax = c * acceleration.x() + sn * acceleration.y();
  s.ay = -sn * acceleration.x() + c * acceleration.y();
  s.imu_ax = specific_force.x();
  s.imu_ay = specific_force.y();
  s.imu_az = specific_force.z();
  if (!first) {
    s.dvx_dt = (s.vx - previous_vx) / dt;
    s.dvy_dt = (s.vy - previous_vy) / dt;
    s.dyaw_rate_dt = (s.yaw_rate - previous_yaw_rate) / dt;
  }
  last_velocity = velocity;

  s.column_angle_rad = column_angle;
  s.wheel_angle_rad = std::clamp(wheelAngleOfColumn(params.steering, column_angle),
                                 -params.steering.wheel_max_rad, params.steering.wheel_max_rad);
  s.motor_torque_left_nm = motor_torque[0];
  s.motor_torque_right_nm = motor_torque[1];
  s.brake_force_n = brake_force;
}

KartPlant::KartPlant(const KartParams& nominal, const SimConfig& config, const StartState& start)
    : impl_(std::make_unique<Impl>(nominal, config, start)) {}

KartPlant::~KartPlant() = default;

void KartPlant::setCommand(const Command& command) { impl_->command = command; }

void KartPlant::step() {
  Impl& p = *impl_;
  p.updateSteering();
  p.state.wheel_angle_rad =
      std::clamp(wheelAngleOfColumn(p.params.steering, p.column_angle),
                 -p.params.steering.wheel_max_rad, p.params.steering.wheel_max_rad);
  p.updateDrive();
  const btTransform pose = p.chassis->getCenterOfMassTransform();
  const btVector3 velocity = p.chassis->getLinearVelocity();
  const btVector3 angular_velocity = p.chassis->getAngularVelocity();
  for (int i = 0; i < kWheelCount; ++i) p.applyWheel(i, pose, velocity, angular_velocity);
  p.applyAero(velocity);
  // maxSubSteps = 0: exactly one step of dt, no interpolation, deterministic.
  p.world.stepSimulation(p.dt, 0);
  ++p.steps;
  p.state.time = static_cast<double>(p.steps) * p.dt;
  p.updateState(false);
}

const PlantState& KartPlant::state() const { return impl_->state; }

double KartPlant::stepSeconds() const { return impl_->dt; }

const KartParams& KartPlant::params() const { return impl_->params; }

const TyreModel& KartPlant::tyre(int wheel) const {
  return impl_->geometry.at(static_cast<std::size_t>(wheel)).tyre;
}

double KartPlant::mechanicalEnergy() const {
  const Impl& p = *impl_;
  const btVector3 velocity = p.chassis->getLinearVelocity();
  const btVector3 spin = p.chassis->getCenterOfMassTransform().getBasis().transpose() *
                         p.chassis->getAngularVelocity();
  const btVector3 inertia = p.chassis->getLocalInertia();
  double energy = 0.5 * p.mass * velocity.length2() +
                  0.5 * (inertia.x() * spin.x() * spin.x() + inertia.y() * spin.y() * spin.y() +
                         inertia.z() * spin.z() * spin.z()) +
                  p.mass * kGravity * p.chassis->getCenterOfMassPosition().z();
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelGeometry& g = p.geometry[static_cast<std::size_t>(i)];
    const WheelState& w = p.state.wheels[static_cast<std::size_t>(i)];
    energy += 0.5 * g.inertia * w.spin_rad_per_s * w.spin_rad_per_s;
    if (!w.in_contact) continue;
    // The contact patch is a spring too: the work its pure-slip force does over the
    // deflection (Simpson's rule; the relaxation model stores it, decay returns none).
    const TyreDeflection& q = p.wheels[static_cast<std::size_t>(i)].deflection;
    const auto patch = [&](double deflection, auto&& force) {
      constexpr int kIntervals = 32;
      double sum = 0.0;
      for (int k = 0; k <= kIntervals; ++k) {
        const double weight = (k == 0 || k == kIntervals) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        sum += weight * force(deflection * k / kIntervals);
      }
      return w.normal_load_n * sum * deflection / (3.0 * kIntervals);
    };
    energy += patch(
        q.lateral, [&](double d) { return g.tyre.lateral(std::atan(d / p.relaxation.lateral_m)); });
    energy += patch(q.longitudinal,
                    [&](double d) { return g.tyre.longitudinal(d / p.relaxation.longitudinal_m); });
    const double compression = std::max(0.0, w.compression_m);
    energy += 0.5 * g.stiffness * compression * compression;
    const double bump = compression - (g.rest_length - g.bump_length);
    if (bump > 0.0)
      energy += 0.5 * p.config.suspension.bump_stop_factor * g.stiffness * bump * bump;
  }
  return energy;
}

double KartPlant::drivePower() const {
  const Impl& p = *impl_;
  return p.motor_torque[0] * p.state.wheels[kRearLeft].spin_rad_per_s +
         p.motor_torque[1] * p.state.wheels[kRearRight].spin_rad_per_s;
}

void KartPlant::setMismatch(const MismatchConfig& mismatch) {
  Impl& p = *impl_;
  const KartParams params = plantParams(p.nominal_params, mismatch);
  validateKartParams(params, "plant parameters (nominal with mismatch)");
  const double shift = mismatch.cog_forward_shift_m - p.config.mismatch.cog_forward_shift_m;
  p.config.mismatch = mismatch;
  p.params = params;
  p.mass = params.chassis.mass_kg;
  p.buildWheels(false);
  p.updateMass();
  if (shift != 0.0) {
    // The CoG moves along the body, which stays where it is: the body frame's origin (the
    // CoG's) moves by the shift, its velocity by the rotation's at the new point.
    btTransform pose = p.chassis->getCenterOfMassTransform();
    const btVector3 offset = pose.getBasis() * btVector3(shift, 0, 0);
    pose.setOrigin(pose.getOrigin() + offset);
    p.chassis->setCenterOfMassTransform(pose);
    p.chassis->setLinearVelocity(p.chassis->getLinearVelocity() +
                                 p.chassis->getAngularVelocity().cross(offset));
  }
}

}  // namespace kart::sim
