// pinocchio_bench.cpp -- Pinocchio's C++ algorithms on the robot described in a text file written
// by bench/pinmodel.py, timed with the same loop (timing.h) and the same input pools as the C harness.
//
//   pinocchio_bench MODEL check STATE        print rnea, crba, nle, g, aba, C, J, pose, J-dot q-dot, the
//                                            joint torque regressor and the dynamic parameters it is
//                                            over, the RNEA and ABA derivatives, at the state in STATE
//                                            (lines: q, qd, qdd, tau)
//   pinocchio_bench MODEL time POOLDIR [repeats] [target_us] [function]
//
// MODEL (whitespace separated):
//   gravity gx gy gz
//   joint R|P  R00 R01 R02 R10 R11 R12 R20 R21 R22  px py pz  mass  cx cy cz  Ixx Ixy Ixz Iyy Iyz Izz  armature
//       (placement of the joint frame in the parent joint frame; the joint moves about/along its z;
//        com and the inertia about the com in the joint frame)
//   tool R00 .. R22 px py pz                 (tool frame in the last joint frame)
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/frames-derivatives.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include <fstream>
#include <iomanip>
#include <iostream>
#include <string>

#include "timing.h"

namespace pin = pinocchio;
typedef pin::Model::SE3 SE3;

static void fail(const std::string &m)
{
    std::cerr << "pinocchio_bench: " << m << "\n";
    std::exit(2);
}

static SE3 read_se3(std::istream &in)
{
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) in >> R(r, c);
    in >> p(0) >> p(1) >> p(2);
    return SE3(R, p);
}

static pin::Model read_model(const char *path, pin::FrameIndex &tool)
{
    std::ifstream in(path);
    if (!in) fail(std::string("cannot open ") + path);
    pin::Model model;
    std::string key;
    pin::JointIndex parent = 0;
    std::vector<double> armature;
    bool have_tool = false;
    while (in >> key) {
        if (key == "gravity") {
            Eigen::Vector3d g;
            in >> g(0) >> g(1) >> g(2);
            model.gravity.linear(g);
            model.gravity.angular().setZero();
        } else if (key == "joint") {
            std::string type;
            in >> type;
            SE3 M = read_se3(in);
            double m, arm;
            Eigen::Vector3d c;
            Eigen::Matrix3d I;
            in >> m >> c(0) >> c(1) >> c(2);
            double ixx, ixy, ixz, iyy, iyz, izz;
            in >> ixx >> ixy >> ixz >> iyy >> iyz >> izz >> arm;
            I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
            std::string name = "joint" + std::to_string(parent + 1);
            pin::JointIndex j;
            if (type == "R") j = model.addJoint(parent, pin::JointModelRZ(), M, name);
            else if (type == "P") j = model.addJoint(parent, pin::JointModelPZ(), M, name);
            else fail("joint type must be R or P, got " + type);
            model.appendBodyToJoint(j, pin::Inertia(m, c, I), SE3::Identity());
            armature.push_back(arm);
            parent = j;
        } else if (key == "tool") {
            SE3 M = read_se3(in);
            tool = model.addFrame(pin::Model::Frame("tool", parent, M, pin::OP_FRAME));
            have_tool = true;
        } else {
            fail("unknown key " + key);
        }
        if (!in) fail("malformed model file");
    }
    if (!have_tool || model.nv == 0) fail("model file needs joints and a tool line");
    for (int i = 0; i < model.nv; ++i) model.armature[i] = armature[i];
    return model;
}

static void print(const char *name, const Eigen::MatrixXd &x)
{
    // row-major, as the generated C
    std::cout << name;
    for (int r = 0; r < x.rows(); ++r)
        for (int c = 0; c < x.cols(); ++c) std::cout << " " << std::setprecision(17) << x(r, c);
    std::cout << "\n";
}

int main(int argc, char **argv)
{
    if (argc < 3) fail("usage: pinocchio_bench MODEL check STATE | MODEL time POOLDIR [repeats] [target_us] [function]");
    pin::FrameIndex tool = 0;
    pin::Model model = read_model(argv[1], tool);
    pin::Data data(model);
    const int n = model.nv;
    const std::string mode = argv[2];
    const pin::ReferenceFrame LWA = pin::LOCAL_WORLD_ALIGNED;

    if (mode == "check") {
        if (argc < 4) fail("check needs a state file");
        std::ifstream in(argv[3]);
        Eigen::VectorXd q(n), v(n), a(n), tau(n);
        for (int i = 0; i < n; ++i) in >> q(i);
        for (int i = 0; i < n; ++i) in >> v(i);
        for (int i = 0; i < n; ++i) in >> a(i);
        for (int i = 0; i < n; ++i) in >> tau(i);
        if (!in) fail("malformed state file");
        std::cout << "n " << n << "\n";
        print("rnea", pin::rnea(model, data, q, v, a).transpose());
        pin::crba(model, data, q);
        data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
        print("crba", data.M);
        print("nle", pin::nonLinearEffects(model, data, q, v).transpose());
        print("gravity", pin::computeGeneralizedGravity(model, data, q).transpose());
        print("aba", pin::aba(model, data, q, v, tau).transpose());
        print("coriolis_matrix", pin::computeCoriolisMatrix(model, data, q, v));
        pin::Data::Matrix6x J(6, n);
        J.setZero();
        pin::computeFrameJacobian(model, data, q, tool, LWA, J);
        print("jacobian", J);
        pin::forwardKinematics(model, data, q, v, Eigen::VectorXd::Zero(n));
        const SE3 &oMt = pin::updateFramePlacement(model, data, tool);
        print("p", oMt.translation().transpose());
        print("R", oMt.rotation());
        pin::Motion acc = pin::getFrameClassicalAcceleration(model, data, tool, LWA);
        Eigen::Matrix<double, 6, 1> av;
        av << acc.linear(), acc.angular();
        print("jdot_qd", av.transpose());
        print("regressor", pin::computeJointTorqueRegressor(model, data, q, v, a));
        Eigen::VectorXd pi(10 * n);
        for (int i = 0; i < n; ++i) pi.segment<10>(10 * i) = model.inertias[i + 1].toDynamicParameters();
        print("dynamic_parameters", pi.transpose());
        print("armature", model.armature.transpose());
        pin::computeRNEADerivatives(model, data, q, v, a);
        print("dtau_dq", data.dtau_dq);
        print("dtau_dv", data.dtau_dv);
        pin::computeABADerivatives(model, data, q, v, tau);
        data.Minv.triangularView<Eigen::StrictlyLower>() = data.Minv.transpose().triangularView<Eigen::StrictlyLower>();
        print("ddq_dq", data.ddq_dq);
        print("ddq_dv", data.ddq_dv);
        print("Minv", data.Minv);
        // the tool's spatial velocity / acceleration and their derivatives, its own frame (LOCAL)
        pin::Data::Matrix6x v_dq(6, n), a_dq(6, n), a_dv(6, n), a_da(6, n);
        v_dq.setZero(); a_dq.setZero(); a_dv.setZero(); a_da.setZero();
        pin::computeForwardKinematicsDerivatives(model, data, q, v, a);
        pin::getFrameAccelerationDerivatives(model, data, tool, pin::LOCAL, v_dq, a_dq, a_dv, a_da);
        print("fa_v_dq", v_dq);
        print("fa_a_dq", a_dq);
        print("fa_a_dv", a_dv);
        print("fa_J", a_da);
        print("fa_R", pin::updateFramePlacement(model, data, tool).rotation());
        print("fa_v", pin::getFrameVelocity(model, data, tool, pin::LOCAL).toVector().transpose());
        print("fa_a", pin::getFrameAcceleration(model, data, tool, pin::LOCAL).toVector().transpose());
        return 0;
    }
    if (mode != "time") fail("mode must be check or time");

    const char *dir = bench_args(argc - 2, argv + 2);
    const double *Q = bench_pool(dir, "q", n), *V = bench_pool(dir, "qd", n), *A = bench_pool(dir, "qdd", n),
                 *T = bench_pool(dir, "tau", n);
    typedef Eigen::Map<const Eigen::VectorXd> CMap;
#define QK CMap(Q + k * n, n)
#define VK CMap(V + k * n, n)
#define AK CMap(A + k * n, n)
#define TK CMap(T + k * n, n)
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    pin::Data::Matrix6x J(6, n);
    J.setZero();
    pin::Data::Matrix6x J2(6, n);
    J2.setZero();
    double s = 0.0;

    BENCH("pinocchio", "rnea", pin::rnea(model, data, QK, VK, AK), data.tau[0]);
    BENCH("pinocchio", "crba", pin::crba(model, data, QK), data.M(0, n - 1));
    BENCH("pinocchio", "nonLinearEffects", pin::nonLinearEffects(model, data, QK, VK), data.nle[0]);
    BENCH("pinocchio", "computeGeneralizedGravity", pin::computeGeneralizedGravity(model, data, QK), data.g[0]);
    BENCH("pinocchio", "aba", pin::aba(model, data, QK, VK, TK), data.ddq[0]);
    BENCH("pinocchio", "computeFrameJacobian", pin::computeFrameJacobian(model, data, QK, tool, LWA, J), J(0, 0));
    // pose + Jacobian + J-dot q-dot: second-order forward kinematics with a = 0, the tool placement,
    // its classical acceleration, and the joint Jacobians (read at the tool frame)
    BENCH("pinocchio", "fk_acc_jacobians",
          (pin::forwardKinematics(model, data, QK, VK, zero), pin::updateFramePlacement(model, data, tool),
           s = pin::getFrameClassicalAcceleration(model, data, tool, LWA).linear()[0],
           pin::computeJointJacobians(model, data), pin::getFrameJacobian(model, data, tool, LWA, J2)),
          s + J2(0, 0) + data.oMf[tool].translation()[0]);
    BENCH("pinocchio", "fk_frame", (pin::forwardKinematics(model, data, QK), pin::updateFramePlacement(model, data, tool)),
          data.oMf[tool].translation()[0]);
    BENCH("pinocchio", "computeCoriolisMatrix", pin::computeCoriolisMatrix(model, data, QK, VK), data.C(0, n - 1));
    BENCH("pinocchio", "computeJointTorqueRegressor", pin::computeJointTorqueRegressor(model, data, QK, VK, AK),
          data.jointTorqueRegressor(0, 10 * n - 1));
    BENCH("pinocchio", "computeRNEADerivatives", pin::computeRNEADerivatives(model, data, QK, VK, AK),
          data.dtau_dq(0, n - 1));
    BENCH("pinocchio", "computeABADerivatives", pin::computeABADerivatives(model, data, QK, VK, TK),
          data.ddq_dq(0, n - 1));
    pin::Data::Matrix6x vq(6, n), aq(6, n), av(6, n), aa(6, n);
    vq.setZero(); aq.setZero(); av.setZero(); aa.setZero();
    BENCH("pinocchio", "frameAccelerationDerivatives",
          (pin::computeForwardKinematicsDerivatives(model, data, QK, VK, AK),
           pin::getFrameAccelerationDerivatives(model, data, tool, pin::LOCAL, vq, aq, av, aa)),
          aq(0, n - 1) + av(0, n - 1));
    return 0;
}
