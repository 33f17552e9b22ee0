// The control loop of zrm_pin.simulation, compiled: the same computation as its Python loop.
//
// Per control period dt: the computed torque from the sampled state (zero-order hold), on the controller's
// model (this loop's own, or another ClosedLoop's), with an optional nominal friction compensation; then
// classical RK4 on Pinocchio's constraint dynamics (four constraint solves), the plant's joint friction
// -(c tanh(v / eps) + v_c v) evaluated at every stage; and the centroidal momentum rate of the sampled state,
// read from the first solve's passes over the tree, from which Python forms the base wrench.
//
// Each constraint solve is pin::constraintDynamics (Pinocchio 4.1, src/algorithm/constrained-dynamics.hxx) in
// its two halves, written out here with Pinocchio's own passes, closure terms and KKT factorisation: prepare()
// does all that does not depend on the torques (the passes over the tree that give M, the bias forces and the
// composite inertias; the closures' kinematics; the factorisation; the right-hand side), solve() the proximal
// passes on it. So the law on the plant's own model takes M and the bias forces of the first solve's passes at
// the sampled state (tau = S^T (M S a_cmd + nle), what RNEA gives there, without a pass of its own), and the
// proximal passes stop when the error they leave is within the accuracy: each pass shrinks it by
// mu / (sigma + mu) (sigma: the closures' smallest non-zero Delassus eigenvalue), a ratio the last two passes'
// changes measure, so with mu = 1e-12 the second pass is the converged solution, which Pinocchio's own
// criterion (a change within the accuracy) confirms with a third pass that changes nothing. What the two halves
// skip, nothing here reads: the
// centroidal map Ag, the closures' forces and Pinocchio's absolute residual. tests/simulation/test_closed_loop.py
// checks that the halves give pin::constraintDynamics' accelerations to the bit, both models the same
// accelerations, and both loops the same runs.
//
// Nothing is allocated in the loop: every stage writes into vectors made before it. The model is rebuilt here
// from the Python model's numbers (joints, placements, inertias, armature, closures), so no Pinocchio object
// crosses the boundary. Units: SI throughout (rad, rad/s, rad/s^2, N m, m, kg).

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace py = pybind11;
namespace pin = pinocchio;

using Vec = Eigen::VectorXd;
using Vec3 = Eigen::Vector3d;
using Mat4 = Eigen::Matrix4d;
using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Inertia10 = Eigen::Matrix<double, 10, 1>;  // mass, lever (3), Ixx, Ixy, Iyy, Ixz, Iyz, Izz
using Closure = std::tuple<int, Mat4, int, Mat4>;  // joint1, placement1, joint2, placement2
using Friction = std::tuple<Vec, Vec, double>;     // Coulomb [N m], viscous [N m s/rad] per joint, eps [rad/s]

namespace {

pin::SE3 se3(const Mat4& T) { return pin::SE3(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()); }

// The joints' friction torques -(c tanh(v / eps) + v_c v) [N m], written into out.
void friction_torques(const Friction& f, const Vec& v, Vec& out) {
  const auto& [c, visc, eps] = f;
  out.resize(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out[i] = -(c[i] * std::tanh(v[i] / eps) + visc[i] * v[i]);
}

class ClosedLoop {
 public:
  ClosedLoop(const std::vector<int>& parents, const std::vector<Mat4>& placements,
             const std::vector<Inertia10>& inertias, const Vec3& gravity, const std::vector<Closure>& closures,
             double baumgarte_kp, double baumgarte_kd, double accuracy, double mu, int max_iter, const Vec& armature)
      : accuracy_(accuracy), mu_(mu), max_passes_(max_iter), prox_(accuracy, mu, max_iter) {
    if (!(accuracy >= 0) || !(mu > 0) || max_iter < 2)
      throw std::invalid_argument("the proximal settings are an accuracy >= 0, a mu > 0 and at least 2 passes");
    if (parents.size() != placements.size() || parents.size() != inertias.size())
      throw std::invalid_argument("parents, placements and inertias must have one entry per joint");
    for (std::size_t j = 0; j < parents.size(); ++j) {
      if (parents[j] < 0 || parents[j] > static_cast<int>(j))
        throw std::invalid_argument("joint " + std::to_string(j + 1) + " has no earlier parent");
      const auto id = model_.addJoint(parents[j], pin::JointModelRZ(), se3(placements[j]), "j" + std::to_string(j + 1));
      const Inertia10& in = inertias[j];
      Eigen::Matrix3d I;
      I << in[4], in[5], in[7], in[5], in[6], in[8], in[7], in[8], in[9];
      model_.appendBodyToJoint(id, pin::Inertia(in[0], in.segment<3>(1), I), pin::SE3::Identity());
    }
    model_.gravity.linear(gravity);
    if (armature.size() != model_.nv) throw std::invalid_argument("armature must have one entry per joint");
    model_.armature = armature;
    data_ = pin::Data(model_);
    aux_ = pin::Data(model_);
    for (const auto& [j1, M1, j2, M2] : closures) {
      if (j1 < 0 || j2 < 0 || j1 >= model_.njoints || j2 >= model_.njoints)
        throw std::invalid_argument("a closure names a joint the model does not have");
      pin::RigidConstraintModel cm(pin::CONTACT_3D, model_, j1, se3(M1), j2, se3(M2), pin::LOCAL);
      cm.baumgarte_corrector_parameters() = pin::BaumgarteCorrectorParametersTpl<double>(baumgarte_kp, baumgarte_kd);
      cms_.push_back(cm);
      cds_.push_back(pin::RigidConstraintData(cm));
    }
    pin::initConstraintDynamics(model_, data_, cms_, cds_);
  }

  int nv() const { return model_.nv; }

  // Tree accelerations [rad/s^2] under tree torques tau [N m] (one constraint solve: prepare, then solve).
  Vec acceleration(const Vec& theta, const Vec& v, const Vec& tau) {
    check_size(theta, "theta");
    check_size(v, "v");
    check_size(tau, "tau");
    prepare(theta, v);
    return solve(tau);
  }

  // The same by pin::constraintDynamics itself, with its own proximal loop on the same settings (what the two
  // halves are tested against, compiled alike).
  Vec pinocchio_acceleration(const Vec& theta, const Vec& v, const Vec& tau) {
    check_size(theta, "theta");
    check_size(v, "v");
    check_size(tau, "tau");
    return pin::constraintDynamics(model_, data_, theta, v, tau, cms_, cds_, prox_);
  }

  // The proximal passes the last solve took, and Pinocchio's own loop's iterations in the last
  // pinocchio_acceleration.
  int passes() const { return passes_; }
  int pinocchio_iterations() const { return prox_.iter; }

  // The closed loop over the reference samples (row k at t = k dt); see zrm_pin.simulation.closed_loop.python_loop.
  // The law uses the controller's model and its map S_controller (this loop's model and S if none), and
  // compensates the nominal friction `compensation` (on the controller's tree) if given; the plant's joints
  // carry `friction` if given.
  py::dict run(const Rows& S, const std::vector<int>& motor, const Rows& q_ref, const Rows& qd_ref,
               const Rows& qdd_ref, double dt, double Kp, double Kd, std::optional<Vec3> cap, bool control,
               ClosedLoop* controller, std::optional<Rows> S_controller, std::optional<Friction> friction,
               std::optional<Friction> compensation) {
    const int nv = model_.nv;
    const Eigen::Index n1 = q_ref.rows();
    if (S.rows() != nv || S.cols() != 3 || motor.size() != 3 || q_ref.cols() != 3 || qd_ref.rows() != n1 ||
        qd_ref.cols() != 3 || qdd_ref.rows() != n1 || qdd_ref.cols() != 3 || n1 < 1)
      throw std::invalid_argument("run: S is (nv, 3), motor has 3 indices, the references are (N, 3) with N >= 1");
    for (int i : motor)
      if (i < 0 || i >= nv) throw std::invalid_argument("run: a motor index is outside the tree");
    if ((controller == nullptr) != !S_controller)
      throw std::invalid_argument("run: give the controller and S_controller together, or neither");
    ClosedLoop& law = controller ? *controller : *this;
    const Rows& Sc = S_controller ? *S_controller : S;
    if (Sc.rows() != law.model_.nv || Sc.cols() != 3)
      throw std::invalid_argument("run: S_controller is (nv of the controller, 3)");
    check_friction(friction, nv, "friction");
    check_friction(compensation, law.model_.nv, "compensation");
    Rows theta(n1, nv), vel(n1, nv), acc(n1, nv), tau_out(n1, 3), wanted_out(n1, 3), dp(n1, 3), dh(n1, 3),
        com(n1, 3), fric_out(n1, nv);
    tau_out.setZero();
    wanted_out.setZero();
    fric_out.setZero();
    Vec th = S * q_ref.row(0).transpose(), v = S * qd_ref.row(0).transpose();
    Vec tau9 = Vec::Zero(nv), a0(nv), a1(nv), a2(nv), a3(nv), v1(nv), v2(nv), v3(nv), th_s(nv), tau_s(nv),
        fr(nv);
    const int nvc = law.model_.nv;
    Vec qc(nvc), vc(nvc), ac(nvc), fc(nvc), tq(nvc);
    Vec3 q, qd, a_cmd, wanted, tau;
    Eigen::Index rows = n1;
    const bool own = controller == nullptr;  // the law on this model: it takes the first solve's M and nle
    std::vector<long> pass_counts(max_passes_ + 1, 0);
    // the plant's accelerations at a prepared stage, into out: the held motor torques plus the joints' friction
    // at the stage's rates
    auto solved = [&](const Vec& v_, Vec& out) {
      if (friction) {
        friction_torques(*friction, v_, fr);
        tau_s = tau9 + fr;
        out = solve(tau_s);
      } else {
        out = solve(tau9);
      }
      ++pass_counts[passes_];
    };
    auto dynamics = [&](const Vec& th_, const Vec& v_, Vec& out) {
      prepare(th_, v_);
      solved(v_, out);
    };
    {
      py::gil_scoped_release release;
      for (Eigen::Index k = 0; k < n1; ++k) {
        prepare(th, v);
        if (control) {
          for (int i = 0; i < 3; ++i) q[i] = th[motor[i]], qd[i] = v[motor[i]];
          a_cmd = qdd_ref.row(k).transpose() + Kd * (qd_ref.row(k).transpose() - qd) +
                  Kp * (q_ref.row(k).transpose() - q);
          ac.noalias() = Sc * a_cmd;
          if (own) {  // RNEA's torque at the sampled state, from the first solve's passes: M a + nle
            tq.noalias() = data_.M.selfadjointView<Eigen::Upper>() * ac;
            tq += data_.nle;
          } else {
            qc.noalias() = Sc * q;
            vc.noalias() = Sc * qd;
            tq = pin::rnea(law.model_, law.aux_, qc, vc, ac);
          }
          wanted.noalias() = Sc.transpose() * tq;
          if (compensation) {
            vc.noalias() = Sc * qd;
            friction_torques(*compensation, vc, fc);
            wanted.noalias() -= Sc.transpose() * fc;
          }
          tau = cap ? Vec3(wanted.cwiseMax(-*cap).cwiseMin(*cap)) : wanted;
          for (int i = 0; i < 3; ++i) tau9[motor[i]] = tau[i];
          tau_out.row(k) = tau.transpose();
          wanted_out.row(k) = wanted.transpose();
        }
        solved(v, a0);
        if (friction) fric_out.row(k) = fr.transpose();
        theta.row(k) = th.transpose();
        vel.row(k) = v.transpose();
        acc.row(k) = a0.transpose();
        // the momentum rate (as Pinocchio's computeCentroidalMomentumTimeVariation gives it, without a pass of its
        // own) from the passes over the tree of a0's solve, which leave in data_ the bias forces
        // of[0] = sum Y (a_bias - g) + v x* Y v and dFda, whose product with a0 is the composite inertias'
        // share: their sum with gravity's part added back, moved from the origin to the centre of mass
        const pin::Force rate = pin::Force(data_.dFda * a0) + data_.of[0] + data_.oYcrb[0] * model_.gravity;
        const Vec3 c = data_.oYcrb[0].lever();
        dp.row(k) = rate.linear().transpose();
        dh.row(k) = (rate.angular() - c.cross(rate.linear())).transpose();
        com.row(k) = c.transpose();
        if (!a0.allFinite()) {  // singular: stop here, Python reports it
          rows = k + 1;
          break;
        }
        if (k == n1 - 1) break;
        // RK4 over one control period with the torque held
        v1 = v + 0.5 * dt * a0;
        th_s = th + 0.5 * dt * v;
        dynamics(th_s, v1, a1);
        v2 = v + 0.5 * dt * a1;
        th_s = th + 0.5 * dt * v1;
        dynamics(th_s, v2, a2);
        v3 = v + dt * a2;
        th_s = th + dt * v2;
        dynamics(th_s, v3, a3);
        th += dt / 6.0 * (v + 2.0 * v1 + 2.0 * v2 + v3);
        v += dt / 6.0 * (a0 + 2.0 * a1 + 2.0 * a2 + a3);
      }
    }
    py::dict out;
    out["theta"] = Rows(theta.topRows(rows));
    out["v"] = Rows(vel.topRows(rows));
    out["a"] = Rows(acc.topRows(rows));
    out["tau"] = Rows(tau_out.topRows(rows));
    out["tau_wanted"] = Rows(wanted_out.topRows(rows));
    out["momentum_rate_linear"] = Rows(dp.topRows(rows));
    out["momentum_rate_angular"] = Rows(dh.topRows(rows));
    out["com"] = Rows(com.topRows(rows));
    out["friction"] = Rows(fric_out.topRows(rows));
    out["proximal_passes"] = pass_counts;  // solves per number of proximal passes (index: passes)
    return out;
  }

 private:
  using Pass1 = pin::ContactAndImpulseDynamicsForwardStep<double, 0, pin::JointCollectionDefaultTpl, Vec, Vec, true>;
  using Pass2 = pin::ContactAndImpulseDynamicsBackwardStep<double, 0, pin::JointCollectionDefaultTpl, true>;

  // pin::constraintDynamics up to its proximal loop, at angles th [rad] and rates v [rad/s]: the passes over the
  // tree (data_.M's upper triangle with the armature, data_.nle, the composite inertias oYcrb and bias forces of,
  // dFda), the closures' kinematics, the KKT factorisation with mu and the closures' right-hand side (their drift
  // and Baumgarte terms). The closures are all CONTACT_3D in LOCAL frames (the constructor makes them so), the
  // one branch of Pinocchio's code written here.
  void prepare(const Vec& th, const Vec& v) {
    data_.oYcrb[0].setZero();
    data_.of[0].setZero();
    data_.oa[0].setZero();
    data_.ov[0].setZero();
    for (pin::JointIndex i = 1; i < static_cast<pin::JointIndex>(model_.njoints); ++i)
      Pass1::run(model_.joints[i], data_.joints[i], Pass1::ArgsType(model_, data_, th, v));
    for (pin::JointIndex i = static_cast<pin::JointIndex>(model_.njoints - 1); i > 0; --i)
      Pass2::run(model_.joints[i], Pass2::ArgsType(model_, data_));
    data_.M.diagonal() += model_.armature;
    pin::calc(model_, data_, cms_, cds_);
    data_.constraint_chol.compute(model_, data_, cms_, cds_, mu_);
    Eigen::Index row = 0;
    for (std::size_t c = 0; c < cms_.size(); ++c) {
      const pin::RigidConstraintModel& cm = cms_[c];
      pin::RigidConstraintData& cd = cds_[c];
      const auto j1 = cm.joint1_id, j2 = cm.joint2_id;
      const auto& corrector = cm.m_baumgarte_parameters;
      if (j1 > 0) cd.contact1_velocity = cd.oMc1.actInv(data_.ov[j1]); else cd.contact1_velocity.setZero();
      if (j2 > 0) cd.contact2_velocity = cd.oMc2.actInv(data_.ov[j2]); else cd.contact2_velocity.setZero();
      const auto& vc1 = cd.contact1_velocity;
      const auto& vc2 = cd.contact2_velocity;
      cd.contact_placement_error.linear() = -cd.c1Mc2.translation();
      cd.contact_placement_error.angular().setZero();
      cd.contact_velocity_error.linear() = vc1.linear() - cd.c1Mc2.rotation() * vc2.linear();
      cd.contact_velocity_error.angular().setZero();
      auto& err = cd.contact_acceleration_error;
      if (corrector.Kp == 0.0 && corrector.Kd == 0.0) {
        err.setZero();
      } else {
        err.linear().noalias() = -(corrector.Kp * cd.contact_placement_error.linear()) -
                                 (corrector.Kd * cd.contact_velocity_error.linear());
        err.angular().setZero();
      }
      auto& acc1 = cd.contact1_acceleration_drift;
      auto& acc2 = cd.contact2_acceleration_drift;
      acc1 = cd.oMc1.actInv(data_.oa[j1]);
      acc1.linear() += vc1.angular().cross(vc1.linear());
      acc1.angular().setZero();
      const Vec3 t2 = cd.oMc2.translation();
      acc2.linear().noalias() = cd.oMc1.rotation().transpose() *
                                (data_.oa[j2].linear() + data_.oa[j2].angular().cross(t2) +
                                 data_.ov[j2].angular().cross(data_.ov[j2].linear() + data_.ov[j2].angular().cross(t2)));
      acc2.angular().setZero();
      data_.primal_rhs_contact.segment<3>(row) = -acc1.linear() + acc2.linear() + err.linear() +
                                                 cd.contact_acceleration_desired.linear();
      row += 3;
    }
  }

  // pin::constraintDynamics' proximal loop on the prepared stage, under tree torques tau [N m]: from zero
  // multipliers, passes until the multipliers' error is within the accuracy (infinity norms, their units), at
  // most max_passes; returns the accelerations [rad/s^2] (data_.ddq). Pinocchio stops when a pass changes them by
  // at most the accuracy; here also when the error the passes leave, estimated from their contraction (the ratio
  // rho of the last two changes: change rho / (1 - rho)), is: with mu = 1e-12 the second pass, where
  // Pinocchio's criterion takes a third that changes nothing.
  const Vec& solve(const Vec& tau) {
    auto& x = data_.primal_dual_contact_solution;
    auto& prox = data_.lambda_c_prox;
    const Eigen::Index m = data_.constraint_chol.constraintDim();
    prox.setZero();
    passes_ = 0;
    double last = 0.0;
    while (passes_ < max_passes_) {
      ++passes_;
      x.head(m) = data_.primal_rhs_contact + prox * mu_;
      x.tail(model_.nv) = tau - data_.nle;
      data_.constraint_chol.solveInPlace(x);
      const double change = (x.head(m) + prox).lpNorm<Eigen::Infinity>();
      prox = -x.head(m);
      if (change <= accuracy_ || (passes_ > 1 && change < last && change * change <= accuracy_ * (last - change)))
        break;
      last = change;
    }
    data_.ddq = x.tail(model_.nv);
    return data_.ddq;
  }

  static void check_friction(const std::optional<Friction>& f, int nv, const char* name) {
    if (!f) return;
    const auto& [c, visc, eps] = *f;
    if (c.size() != nv || visc.size() != nv || !(eps > 0))
      throw std::invalid_argument(std::string("run: ") + name + " has one Coulomb and one viscous value per joint "
                                  "and a smoothing > 0");
  }

  void check_size(const Vec& x, const char* name) const {
    if (x.size() != model_.nv) throw std::invalid_argument(std::string(name) + " must have nv entries");
  }

  pin::Model model_;
  pin::Data data_, aux_;
  std::vector<pin::RigidConstraintModel> cms_;
  std::vector<pin::RigidConstraintData> cds_;
  double accuracy_, mu_;  // the proximal passes' relative accuracy [-] and mu [the multipliers' inverse units]
  int max_passes_, passes_ = 0;
  pin::ProximalSettings prox_;
};

}  // namespace

PYBIND11_MODULE(_simloop, m) {
  m.doc() = "The closed-loop simulation's control loop, compiled (see zrm_pin.simulation).";
  py::class_<ClosedLoop>(m, "ClosedLoop")
      .def(py::init<const std::vector<int>&, const std::vector<Mat4>&, const std::vector<Inertia10>&, const Vec3&,
                    const std::vector<Closure>&, double, double, double, double, int, const Vec&>(),
           py::arg("parents"), py::arg("placements"), py::arg("inertias"), py::arg("gravity"), py::arg("closures"),
           py::arg("baumgarte_kp"), py::arg("baumgarte_kd"), py::arg("accuracy"), py::arg("mu"), py::arg("max_iter"),
           py::arg("armature"))
      .def_property_readonly("nv", &ClosedLoop::nv)
      .def("acceleration", &ClosedLoop::acceleration, py::arg("theta"), py::arg("v"), py::arg("tau"))
      .def("pinocchio_acceleration", &ClosedLoop::pinocchio_acceleration, py::arg("theta"), py::arg("v"),
           py::arg("tau"))
      .def_property_readonly("passes", &ClosedLoop::passes)
      .def_property_readonly("pinocchio_iterations", &ClosedLoop::pinocchio_iterations)
      .def("run", &ClosedLoop::run, py::arg("S"), py::arg("motor"), py::arg("q_ref"), py::arg("qd_ref"),
           py::arg("qdd_ref"), py::arg("dt"), py::arg("Kp"), py::arg("Kd"), py::arg("cap"), py::arg("control"),
           py::arg("controller") = nullptr, py::arg("S_controller") = py::none(), py::arg("friction") = py::none(),
           py::arg("compensation") = py::none());
}
