// The right-hand side of one hydraulic actuator (servo valve, cylinder, linkage, force
// loop), compiled for the coupled RK4 step in moving_base_rk4.cpp.
//
// The same arithmetic in the same order as arm_dynamics_pkg.hydraulics (HydraulicActuator.
// rates and the classes it calls), which stays the reference: every product, sum and
// libm call below mirrors a line there, so the two paths give the same bits when built
// with -ffp-contract=off (tests/hydraulics/test_compiled_hydraulics.py compares them).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace hydraulics {

// The order of the numbers of one actuator: arm_dynamics_pkg.hydraulics.coupled.COMPILED_FIELDS.
enum Field {
  kJoint,
  kRack,  // 1: rack and pinion, 0: cylinder between two pins
  kBaseRadius,
  kRodRadius,
  kAngleOffset,
  kPitchRadius,
  kCentreLength,
  kRetractedLength,
  kSupply,
  kTank,
  kValveGain,
  kCentreLeakage,
  kTransition,
  kRatedCurrent,
  kOmega,
  kDamping,
  kAreaA,
  kAreaB,
  kStroke,
  kDeadVolumeA,
  kDeadVolumeB,
  kBulkModulus,
  kInternalLeakage,
  kExternalLeakage,
  kViscousFriction,
  kCoulombFriction,
  kCoulombVelocity,
  kStopStiffness,
  kStopDamping,
  kCavitationPressure,
  kAirReleasePressure,
  kLoopGain,
  kVelocityFeedforward,
  kLoopRatedCurrent,
  kFlowPerCurrentA,
  kFlowPerCurrentB,
  kFieldCount
};

// servo_valve.signed_root
inline double signed_root(double dp, double transition) {
  if (dp >= transition) return std::sqrt(dp);
  if (dp <= -transition) return -std::sqrt(-dp);
  return dp / std::sqrt(transition);
}

inline double clip_unit(double x) { return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x); }

struct Rates {
  double torque, spool_rate, spool_acceleration, pressure_rate_a, pressure_rate_b;
};

class Actuator {
 public:
  explicit Actuator(const std::vector<double>& fields) : f_(fields) {
    if (static_cast<int>(f_.size()) != kFieldCount) {
      throw std::invalid_argument("an actuator has " + std::to_string(kFieldCount) + " numbers, not " +
                                  std::to_string(f_.size()));
    }
    joint_ = static_cast<int>(f_[kJoint]);
  }

  int joint() const { return joint_; }
  double cavitation_pressure() const { return f_[kCavitationPressure]; }

  // HydraulicActuator.rates; `current` is used when `given`, else the force loop's.
  Rates rates(double q, double qd, const double* state, double torque_command, bool given, double current) const {
    const double x = state[0], xd = state[1], p_a = state[2], p_b = state[3];
    double length, arm;
    length_and_arm(q, length, arm);
    const double y = length - f_[kRetractedLength];
    const double yd = arm * qd;
    const double area_a = f_[kAreaA], area_b = f_[kAreaB];
    const double force = p_a * area_a - p_b * area_b;
    if (!given) current = loop_current(torque_command / arm, force, area_a, area_b, yd);
    double q_pa, q_at, q_pb, q_bt;
    flows(x, f_[kSupply], f_[kTank], p_a, p_b, q_pa, q_at, q_pb, q_bt);
    double dp_a, dp_b;
    pressure_rates(y, yd, p_a, p_b, f_[kTank], q_pa - q_at, q_pb - q_bt, dp_a, dp_b);
    const double net = force - friction(yd) + stop_force(y, yd);
    return {net * arm, xd, spool_acceleration(x, xd, current), dp_a, dp_b};
  }

  // The larger of the two chambers' pressure-decay rates, as in HydraulicArm.pressure_step.
  double pressure_decay_rate(double q, double qd, const double* state) const {
    double x = state[0];
    const double p_a = state[2], p_b = state[3];
    x = std::min(std::max(x, -1.0), 1.0);
    double length, arm;
    length_and_arm(q, length, arm);
    const double y = length - f_[kRetractedLength];
    const double yd = arm * qd;
    const double stroke = f_[kStroke];
    const double clipped = y < 0.0 ? 0.0 : (y > stroke ? stroke : y);
    const double v_a = f_[kDeadVolumeA] + f_[kAreaA] * clipped;
    const double v_b = f_[kDeadVolumeB] + f_[kAreaB] * (stroke - clipped);
    const double leak = 2.0 * f_[kCentreLeakage] + f_[kInternalLeakage] + f_[kExternalLeakage];
    const double open_a = x > 0.0 ? f_[kValveGain] * x : 0.0;
    const double open_b = x > 0.0 ? 0.0 : -f_[kValveGain] * x;
    const double supply = f_[kSupply], tank = f_[kTank];
    double q_pa, q_at, q_pb, q_bt;
    flows(x, supply, tank, p_a, p_b, q_pa, q_at, q_pb, q_bt);
    const double internal = f_[kInternalLeakage] * (p_a - p_b);
    const double out_a = f_[kExternalLeakage] * (p_a - tank);
    const double out_b = f_[kExternalLeakage] * (p_b - tank);
    const double net_a = q_pa - q_at - f_[kAreaA] * yd - internal - out_a;
    const double net_b = q_pb - q_bt + f_[kAreaB] * yd + internal - out_b;
    const double rate_a =
        (effective_bulk_modulus(p_a) / v_a * (open_a * slope(supply - p_a) + open_b * slope(p_a - tank) + leak)) +
        std::fabs(bulk_modulus_slope(p_a) * net_a / v_a);
    const double rate_b =
        (effective_bulk_modulus(p_b) / v_b * (open_b * slope(supply - p_b) + open_a * slope(p_b - tank) + leak)) +
        std::fabs(bulk_modulus_slope(p_b) * net_b / v_b);
    return std::max(rate_a, rate_b);
  }

  // HydraulicArm.readings without the joint: length, rate, force, spool, spool rate,
  // current, p_A, p_B.
  void readings(double q, double qd, const double* state, double torque_command, bool given, double current,
                double* out) const {
    const double p_a = state[2], p_b = state[3];
    double length, arm;
    length_and_arm(q, length, arm);
    const double yd = arm * qd;
    const double force = p_a * f_[kAreaA] - p_b * f_[kAreaB];
    if (!given) current = loop_current(torque_command / arm, force, f_[kAreaA], f_[kAreaB], yd);
    out[0] = length;
    out[1] = yd;
    out[2] = force;
    out[3] = state[0];
    out[4] = state[1];
    out[5] = current;
    out[6] = p_a;
    out[7] = p_b;
  }

 private:
  // HydraulicArm.pressure_step's slope of the orifice flow in the pressure
  double slope(double dp) const {
    return std::fabs(dp) >= f_[kTransition] ? 0.5 / std::sqrt(std::fabs(dp)) : 1.0 / std::sqrt(f_[kTransition]);
  }

  // cylinder.Cylinder.bulk_modulus_slope
  double bulk_modulus_slope(double p) const {
    return f_[kBulkModulus] / f_[kAirReleasePressure] *
           std::exp(-(p - f_[kCavitationPressure]) / f_[kAirReleasePressure]);
  }

  // linkage.PinnedLinkage / RackLinkage.length_and_arm
  void length_and_arm(double q, double& length, double& arm) const {
    if (f_[kRack] != 0.0) {
      length = f_[kCentreLength] + f_[kPitchRadius] * q;
      arm = f_[kPitchRadius];
      return;
    }
    const double a = f_[kBaseRadius], b = f_[kRodRadius];
    const double theta = q + f_[kAngleOffset];
    length = std::sqrt(a * a + b * b - 2.0 * a * b * std::cos(theta));
    arm = a * b * std::sin(theta) / length;
  }

  // force_loop.ForceLoop.current
  double loop_current(double force_command, double hydraulic_force, double area_a, double area_b,
                      double rate) const {
    const double feed = rate >= 0.0 ? area_a * rate / f_[kFlowPerCurrentA] : area_b * rate / f_[kFlowPerCurrentB];
    const double i = f_[kLoopGain] * (force_command - hydraulic_force) + f_[kVelocityFeedforward] * feed;
    const double limit = f_[kLoopRatedCurrent];
    return i > limit ? limit : (i < -limit ? -limit : i);
  }

  // servo_valve.ServoValve.spool_acceleration
  double spool_acceleration(double x, double rate, double current) const {
    const double u = clip_unit(current / f_[kRatedCurrent]);
    const double w = f_[kOmega];
    return w * w * (u - x) - 2.0 * f_[kDamping] * w * rate;
  }

  // servo_valve.ServoValve.flows
  void flows(double x, double p_s, double p_t, double p_a, double p_b, double& q_pa, double& q_at, double& q_pb,
             double& q_bt) const {
    x = clip_unit(x);
    const double k = f_[kValveGain], g = f_[kCentreLeakage], d = f_[kTransition];
    const double a_open = x > 0.0 ? k * x : 0.0;
    const double b_open = x > 0.0 ? 0.0 : -k * x;
    q_pa = a_open * signed_root(p_s - p_a, d) + g * (p_s - p_a);
    q_at = b_open * signed_root(p_a - p_t, d) + g * (p_a - p_t);
    q_pb = b_open * signed_root(p_s - p_b, d) + g * (p_s - p_b);
    q_bt = a_open * signed_root(p_b - p_t, d) + g * (p_b - p_t);
  }

  // cylinder.Cylinder.effective_bulk_modulus
  double effective_bulk_modulus(double p) const {
    return f_[kBulkModulus] * -std::expm1(-(p - f_[kCavitationPressure]) / f_[kAirReleasePressure]);
  }

  // cylinder.Cylinder.pressure_rates (with volumes and leakages)
  void pressure_rates(double y, double rate, double p_a, double p_b, double p_t, double q_a, double q_b,
                      double& dp_a, double& dp_b) const {
    const double stroke = f_[kStroke];
    const double clipped = y < 0.0 ? 0.0 : (y > stroke ? stroke : y);
    const double v_a = f_[kDeadVolumeA] + f_[kAreaA] * clipped;
    const double v_b = f_[kDeadVolumeB] + f_[kAreaB] * (stroke - clipped);
    const double internal = f_[kInternalLeakage] * (p_a - p_b);
    const double out_a = f_[kExternalLeakage] * (p_a - p_t);
    const double out_b = f_[kExternalLeakage] * (p_b - p_t);
    dp_a = effective_bulk_modulus(p_a) / v_a * (q_a - f_[kAreaA] * rate - internal - out_a);
    dp_b = effective_bulk_modulus(p_b) / v_b * (q_b + f_[kAreaB] * rate + internal - out_b);
  }

  // cylinder.Cylinder.friction
  double friction(double rate) const {
    return f_[kViscousFriction] * rate + f_[kCoulombFriction] * std::tanh(rate / f_[kCoulombVelocity]);
  }

  // cylinder.Cylinder.stop_force
  double stop_force(double y, double rate) const {
    if (y < 0.0) return -f_[kStopStiffness] * y - f_[kStopDamping] * rate;
    if (y > f_[kStroke]) return -f_[kStopStiffness] * (y - f_[kStroke]) - f_[kStopDamping] * rate;
    return 0.0;
  }

  std::vector<double> f_;
  int joint_ = 0;
};

}  // namespace hydraulics
