// The whole-body QP's tick in C++ (thesis §5.3.1, Eq. 5.5-5.19): the arithmetic of
// control/wbc_qp.py and control/tasks/, compiled.
//
// Python (control/wbc/native/kernel.py) owns every decision: it builds the WbcQP, whose constructor
// computes the weights, gains, constant rows and bounds, and hands those numbers to this kernel by
// name (wbc_set). Per tick the kernel updates Pinocchio at (q, v), fills the problem exactly as
// WbcQP._assemble and the tasks' fill do (same rows, same order, same units), solves it with
// proxsuite dense (the same warm start, cold retry and iteration caps as WbcQP.solve) and returns
// the solution. By default it solves over the equalities' null space (X = X_0 + Z z, the
// twin of control/wbc/equality_elimination.py), the full problem where they lose rank. Plain C ABI
// for ctypes: no Python headers, no binding library.
//
// It also runs the base-state estimator's tick (estimation/base_state.py: IMU orientation, leg
// odometry, F/T contacts with hysteresis), `wbc_estimate`, in a kernel of its own.
//
// Buffers (double, C order), sizes from wbc_sizes:
//   estimate in:  joint positions (nj), velocities (nj) in model order, IMU quaternion xyzw 4,
//        IMU angular velocity 3, left F/T force 3, torque 3, right F/T force 3, torque 3
//   estimate out: q (nq), v (nv), contact 2, sole wrenches 12, base position 3, quaternion 4,
//        linear velocity 3, angular velocity (world) 3, CoM 3, CoM velocity 3,
//        per sole position 3, quaternion xyzw 4
//   in:  q (nq), v (nv), p_com 3, v_com 3, a_com 3, R_base 9 (row-major),
//        per foot (left, right): position 3, quaternion xyzw 4, twist 6, acceleration 6,
//        contact 2 (0/1), q_posture nj
//   out: status (proxsuite's QPSolverOutput; kNotFinite: "solved" to a non-finite x), iterations,
//        primal residual, dual residual, dynamics time, assembly time, solve time [s],
//        x (nx), tau (nj), task errors (7),
//        per sole: translation 3, rotation 9 (row-major),
//        App. A command (joint_command.py at reset_gain 1; zeros unless `cmd_dt` is set):
//        q_ref nj, v_ref nj, tau_ref nj
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#include <proxsuite/proxqp/dense/dense.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <string>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
namespace pq = proxsuite::proxqp;

constexpr double kInf = 1e20;  // proxsuite's "no bound" (as wbc_qp._INF)
constexpr int kWrenchRows = 11;  // contact_geometry.WRENCH_ROWS
constexpr int kTasks = 7;  // com, base, l_foot, r_foot, posture, force, torque
constexpr double kNotFinite = 6.0;  // status: proxsuite solved, x not finite (after its enum)

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// y <- (I - tau v v^T) y over len + 1 entries, v = [1; x[1..len]]
inline void reflect(const double* x, double tau, double* y, int len) {
  double w = y[0];
  for (int i = 1; i <= len; ++i) w += x[i] * y[i];
  w *= tau;
  y[0] -= w;
  for (int i = 1; i <= len; ++i) y[i] -= w * x[i];
}

// Householder QR in place, LAPACK dgeqr2's convention (numpy.linalg.qr's): H_k = I - tau_k v_k
// v_k^T, v_k = [1; below the diagonal], R_kk = -sign(alpha) |x|. Plain loops: at the WBC's size
// (30 x 18) they are faster than Eigen's HouseholderQR and HouseholderSequence.
void householder_qr(MatrixXd& a, VectorXd& tau) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  for (int k = 0; k < m; ++k) {
    double* x = &a(k, k);
    const int len = n - k - 1;
    double sigma = 0.0;
    for (int i = 1; i <= len; ++i) sigma += x[i] * x[i];
    const double alpha = x[0];
    if (sigma <= std::numeric_limits<double>::min()) {  // nothing below the diagonal
      tau[k] = 0.0;
      continue;
    }
    const double norm = std::sqrt(alpha * alpha + sigma);
    const double beta = alpha >= 0.0 ? -norm : norm;
    const double scale = 1.0 / (alpha - beta);
    for (int i = 1; i <= len; ++i) x[i] *= scale;
    tau[k] = (beta - alpha) / beta;
    x[0] = beta;
    for (int j = k + 1; j < m; ++j) reflect(x, tau[k], &a(k, j), len);
  }
}

// y <- Q y, or Q^T y, for Q = H_0 ... H_{m-1} of householder_qr(a, tau)
void apply_q(const MatrixXd& a, const VectorXd& tau, Eigen::Ref<MatrixXd> y, bool transpose) {
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
  for (int s = 0; s < m; ++s) {
    const int k = transpose ? s : m - 1 - s;
    if (tau[k] == 0.0) continue;
    for (int j = 0; j < y.cols(); ++j) reflect(&a(k, k), tau[k], &y(k, j), n - k - 1);
  }
}

struct Kernel {
  pinocchio::Model model;
  pinocchio::Data data;
  int nq = 0, nv = 0, nj = 0, nx = 0, neq = 0, nin = 0, n_rows = 0, n_limits = 0;
  int sole[2] = {0, 0}, base = 0;
  std::map<std::string, VectorXd> p;  // named constants from Python (wbc_set)
  // the problem, in proxsuite's column-major storage
  MatrixXd T, H, A, C, J, J_wa;
  VectorXd r, g, b, l, u, x, wrenches, tau_bias;
  // its null-space form (EqualityElimination): A^T = Q R, X = x0 + Z z
  MatrixXd QR, Y, TZ, RZ, H_z, C_z;  // QR: householder_qr of A^T; Y = Q [0 w; I 0] = [Z x0]
  VectorXd tau, x0, g_z, l_z, u_z, Cx0, Tx0, Rx0;
  std::unique_ptr<pq::dense::QP<double>> solver, reduced;  // full and null-space, by finish()
  pq::dense::QP<double>* warm = nullptr;  // the solver of the last success
  bool eliminate = true, eliminated = false, failed = false;
  int contact[2] = {-1, -1};
  double errors[kTasks] = {0, 0, 0, 0, 0, 0, 0};

  Kernel(const std::string& serialized, int n_limits_, int l_sole, int r_sole) {
    sole[0] = l_sole;
    sole[1] = r_sole;
    model.loadFromString(serialized);
    data = pinocchio::Data(model);
    nq = model.nq;
    nv = model.nv;
    nj = nv - 6;
    nx = nv + 12;
    neq = 18;
    n_limits = n_limits_;
    nin = nj + 2 * kWrenchRows + n_limits;
    n_rows = 6 + 3 + 6 + 6 + nj + 12 + nj;
    T = MatrixXd::Zero(n_rows, nx);
    r = VectorXd::Zero(n_rows);
    H = MatrixXd::Zero(nx, nx);
    g = VectorXd::Zero(nx);
    A = MatrixXd::Zero(neq, nx);
    b = VectorXd::Zero(neq);
    C = MatrixXd::Zero(nin, nx);
    l = VectorXd::Constant(nin, -kInf);
    u = VectorXd::Constant(nin, kInf);
    x = VectorXd::Zero(nx);
    QR = MatrixXd::Zero(nx, neq);
    Y = MatrixXd::Zero(nx, nx - neq + 1);
    tau = VectorXd::Zero(neq);
    TZ = MatrixXd::Zero(n_rows, nx - neq);
    RZ = MatrixXd::Zero(nx, nx - neq);
    Tx0 = VectorXd::Zero(n_rows);
    Rx0 = VectorXd::Zero(nx);
    H_z = MatrixXd::Zero(nx - neq, nx - neq);
    C_z = MatrixXd::Zero(nin, nx - neq);
    x0 = VectorXd::Zero(nx);
    g_z = VectorXd::Zero(nx - neq);
    l_z = VectorXd::Zero(nin);
    u_z = VectorXd::Zero(nin);
    Cx0 = VectorXd::Zero(nin);
    J = MatrixXd::Zero(12, nv);
    J_wa = MatrixXd::Zero(6, nv);
    wrenches = VectorXd::Zero(12);
    tau_bias = VectorXd::Zero(nj);
  }

  std::unique_ptr<pq::dense::QP<double>> make_solver(int n, int n_eq) const {  // _proxsuite_qp
    auto qp = std::make_unique<pq::dense::QP<double>>(n, n_eq, nin);
    qp->settings.initial_guess = pq::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
    qp->settings.eps_abs = scalar("eps_abs");
    qp->settings.eps_rel = 0.0;
    qp->settings.max_iter = static_cast<int>(scalar("max_iter"));
    qp->settings.max_iter_in = static_cast<int>(scalar("max_iter_in"));
    qp->settings.verbose = false;
    return qp;
  }

  const VectorXd& get(const char* name) const {
    auto it = p.find(name);
    if (it == p.end()) throw std::out_of_range(std::string("constant not set: ") + name);
    return it->second;
  }
  double scalar(const char* name) const { return get(name)[0]; }

  void finish() {
    // the constant rows of C (contact wrenches, joint-acceleration selection) come from Python
    const VectorXd& c = get("C");
    C = Eigen::Map<const RowMatX>(c.data(), nin, nx);
    base = static_cast<int>(scalar("base"));
    eliminate = scalar("eliminate") != 0.0;
    solver = make_solver(nx, neq);
    reduced = make_solver(nx - neq, 0);
    // constant task rows: posture (a scaled joint selection), force (lambda / m g)
    const VectorXd& sw_posture = get("posture_sqrt_w");
    int row = 6 + 3 + 6 + 6;
    for (int k = 0; k < nj; ++k) T(row + k, 6 + k) = sw_posture[k];
    row += nj;
    T.block(row, nv, 12, 12) = scalar("force_scale") * MatrixXd::Identity(12, 12);
  }

  // -- estimator (BaseStateEstimator.step) --------------------------------------------------

  bool est_initialised = false;
  int est_contact[2] = {0, 0};
  bool has_anchor[2] = {false, false};
  Eigen::Vector3d anchor[2], p_base = Eigen::Vector3d::Zero(), v_base = Eigen::Vector3d::Zero();

  void estimator_reset() {
    est_initialised = false;
    has_anchor[0] = has_anchor[1] = false;
    est_contact[0] = est_contact[1] = 0;
  }

  // 0, or 1 if a sensor value is not finite (nothing changed then)
  int estimate(const double* in, double* out) {
    const int n = nj;
    double sum = 0.0;
    for (int k = 0; k < 2 * n + 19; ++k) sum += in[k];
    if (!std::isfinite(sum)) return 1;
    const double *quat_imu = in + 2 * n, *omega_imu = in + 2 * n + 4, *ft = in + 2 * n + 7;
    const VectorXd& X_feet = get("est_X_feet");  // (12, 12) row-major
    Eigen::Matrix<double, 12, 1> wrench =
        Eigen::Map<const Eigen::Matrix<double, 12, 12, Eigen::RowMajor>>(X_feet.data()) *
        Eigen::Map<const Eigen::Matrix<double, 12, 1>>(ft);
    const double on = scalar("est_on_force"), off = scalar("est_off_force");
    for (int i = 0; i < 2; ++i) {  // ContactDetector.update
      const double f = wrench[6 * i + 2];
      est_contact[i] = (f > on || (est_contact[i] && f >= off)) ? 1 : 0;
    }
    const VectorXd& qib = get("est_quat_imu_base");  // xyzw
    const Eigen::Quaterniond quat_base =
        Eigen::Quaterniond(quat_imu[3], quat_imu[0], quat_imu[1], quat_imu[2]).normalized() *
        Eigen::Quaterniond(qib[3], qib[0], qib[1], qib[2]);
    const Eigen::Matrix3d R = quat_base.toRotationMatrix();
    const VectorXd& R_bi = get("est_R_base_imu");  // row-major
    const Eigen::Vector3d omega =
        Eigen::Map<const RowMat3>(R_bi.data()) * Eigen::Map<const Eigen::Vector3d>(omega_imu);
    Eigen::Map<VectorXd> q0(out, nq), v0(out + nq, nv);
    q0.head<3>().setZero();
    q0.segment<4>(3) = quat_base.coeffs();
    q0.tail(n) = Eigen::Map<const VectorXd>(in, n);
    v0.head<3>().setZero();
    v0.segment<3>(3) = omega;
    v0.tail(n) = Eigen::Map<const VectorXd>(in + n, n);
    pinocchio::centerOfMass(model, data, q0, v0);
    const Eigen::Vector3d rel_l = pinocchio::updateFramePlacement(model, data, sole[0]).translation();
    const Eigen::Vector3d rel_r = pinocchio::updateFramePlacement(model, data, sole[1]).translation();
    const double dt = scalar("est_dt"), alpha = scalar("est_alpha");
    const int* c = est_contact;
    if (!est_initialised) {
      p_base = -0.5 * (rel_l + rel_r);
      v_base.setZero();
      has_anchor[0] = c[0];
      has_anchor[1] = c[1];
      anchor[0] = p_base + rel_l;
      anchor[1] = p_base + rel_r;
      est_initialised = true;
    }
    auto velocity = [&](int i) {
      return pinocchio::getFrameVelocity(model, data, sole[i], pinocchio::LOCAL_WORLD_ALIGNED)
          .linear()
          .eval();
    };
    Eigen::Vector3d p, v_raw;
    if (c[0] || c[1]) {
      if (has_anchor[0] != bool(c[0]) || has_anchor[1] != bool(c[1])) {  // re-anchor
        const Eigen::Vector3d predicted = p_base + dt * v_base;
        has_anchor[0] = c[0];
        has_anchor[1] = c[1];
        anchor[0] = predicted + rel_l;
        anchor[1] = predicted + rel_r;
      }
      if (c[0] && c[1]) {
        p = 0.5 * (anchor[0] + anchor[1] - rel_l - rel_r);
        v_raw = -0.5 * (velocity(0) + velocity(1));
      } else {
        const int i = c[0] ? 0 : 1;
        p = anchor[i] - (i == 0 ? rel_l : rel_r);
        v_raw = -velocity(i);
      }
    } else {  // flight: ballistic dead reckoning
      has_anchor[0] = has_anchor[1] = false;
      v_raw = v_base + dt * model.gravity.linear();
      p = p_base + dt * v_raw;
    }
    const Eigen::Vector3d v_new = alpha >= 1.0 ? v_raw : Eigen::Vector3d(v_base + alpha * (v_raw - v_base));
    p_base = p;
    v_base = v_new;
    q0.head<3>() = p;
    v0.head<3>() = R.transpose() * v_new;
    double* o = out + nq + nv;
    o[0] = c[0];
    o[1] = c[1];
    Eigen::Map<Eigen::Matrix<double, 12, 1>> wrench_out(o + 2);
    wrench_out = wrench;
    o += 14;
    Eigen::Map<Eigen::Vector3d> position(o), v_out(o + 7), omega_out(o + 10), com(o + 13),
        vcom(o + 16);
    Eigen::Map<Eigen::Vector4d> quat(o + 3);
    position = p;
    quat = q0.segment<4>(3);
    v_out = v_new;
    omega_out = R * omega;
    com = p + data.com[0];
    vcom = v_new + data.vcom[0];
    o += 19;
    for (int i = 0; i < 2; ++i, o += 7) {
      const pinocchio::SE3& X = data.oMf[sole[i]];
      Eigen::Map<Eigen::Vector3d> sole_p(o);
      Eigen::Map<Eigen::Vector4d> sole_q(o + 3);
      sole_p = X.translation() + p;
      sole_q = Eigen::Quaterniond(X.rotation()).coeffs();
    }
    return 0;
  }

  // -- assembly (WbcQP._assemble) ------------------------------------------------------------

  void set_contact(const int c[2]) {
    for (int i = 0; i < 2; ++i) {
      const int r0 = nj + i * kWrenchRows;
      A.middleRows(6 + 6 * i, 6).setZero();
      b.segment(6 + 6 * i, 6).setZero();
      if (c[i]) {
        l.segment(r0, 10).setConstant(-kInf);
        u.segment(r0, 10).setZero();
        l[r0 + 10] = scalar("min_normal_force");
        u[r0 + 10] = kInf;
      } else {
        A.block(6 + 6 * i, nv + 6 * i, 6, 6).setIdentity();
        l.segment(r0, kWrenchRows).setConstant(-kInf);
        u.segment(r0, kWrenchRows).setConstant(kInf);
      }
      contact[i] = c[i];
    }
  }

  void joint_limit_bounds(const Eigen::Ref<const VectorXd>& qj,
                          const Eigen::Ref<const VectorXd>& vj) {
    const double D = scalar("limit_horizon"), brake = scalar("limit_braking");
    const VectorXd &q_min = get("q_min"), &q_max = get("q_max");
    for (int k = 0; k < nj; ++k) {
      double lower = std::sqrt(std::max(qj[k] - q_min[k], 0.0) * 2.0 * brake);
      lower = std::min(-(lower + vj[k]) / D, brake);
      double upper = std::sqrt(std::max(q_max[k] - qj[k], 0.0) * 2.0 * brake);
      upper = std::max((upper - vj[k]) / D, -brake);
      l[nin - nj + k] = lower;
      u[nin - nj + k] = upper;
    }
  }

  void assemble(const double* in) {
    Eigen::Map<const VectorXd> q(in, nq), v(in + nq, nv);
    const double* t = in + nq + nv;
    Eigen::Map<const Eigen::Vector3d> p_des(t), v_des(t + 3), a_des(t + 6);
    Eigen::Map<const RowMat3> R_des(t + 9);
    const double* feet = t + 18;
    const int c[2] = {feet[38] != 0.0, feet[39] != 0.0};
    Eigen::Map<const VectorXd> q_posture(feet + 40, nj);

    // tau = S (M a + h - J_c^T lambda)   (5.8): the torque rows of C
    J.setZero();
    pinocchio::getFrameJacobian(model, data, sole[0], pinocchio::LOCAL, J.topRows(6));
    pinocchio::getFrameJacobian(model, data, sole[1], pinocchio::LOCAL, J.bottomRows(6));
    const MatrixXd& M = data.M;
    C.topLeftCorner(nj, nv) = M.bottomRows(nj);
    C.block(0, nv, nj, 12) = -J.rightCols(nj).transpose();
    tau_bias = data.nle.tail(nj);
    // floating-base dynamics (5.7)
    A.topLeftCorner(6, nv) = M.topRows(6);
    A.block(0, nv, 6, 12) = -J.leftCols(6).transpose();
    b.head(6) = -data.nle.head(6);
    if (c[0] != contact[0] || c[1] != contact[1]) set_contact(c);
    for (int i = 0; i < 2; ++i) {  // no slip (5.9)
      if (!c[i]) continue;
      A.block(6 + 6 * i, 0, 6, nv) = J.middleRows(6 * i, 6);
      b.segment(6 + 6 * i, 6) =
          -pinocchio::getFrameClassicalAcceleration(model, data, sole[i], pinocchio::LOCAL)
               .toVector();
    }
    const double damping = scalar("contact_damping");
    if (damping > 0.0) b.tail(12) -= damping * (A.block(6, 0, 12, nv) * v);
    const VectorXd& tau_max = get("tau_max");
    l.head(nj) = -tau_max - tau_bias;
    u.head(nj) = tau_max - tau_bias;
    if (n_limits) joint_limit_bounds(q.tail(nj), v.tail(nj));

    int row = 0;
    centroidal(row, v, p_des, v_des, a_des);
    row += 6;
    orientation(row, v, R_des);
    row += 3;
    for (int i = 0; i < 2; ++i, row += 6) foot(row, i, feet + 19 * i, c[i] != 0);
    posture(row, q, v, q_posture);
    row += nj;
    force(row, c);
    row += 12;
    torque(row);
  }

  // H = T^T T + eps D^2, g = -T^T r (WbcQP._full_objective)
  void full_objective() {
    H.noalias() = T.transpose() * T;
    H.diagonal() += get("reg");
    g.noalias() = -(T.transpose() * r);
  }

  // -- the null-space form (equality_elimination.py) -----------------------------------------

  // QR of A^T: Z and x0; false if A is rank-deficient (EqualityElimination.factor)
  bool factor() {
    QR = A.transpose();
    householder_qr(QR, tau);
    const auto diagonal = QR.diagonal().cwiseAbs();
    if (!(diagonal.minCoeff() > scalar("rank_tolerance") * diagonal.maxCoeff())) return false;
    const int nz = nx - neq;
    Y.setZero();
    Y.bottomLeftCorner(nz, nz).setIdentity();
    Y.col(nz).head(neq) =
        QR.topRows(neq).triangularView<Eigen::Upper>().transpose().solve(b);  // R_1^-T b
    apply_q(QR, tau, Y, false);
    x0 = Y.col(nz);
    return true;
  }

  // EqualityElimination.reduce, skipping the blocks of T and C that are zero by construction:
  // the motion tasks' rows (centroidal, orientation, feet) have no lambda columns, the posture
  // rows are a scaled joint selection, the force rows have only lambda columns, the torque rows
  // are the scaled torque rows of C; C's wrench rows have only lambda columns, its joint-limit
  // rows select q_ddot of the joints.
  void reduce() {
    const int nz = nx - neq, n_motion = 6 + 3 + 12, posture_row = n_motion;
    const int force_row = posture_row + nj, torque_row = force_row + 12;
    const auto Z = Y.leftCols(nz);
    C_z.topRows(nj).noalias() = C.topRows(nj) * Z;
    C_z.middleRows(nj, 2 * kWrenchRows).noalias() =
        C.block(nj, nv, 2 * kWrenchRows, 12) * Z.bottomRows(12);
    if (n_limits) C_z.bottomRows(nj) = Z.middleRows(6, nj);
    TZ.topRows(n_motion).noalias() = T.topLeftCorner(n_motion, nv) * Z.topRows(nv);
    TZ.middleRows(posture_row, nj) = get("posture_sqrt_w").asDiagonal() * Z.middleRows(6, nj);
    TZ.middleRows(force_row, 12).noalias() = T.block(force_row, nv, 12, 12) * Z.bottomRows(12);
    TZ.middleRows(torque_row, nj) = get("torque_scale").asDiagonal() * C_z.topRows(nj);
    const VectorXd& reg = get("reg");
    RZ = reg.cwiseSqrt().asDiagonal() * Z;
    H_z.setZero();  // (T Z)^T (T Z) + (D Z)^T (D Z), eps D^2 = diag(reg): lower half, mirrored
    H_z.selfadjointView<Eigen::Lower>().rankUpdate(TZ.transpose());
    H_z.selfadjointView<Eigen::Lower>().rankUpdate(RZ.transpose());
    H_z.triangularView<Eigen::StrictlyUpper>() = H_z.transpose();
    Tx0.noalias() = T * x0;
    Tx0 -= r;
    g_z.noalias() = TZ.transpose() * Tx0;
    Rx0 = reg.cwiseProduct(x0);
    g_z.noalias() += Z.transpose() * Rx0;
    Cx0.noalias() = C * x0;
    l_z = l - Cx0;
    u_z = u - Cx0;
  }

  // y with A^T y = -(H x + g + C^T z) (EqualityElimination.equality_multipliers)
  VectorXd equality_multipliers(const VectorXd& z) {
    full_objective();
    VectorXd s = -(H * x + g + C.transpose() * z);
    apply_q(QR, tau, s, true);
    return QR.topRows(neq).triangularView<Eigen::Upper>().solve(s.head(neq));
  }

  // -- tasks (control/tasks/) ----------------------------------------------------------------

  void centroidal(int row, const Eigen::Ref<const VectorXd>& v, const Eigen::Vector3d& p_des,
                  const Eigen::Vector3d& v_des, const Eigen::Vector3d& a_des) {
    const VectorXd& sw = get("com_sqrt_w");
    const double mass = scalar("mass"), kp = scalar("com_kp"), kd = scalar("com_kd");
    const double kd_ang = scalar("com_kd_angular");
    const Eigen::Vector3d e = p_des - data.com[0];
    Eigen::Matrix<double, 6, 1> ref;
    ref.head<3>() = sw.head(3).cwiseProduct(a_des + kp * e + kd * (v_des - data.vcom[0]));
    ref.tail<3>() = (-kd_ang / mass) * sw.tail(3).cwiseProduct(data.hg.angular());
    const Eigen::Matrix<double, 6, 1> drift = data.dAg * v;
    r.segment<6>(row) = ref - (sw / mass).cwiseProduct(drift);
    T.block(row, 0, 6, nv) = (sw / mass).asDiagonal() * data.Ag;
    errors[0] = e.norm();
  }

  void orientation(int row, const Eigen::Ref<const VectorXd>& v, const RowMat3& R_des) {
    const double sw = scalar("base_sqrt_w"), kp = scalar("base_kp"), kd = scalar("base_kd");
    const Eigen::Matrix3d R = data.oMf[base].rotation();
    const Eigen::Vector3d e = pinocchio::log3(Eigen::Matrix3d(R_des * R.transpose()));
    if (scalar("base_on_base") != 0.0) {
      T.block(row, 3, 3, 3) = sw * R;
      r.segment<3>(row) = -sw * kd * (R * v.segment<3>(3)) + sw * kp * e;
    } else {
      J_wa.setZero();
      pinocchio::getFrameJacobian(model, data, base, pinocchio::LOCAL_WORLD_ALIGNED, J_wa);
      const pinocchio::Motion twist =
          pinocchio::getFrameVelocity(model, data, base, pinocchio::LOCAL_WORLD_ALIGNED);
      const pinocchio::Motion drift_motion = pinocchio::getFrameClassicalAcceleration(
          model, data, base, pinocchio::LOCAL_WORLD_ALIGNED);
      const Eigen::Vector3d omega = twist.angular(), drift = drift_motion.angular();
      T.block(row, 0, 3, nv) = sw * J_wa.bottomRows(3);
      r.segment<3>(row) = sw * (kp * e - kd * omega - drift);
    }
    errors[1] = e.norm();
  }

  void foot(int row, int side, const double* target, bool in_contact) {
    if (in_contact) {
      T.middleRows(row, 6).setZero();
      r.segment<6>(row).setZero();
      errors[2 + side] = 0.0;
      return;
    }
    const double sw = scalar("foot_sqrt_w"), kp = scalar("foot_kp"), kd = scalar("foot_kd");
    const pinocchio::SE3& X = data.oMf[sole[side]];
    Eigen::Map<const Eigen::Vector3d> position(target);
    const Eigen::Quaterniond quat(target[6], target[3], target[4], target[5]);
    Eigen::Map<const Eigen::Matrix<double, 6, 1>> twist_des(target + 7), acc_des(target + 13);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = position - X.translation();
    e.tail<3>() = pinocchio::log3(
        Eigen::Matrix3d(quat.normalized().toRotationMatrix() * X.rotation().transpose()));
    const auto frame = static_cast<pinocchio::FrameIndex>(sole[side]);
    const Eigen::Matrix<double, 6, 1> twist =
        pinocchio::getFrameVelocity(model, data, frame, pinocchio::LOCAL_WORLD_ALIGNED).toVector();
    const Eigen::Matrix<double, 6, 1> drift =
        pinocchio::getFrameClassicalAcceleration(model, data, frame, pinocchio::LOCAL_WORLD_ALIGNED)
            .toVector();
    J_wa.setZero();
    pinocchio::getFrameJacobian(model, data, frame, pinocchio::LOCAL_WORLD_ALIGNED, J_wa);
    T.block(row, 0, 6, nv) = sw * J_wa;
    T.block(row, nv, 6, 12).setZero();
    r.segment<6>(row) = sw * (acc_des + kp * e + kd * (twist_des - twist) - drift);
    errors[2 + side] = e.head<3>().norm();
  }

  void posture(int row, const Eigen::Ref<const VectorXd>& q, const Eigen::Ref<const VectorXd>& v,
               const Eigen::Ref<const VectorXd>& q_posture) {
    const VectorXd &sw = get("posture_sqrt_w"), &kp = get("posture_kp"), &kd = get("posture_kd");
    const VectorXd e = q_posture - q.tail(nj);
    r.segment(row, nj) = sw.cwiseProduct(kp.cwiseProduct(e) - kd.cwiseProduct(v.tail(nj)));
    errors[4] = std::sqrt(e.squaredNorm() / nj);
  }

  void force(int row, const int c[2]) {
    // f_z and moments towards the distance shares (5.18); tangential rows split f_t by load
    const double weight = scalar("weight"), scale = scalar("force_scale");
    const double split = scalar("force_split");
    const VectorXd& centers = get("force_centers");  // (2, 3): sole centres, sole frames
    const pinocchio::SE3 &X_l = data.oMf[sole[0]], &X_r = data.oMf[sole[1]];
    const Eigen::Vector3d c_l = X_l.act(Eigen::Vector3d(centers.head<3>()));
    const Eigen::Vector3d c_r = X_r.act(Eigen::Vector3d(centers.tail<3>()));
    const Eigen::Vector3d& p_com = data.com[0];
    double fz[2] = {c[0] ? weight : 0.0, c[1] ? weight : 0.0};
    if (c[0] && c[1]) {
      const double d_l = std::hypot(p_com[0] - c_l[0], p_com[1] - c_l[1]);
      const double d_r = std::hypot(p_com[0] - c_r[0], p_com[1] - c_r[1]);
      const double share = d_l + d_r < 1e-9 ? 0.5 : d_r / (d_l + d_r);
      fz[0] = weight * share;
      fz[1] = weight * (1.0 - share);
    }
    Eigen::Matrix<double, 12, 1> w = Eigen::Matrix<double, 12, 1>::Zero();
    for (int i = 0; i < 2; ++i) {  // [f_z; m] = f_z [n_z; c x n], n = R^T e_z (the sole normal)
      const Eigen::Vector3d n = (i ? X_r : X_l).rotation().row(2).transpose();
      const Eigen::Vector3d centre = centers.segment<3>(3 * i);
      w[6 * i + 2] = fz[i] * n[2];
      w.segment<3>(6 * i + 3) = fz[i] * centre.cross(n);
    }
    r.segment<12>(row) = scale * w;
    double s_l = c[0] ? 1.0 : 0.0;
    if (c[0] && c[1]) {
      double load_l = std::max(wrenches[2], 0.0), load_r = std::max(wrenches[8], 0.0);
      if (load_l + load_r <= 0.0) {
        load_l = fz[0];
        load_r = fz[1];
      }
      s_l = load_l + load_r > 0.0 ? load_l / (load_l + load_r) : 0.5;
    }
    const double s_r = 1.0 - s_l, a = split * s_r, cc = split * s_l;
    const int j = nv + 6;
    T(row, nv) = T(row + 1, nv + 1) = a;
    T(row, j) = T(row + 1, j + 1) = -cc;
    T(row + 6, j) = T(row + 7, j + 1) = cc;
    T(row + 6, nv) = T(row + 7, nv + 1) = -a;
  }

  void torque(int row) {
    const VectorXd &scale = get("torque_scale"), &tau_des = get("torque_des");
    T.middleRows(row, nj) = scale.asDiagonal() * C.topRows(nj);
    r.segment(row, nj) = scale.cwiseProduct(tau_des - tau_bias);
  }

  // -- solve (WbcQP.solve) -------------------------------------------------------------------

  // the update + warm solve, or the solve from scratch (walkman_locomotion/proxsuite_restart.py)
  void solve(pq::dense::QP<double>& qp, bool cold) {
    if (cold) qp.settings.initial_guess = pq::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
    if (eliminated) {
      if (cold) qp.init(H_z, g_z, proxsuite::nullopt, proxsuite::nullopt, C_z, l_z, u_z);
      else qp.update(H_z, g_z, proxsuite::nullopt, proxsuite::nullopt, C_z, l_z, u_z);
    } else {
      if (cold) qp.init(H, g, A, b, C, l, u);
      else qp.update(H, g, A, b, C, l, u);
    }
    qp.solve();
    if (cold) qp.settings.initial_guess = pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
    if (eliminated) {
      x = x0;
      x.noalias() += Y.leftCols(nx - neq) * qp.results.x;
    } else {
      x = qp.results.x;
    }
  }

  bool solved(const pq::dense::QP<double>& qp) const {
    return qp.results.info.status == pq::QPSolverOutput::PROXQP_SOLVED && std::isfinite(x.sum());
  }

  void tick(const double* in, double* out) {
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::Map<const VectorXd> q(in, nq), v(in + nq, nv);
    pinocchio::computeAllTerms(model, data, q, v);
    pinocchio::updateFramePlacements(model, data);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    const double t_dynamics = seconds_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    assemble(in);
    eliminated = eliminate && factor();
    if (eliminated) {
      reduce();
    } else {
      full_objective();
    }
    const double t_assembly = seconds_since(t1);
    const auto t2 = std::chrono::steady_clock::now();
    auto& qp = eliminated ? *reduced : *solver;
    const bool is_warm = warm == &qp;  // after a failure, or a change of form: from scratch
    solve(qp, !is_warm);
    if (!solved(qp) && is_warm) solve(qp, true);  // the warm ALM's false infeasibility: retry
    failed = !solved(qp);
    warm = failed ? nullptr : &qp;
    const double t_solve = seconds_since(t2);
    const auto& info = qp.results.info;
    const bool not_finite = failed && info.status == pq::QPSolverOutput::PROXQP_SOLVED;
    out[0] = not_finite ? kNotFinite : static_cast<double>(info.status);
    out[1] = static_cast<double>(info.iter);
    out[2] = info.pri_res;
    out[3] = info.dua_res;
    out[4] = t_dynamics;
    out[5] = t_assembly;
    out[6] = t_solve;
    double* o = out + 7;
    Eigen::Map<VectorXd> x_out(o, nx), tau_out(o + nx, nj);
    x_out = x;
    if (!failed) {
      wrenches = x.tail(12);  // the force task's shares of the next tick
      tau_out.noalias() = C.topRows(nj) * x;
      tau_out += tau_bias;
    }
    o += nx + nj;
    std::memcpy(o, errors, sizeof(errors));
    o += kTasks;
    for (int i = 0; i < 2; ++i, o += 12) {
      const pinocchio::SE3& X = data.oMf[sole[i]];
      Eigen::Map<Eigen::Vector3d> translation(o);
      Eigen::Map<RowMat3> rotation(o + 3);
      translation = X.translation();
      rotation = X.rotation();
    }
    command(q, v, tau_out, o);
  }

  // App. A (JointCommandIntegrator.command at reset_gain 1): q_ref, v_ref integrated over one
  // period from the measured joints with the QP's q_ddot, tau_ref = tau + damping * q_dot.
  void command(const Eigen::Map<const VectorXd>& q, const Eigen::Map<const VectorXd>& v,
               const Eigen::Map<VectorXd>& tau, double* o) {
    Eigen::Map<VectorXd> q_ref(o, nj), v_ref(o + nj, nj), tau_ref(o + 2 * nj, nj);
    const auto dt_it = p.find("cmd_dt");
    if (failed || dt_it == p.end()) {
      q_ref.setZero();
      v_ref.setZero();
      tau_ref.setZero();
      return;
    }
    const double dt = dt_it->second[0];
    const auto q_j = q.tail(nj);
    const auto v_j = v.tail(nj);
    const auto a_j = x.segment(6, nj);
    q_ref = q_j + dt * v_j + (0.5 * dt * dt) * a_j;
    v_ref = v_j + dt * a_j;
    tau_ref = tau + get("cmd_damping").cwiseProduct(v_j);
  }
};

}  // namespace

#define WBC_API __attribute__((visibility("default")))

extern "C" {

// A kernel for a serialized Pinocchio model (pin.Model.saveToString), the number of joint-limit
// rows and the sole frame ids; NULL on failure, with the reason in `error` (error_size bytes).
WBC_API void* wbc_create(const char* model, long size, int n_limits, int l_sole, int r_sole,
                         char* error, long error_size) {
  try {
    return new Kernel(std::string(model, static_cast<size_t>(size)), n_limits, l_sole, r_sole);
  } catch (const std::exception& exc) {
    std::snprintf(error, static_cast<size_t>(error_size), "%s", exc.what());
    return nullptr;
  }
}

WBC_API void wbc_destroy(void* kernel) { delete static_cast<Kernel*>(kernel); }

// nq, nv, nx, n_eq, n_in, tick input and output sizes, estimate input and output sizes.
WBC_API void wbc_sizes(void* kernel, long* sizes) {
  const Kernel& k = *static_cast<Kernel*>(kernel);
  const long in = k.nq + k.nv + 18 + 2 * 19 + 2 + k.nj;
  const long out = 7 + k.nx + k.nj + kTasks + 24 + 3 * k.nj;
  const long est_in = 2 * k.nj + 19, est_out = k.nq + k.nv + 14 + 19 + 14;
  const long values[9] = {k.nq, k.nv, k.nx, k.neq, k.nin, in, out, est_in, est_out};
  std::memcpy(sizes, values, sizeof(values));
}

// A named constant (copied).
WBC_API void wbc_set(void* kernel, const char* name, const double* values, long n) {
  static_cast<Kernel*>(kernel)->p[name] = Eigen::Map<const VectorXd>(values, n);
}

// Builds the solver once every constant is set; 0, or -1 with the reason in `error`.
WBC_API int wbc_finish(void* kernel, char* error, long error_size) {
  try {
    static_cast<Kernel*>(kernel)->finish();
    return 0;
  } catch (const std::exception& exc) {
    std::snprintf(error, static_cast<size_t>(error_size), "missing constant or bad size: %s",
                  exc.what());
    return -1;
  }
}

// One tick: in -> out (layouts at the top of the file); 0, or -1 on an exception (`error`).
WBC_API int wbc_tick(void* kernel, const double* in, double* out, char* error, long error_size) {
  try {
    static_cast<Kernel*>(kernel)->tick(in, out);
    return 0;
  } catch (const std::exception& exc) {
    std::snprintf(error, static_cast<size_t>(error_size), "%s", exc.what());
    return -1;
  }
}

// The last assembled problem, C order: H (nx, nx), g, A (n_eq, nx), b, C (n_in, nx), l, u.
WBC_API void wbc_problem(void* kernel, double* H, double* g, double* A, double* b, double* C,
                         double* l, double* u) {
  Kernel& k = *static_cast<Kernel*>(kernel);
  k.full_objective();
  Eigen::Map<RowMatX>(H, k.nx, k.nx) = k.H;
  Eigen::Map<VectorXd>(g, k.nx) = k.g;
  Eigen::Map<RowMatX>(A, k.neq, k.nx) = k.A;
  Eigen::Map<VectorXd>(b, k.neq) = k.b;
  Eigen::Map<RowMatX>(C, k.nin, k.nx) = k.C;
  Eigen::Map<VectorXd>(l, k.nin) = k.l;
  Eigen::Map<VectorXd>(u, k.nin) = k.u;
}

// One estimator tick: in -> out (layouts at the top); 0, 1 (a sensor value not finite), -1
// (an exception, `error`).
WBC_API int wbc_estimate(void* kernel, const double* in, double* out, char* error,
                         long error_size) {
  try {
    return static_cast<Kernel*>(kernel)->estimate(in, out);
  } catch (const std::exception& exc) {
    std::snprintf(error, static_cast<size_t>(error_size), "%s", exc.what());
    return -1;
  }
}

// Forget odom (BaseStateEstimator.reset).
WBC_API void wbc_estimator_reset(void* kernel) { static_cast<Kernel*>(kernel)->estimator_reset(); }

// Dual variables of the last solve: y (n_eq), z (n_in).
WBC_API void wbc_multipliers(void* kernel, double* y, double* z) {
  Kernel& k = *static_cast<Kernel*>(kernel);
  if (k.eliminated) {
    Eigen::Map<VectorXd>(z, k.nin) = k.reduced->results.z;
    Eigen::Map<VectorXd>(y, k.neq) = k.equality_multipliers(k.reduced->results.z);
  } else {
    Eigen::Map<VectorXd>(y, k.neq) = k.solver->results.y;
    Eigen::Map<VectorXd>(z, k.nin) = k.solver->results.z;
  }
}

}  // extern "C"
