// One RK4 step of the arm on a prescribed moving deck (paper Eq. 21), compiled.
//
// The same algorithm as arm_dynamics_pkg.integrators.rk4_step driving
// MovingBaseDynamics.joint_accelerations, with the same Pinocchio calls (RNEA of the
// free-flyer model at zero arm acceleration for M_rs q''_s + NLT_r, ABA of the
// fixed-base arm at zero velocity and gravity for M_rr^-1) and the same arithmetic in
// the same order, without the Python around each of its eight calls. The Python path
// stays the reference (tests/test_compiled_rk4.py holds the two together); this is its
// fast path for the common case: a held torque, no joint friction, no tip wrench.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

#include <stdexcept>
#include <string>
#include <utility>

namespace py = pybind11;
using Vector = Eigen::VectorXd;
using ConstVector = Eigen::Ref<const Eigen::VectorXd>;

namespace {

constexpr int kMotionSize = 19;  // configuration (7), body twist (6), body acceleration (6)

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

  int dof() const { return dof_; }

 private:
  void check(const ConstVector& x, const char* name) const {
    if (x.size() != dof_) {
      throw std::invalid_argument(std::string(name) + " has " + std::to_string(x.size()) + " entries, the arm " +
                                  std::to_string(dof_) + " joints");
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
      .def_property_readonly("dof", &MovingBaseRk4::dof);
}
