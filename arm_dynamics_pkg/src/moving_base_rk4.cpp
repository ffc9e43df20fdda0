// One RK4 step of the arm on a prescribed moving deck (paper Eq. 21), compiled.
//
// The same algorithm as arm_dynamics_pkg.integrators.rk4_step driving
// MovingBaseDynamics.joint_accelerations, with the same Pinocchio calls (RNEA of the
// free-flyer model at zero arm acceleration for M_rs q''_s + NLT_r, ABA of the
// fixed-base arm at zero velocity and gravity for M_rr^-1) and the same arithmetic in
// the same order, without the Python around each of its eight calls. The Python path
// stays the reference (tests/test_compiled_rk4.py holds the two together); this is its
// fast path for the common case: a held torque, no joint friction, no tip wrench.
// `hydraulic_step` is the same for the arm with hydraulic actuators: HydraulicArm.step
// (arm_dynamics_pkg.hydraulics.coupled) with the actuators of hydraulic_actuator.hpp.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "hydraulic_actuator.hpp"

namespace py = pybind11;
using Vector = Eigen::VectorXd;
using ConstVector = Eigen::Ref<const Eigen::VectorXd>;

namespace {

constexpr int kMotionSize = 19;  // configuration (7), body twist (6), body acceleration (6)
constexpr double kDecayLimit = 2.785;  // hydraulics.coupled.DECAY_LIMIT

class MovingBaseRk4 {
 public:
  MovingBaseRk4(const std::string& floating, const std::string& fixed) {
    floating_.loadFromString(floating);
    fixed_.loadFromString(fixed);
    if (floating_.nq != fixed_.nq + 7 || floating_.nv != fixed_.nv + 6) {
      throw std::invalid_argument("the floating model is not the fixed-base arm on a free flyer");
    }
    floating_data_ = pinocchio::Data(floating_);
    fixed_data_ = pinocchio::Data(fixed_);
    dof_ = fixed_.nv;
    q_ = Vector::Zero(floating_.nq);
    v_ = Vector::Zero(floating_.nv);
    a_ = Vector::Zero(floating_.nv);
    zero_ = Vector::Zero(dof_);
  }

  // (q, v) after one step of dt with torque tau held, deck motions at t, t + dt/2, t + dt.
  std::pair<Vector, Vector> step(const ConstVector& q, const ConstVector& v, const ConstVector& tau, double dt,
                                 const ConstVector& start, const ConstVector& half, const ConstVector& end) {
    check(q, "q");
    check(v, "v");
    check(tau, "tau");
    const double h = 0.5 * dt;
    const Vector a1 = accelerations(q, v, tau, start);
    const Vector v2 = v + h * a1;
    const Vector a2 = accelerations(q + h * v, v2, tau, half);
    const Vector v3 = v + h * a2;
    const Vector a3 = accelerations(q + h * v2, v3, tau, half);
    const Vector v4 = v + dt * a3;
    const Vector a4 = accelerations(q + dt * v3, v4, tau, end);
    const double sixth = dt / 6.0;
    return {q + sixth * (v + 2.0 * (v2 + v3) + v4), v + sixth * (a1 + 2.0 * (a2 + a3) + a4)};
  }

  Vector joint_accelerations(const ConstVector& q, const ConstVector& v, const ConstVector& tau,
                             const ConstVector& motion) {
    check(q, "q");
    check(v, "v");
    check(tau, "tau");
    return accelerations(q, v, tau, motion);
  }

  // HydraulicArm.step without its ledger: n = (motions rows - 1) / 2 sub-steps of h, the
  // deck motion at every half sub-step; returns (q, v, hydraulic state, mean joint
  // torques, cavitation clamps). `currents` empty: the force loops turn `tau` into currents.
  std::tuple<Vector, Vector, Vector, Vector, int> hydraulic_step(const ConstVector& q, const ConstVector& v,
                                                                 const ConstVector& hydraulic,
                                                                 const ConstVector& tau, const ConstVector& currents,
                                                                 const Eigen::Ref<const Eigen::MatrixXd>& motions,
                                                                 double h) {
    check(q, "q");
    check(v, "v");
    check(tau, "tau");
    check_hydraulic(hydraulic);
    check_currents(currents);
    const int count = static_cast<int>(actuators_.size());
    if (motions.rows() < 3 || motions.rows() % 2 != 1 || motions.cols() != kMotionSize) {
      throw std::invalid_argument("the deck motions are 2 n + 1 rows of 19 numbers");
    }
    const int n = static_cast<int>(motions.rows() - 1) / 2;
    const double half = 0.5 * h;
    const double sixth = h / 6.0;
    const double share = 6.0 * n;
    Vector qs = q, vs = v, hs = hydraulic, mean = Vector::Zero(dof_);
    Vector q2(dof_), v2(dof_), h2(4 * count), q3(dof_), v3(dof_), h3(4 * count), q4(dof_), v4(dof_), h4(4 * count);
    Vector a1(dof_), a2(dof_), a3(dof_), a4(dof_), t1(dof_), t2(dof_), t3(dof_), t4(dof_);
    Vector d1(4 * count), d2(4 * count), d3(4 * count), d4(4 * count);
    int clamps = 0;
    for (int j = 0; j < n; ++j) {
      const Vector b0 = motions.row(2 * j).transpose(), bh = motions.row(2 * j + 1).transpose(),
                   b1 = motions.row(2 * j + 2).transpose();
      coupled_rates(qs, vs, hs, tau, currents, b0, a1, d1, t1);
      // Element by element, as the Python lists: x + half * y.
      for (int i = 0; i < dof_; ++i) q2[i] = qs[i] + half * vs[i], v2[i] = vs[i] + half * a1[i];
      for (int i = 0; i < 4 * count; ++i) h2[i] = hs[i] + half * d1[i];
      coupled_rates(q2, v2, h2, tau, currents, bh, a2, d2, t2);
      for (int i = 0; i < dof_; ++i) q3[i] = qs[i] + half * v2[i], v3[i] = vs[i] + half * a2[i];
      for (int i = 0; i < 4 * count; ++i) h3[i] = hs[i] + half * d2[i];
      coupled_rates(q3, v3, h3, tau, currents, bh, a3, d3, t3);
      for (int i = 0; i < dof_; ++i) q4[i] = qs[i] + h * v3[i], v4[i] = vs[i] + h * a3[i];
      for (int i = 0; i < 4 * count; ++i) h4[i] = hs[i] + h * d3[i];
      coupled_rates(q4, v4, h4, tau, currents, b1, a4, d4, t4);
      for (int i = 0; i < dof_; ++i) {
        qs[i] = qs[i] + sixth * (vs[i] + 2.0 * (v2[i] + v3[i]) + v4[i]);
        vs[i] = vs[i] + sixth * (a1[i] + 2.0 * (a2[i] + a3[i]) + a4[i]);
        mean[i] = mean[i] + (t1[i] + 2.0 * (t2[i] + t3[i]) + t4[i]) / share;
      }
      for (int i = 0; i < 4 * count; ++i) hs[i] = hs[i] + sixth * (d1[i] + 2.0 * (d2[i] + d3[i]) + d4[i]);
      // No absolute pressure below cavitation (HydraulicArm._clamp).
      for (int k = 0; k < count; ++k) {
        const double floor = actuators_[k].cavitation_pressure();
        for (int m = 4 * k + 2; m < 4 * k + 4; ++m) {
          if (hs[m] < floor) hs[m] = floor, ++clamps;
        }
      }
    }
    return {qs, vs, hs, mean, clamps};
  }

  // HydraulicArm.pressure_step: the largest stable step of the chambers' pressure decay.
  double pressure_step(const ConstVector& q, const ConstVector& v, const ConstVector& hydraulic) const {
    check(q, "q");
    check(v, "v");
    check_hydraulic(hydraulic);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < actuators_.size(); ++k) {
      const int i = actuators_[k].joint();
      const double worst = actuators_[k].pressure_decay_rate(q[i], v[i], hydraulic.data() + 4 * k);
      if (worst > 0.0) best = std::min(best, kDecayLimit / worst);
    }
    return best;
  }

  // HydraulicArm.readings: one row per actuator (length, rate, force, spool, spool rate,
  // current, p_A, p_B) for the state and the command held over the latest step.
  Eigen::MatrixXd hydraulic_readings(const ConstVector& q, const ConstVector& v, const ConstVector& hydraulic,
                                     const ConstVector& tau, const ConstVector& currents) const {
    check(q, "q");
    check(v, "v");
    check(tau, "tau");
    check_hydraulic(hydraulic);
    check_currents(currents);
    const bool given = currents.size() != 0;
    Eigen::Matrix<double, Eigen::Dynamic, 8, Eigen::RowMajor> out(actuators_.size(), 8);
    for (std::size_t k = 0; k < actuators_.size(); ++k) {
      const int i = actuators_[k].joint();
      actuators_[k].readings(q[i], v[i], hydraulic.data() + 4 * k, tau[i], given, given ? currents[k] : 0.0,
                             out.row(k).data());
    }
    return out;
  }

  // The actuators' numbers, one row each in the order of COMPILED_FIELDS (joint first).
  void set_hydraulics(const std::vector<std::vector<double>>& actuators) {
    std::vector<hydraulics::Actuator> built;
    for (const auto& fields : actuators) {
      built.emplace_back(fields);
      if (built.back().joint() < 0 || built.back().joint() >= dof_) {
        throw std::invalid_argument("an actuator's joint index is outside the arm");
      }
    }
    actuators_ = std::move(built);
  }

  int dof() const { return dof_; }

 private:
  void check(const ConstVector& x, const char* name) const {
    if (x.size() != dof_) {
      throw std::invalid_argument(std::string(name) + " has " + std::to_string(x.size()) + " entries, the arm " +
                                  std::to_string(dof_) + " joints");
    }
  }

  // HydraulicArm.rates: the actuators' torques replace the command on their joints.
  void coupled_rates(const Vector& q, const Vector& v, const Vector& hydraulic, const ConstVector& tau_command,
                     const ConstVector& currents, const Vector& motion, Vector& acceleration, Vector& rates,
                     Vector& tau) {
    tau = tau_command;
    const bool given = currents.size() != 0;
    for (std::size_t k = 0; k < actuators_.size(); ++k) {
      const int i = actuators_[k].joint();
      const hydraulics::Rates r =
          actuators_[k].rates(q[i], v[i], hydraulic.data() + 4 * k, tau[i], given, given ? currents[k] : 0.0);
      tau[i] = r.torque;
      rates[4 * k] = r.spool_rate;
      rates[4 * k + 1] = r.spool_acceleration;
      rates[4 * k + 2] = r.pressure_rate_a;
      rates[4 * k + 3] = r.pressure_rate_b;
    }
    acceleration = accelerations(q, v, tau, motion);
  }

  void check_currents(const ConstVector& currents) const {
    if (currents.size() != 0 && currents.size() != static_cast<Eigen::Index>(actuators_.size())) {
      throw std::invalid_argument("one valve current per hydraulic actuator, or none");
    }
  }

  void check_hydraulic(const ConstVector& hydraulic) const {
    if (actuators_.empty()) throw std::invalid_argument("no hydraulic actuators (set_hydraulics)");
    if (hydraulic.size() != 4 * static_cast<Eigen::Index>(actuators_.size())) {
      throw std::invalid_argument("the hydraulic state has 4 numbers per actuator");
    }
  }

  Vector accelerations(const ConstVector& q, const ConstVector& v, const ConstVector& tau,
                       const ConstVector& motion) {
    if (motion.size() != kMotionSize) {
      throw std::invalid_argument("a deck motion has 19 numbers (configuration, twist, acceleration)");
    }
    q_.head<7>() = motion.segment<7>(0);
    v_.head<6>() = motion.segment<6>(7);
    a_.head<6>() = motion.segment<6>(13);
    q_.tail(dof_) = q;
    v_.tail(dof_) = v;
    const Vector& bias = pinocchio::rnea(floating_, floating_data_, q_, v_, a_);
    const Vector rhs = tau - bias.tail(dof_);
    return pinocchio::aba(fixed_, fixed_data_, q, zero_, rhs);
  }

  pinocchio::Model floating_, fixed_;
  pinocchio::Data floating_data_, fixed_data_;
  int dof_ = 0;
  Vector q_, v_, a_, zero_;
  std::vector<hydraulics::Actuator> actuators_;
};

}  // namespace

PYBIND11_MODULE(_moving_base_rk4, module) {
  module.doc() = "Compiled RK4 step of an arm on a prescribed moving deck (see arm_dynamics_pkg.compiled_rk4).";
  py::class_<MovingBaseRk4>(module, "MovingBaseRk4")
      .def(py::init<const std::string&, const std::string&>(), py::arg("floating"), py::arg("fixed"))
      .def("step", &MovingBaseRk4::step, py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("dt"),
           py::arg("start"), py::arg("half"), py::arg("end"))
      .def("joint_accelerations", &MovingBaseRk4::joint_accelerations, py::arg("q"), py::arg("v"), py::arg("tau"),
           py::arg("motion"))
      .def("set_hydraulics", &MovingBaseRk4::set_hydraulics, py::arg("actuators"))
      .def("pressure_step", &MovingBaseRk4::pressure_step, py::arg("q"), py::arg("v"), py::arg("hydraulic"))
      .def("hydraulic_readings", &MovingBaseRk4::hydraulic_readings, py::arg("q"), py::arg("v"),
           py::arg("hydraulic"), py::arg("tau"), py::arg("currents"))
      .def("hydraulic_step", &MovingBaseRk4::hydraulic_step, py::arg("q"), py::arg("v"), py::arg("hydraulic"),
           py::arg("tau"), py::arg("currents"), py::arg("motions"), py::arg("h"))
      .def_property_readonly("dof", &MovingBaseRk4::dof);
}
