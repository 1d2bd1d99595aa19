// pinocchio_bench.cpp: the Pinocchio side of the benchmark, a target of bench_driver.c.
//
// bench_setup(path) builds a pinocchio::Model from a model file written by
// bench/pinocchio_model.py (one line per joint: type, placement in the parent joint's frame,
// body inertia and its placement in the joint's frame, armature; then the tool frame), so the
// model is built programmatically from the robot file, not from a URDF. The entries are named
// after dhgen's functions they are compared with and read the same input pools:
//   fk               forwardKinematics + updateFramePlacement (tool)      -> 4x4 row-major
//   jacobian0        computeJointJacobians + getFrameJacobian (tool, LOCAL_WORLD_ALIGNED)
//   mass_matrix      crba (upper triangle; the call wrapper symmetrises)
//   inverse_dynamics rnea(q, qd, qdd)
//   gravity          computeGeneralizedGravity(q)
//   forward_dynamics aba(q, qd, tau)
//   model            computeAllTerms(q, qd) + updateFramePlacement + getFrameJacobian (tool):
//                    T, J, M, nle - g and g, the outputs of dhgen's model (one control cycle)
//   jacobian0_dot    computeJointJacobiansTimeVariation(q, qd) + getFrameJacobianTimeVariation
//                    (tool, LOCAL_WORLD_ALIGNED)
//   mass_matrix_inverse          computeMinverse(q)                  -> Minv (symmetrised)
//   inverse_dynamics_derivatives computeRNEADerivatives(q, qd, qdd)  -> dtau_dq, dtau_dv
//   forward_dynamics_derivatives computeABADerivatives(q, qd, tau)   -> ddq, ddq_dq, ddq_dv, Minv
#include "bench_driver.h"

#include <fstream>
#include <memory>
#include <string>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/joint.hpp>

// Joints of the arm: fixes the strides of the entry table (bench/pinocchio_bench.py sets it).
#ifndef BENCH_NQ
#define BENCH_NQ 6
#endif

namespace {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using VectorMap = Eigen::Map<const Eigen::VectorXd>;

std::unique_ptr<Model> g_model;
std::unique_ptr<Data> g_data;
pinocchio::FrameIndex g_tool = 0;
Data::Matrix6x g_jacobian;
long g_nq = 0;

// Reads a rotation (9 numbers, row-major) and a translation (3) as an SE3.
pinocchio::SE3 read_se3(std::istream &in)
{
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            in >> rotation(r, c);
        }
    }
    in >> translation[0] >> translation[1] >> translation[2];
    return pinocchio::SE3(rotation, translation);
}

// Builds the model: per joint a revolute or prismatic joint about its frame's z axis.
bool load_model(const std::string &path)
{
    std::ifstream in(path);
    long n = 0;
    Eigen::Vector3d gravity;
    if (!(in >> n >> gravity[0] >> gravity[1] >> gravity[2])) {
        return false;
    }
    g_model.reset(new Model());
    g_model->gravity = pinocchio::Motion(gravity, Eigen::Vector3d::Zero());
    Eigen::VectorXd armature(n);
    pinocchio::JointIndex parent = 0;
    for (long i = 0; i < n; ++i) {
        int prismatic = 0;
        double mass = 0.0;
        Eigen::Vector3d com;
        Eigen::Matrix3d inertia;
        in >> prismatic;
        const pinocchio::SE3 placement = read_se3(in);
        in >> mass >> com[0] >> com[1] >> com[2];
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                in >> inertia(r, c);
            }
        }
        const pinocchio::SE3 body = read_se3(in);
        in >> armature[i];
        const std::string name = "joint" + std::to_string(i + 1);
        parent = prismatic ? g_model->addJoint(parent, pinocchio::JointModelPZ(), placement, name)
                           : g_model->addJoint(parent, pinocchio::JointModelRZ(), placement, name);
        g_model->appendBodyToJoint(parent, pinocchio::Inertia(mass, com, inertia), body);
    }
    const pinocchio::SE3 tool = read_se3(in);
    if (!in) {
        return false;
    }
    g_model->armature = armature;
    g_tool = g_model->addFrame(pinocchio::Frame("tool", parent, tool, pinocchio::OP_FRAME));
    g_data.reset(new Data(*g_model));
    g_jacobian = Data::Matrix6x::Zero(6, g_model->nv);
    g_nq = g_model->nq;
    return true;
}

template <typename Matrix> void copy_row_major(const Matrix &m, double *out)
{
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
        for (Eigen::Index c = 0; c < m.cols(); ++c) {
            out[r * m.cols() + c] = m(r, c);
        }
    }
}

void fk(const double *s)
{
    pinocchio::forwardKinematics(*g_model, *g_data, VectorMap(s, g_nq));
    pinocchio::updateFramePlacement(*g_model, *g_data, g_tool);
}

void jacobian0(const double *s)
{
    pinocchio::computeJointJacobians(*g_model, *g_data, VectorMap(s, g_nq));
    pinocchio::getFrameJacobian(*g_model, *g_data, g_tool, pinocchio::LOCAL_WORLD_ALIGNED,
                                g_jacobian);
}

void mass_matrix(const double *s)
{
    pinocchio::crba(*g_model, *g_data, VectorMap(s, g_nq));
}

void inverse_dynamics(const double *s)
{
    pinocchio::rnea(*g_model, *g_data, VectorMap(s, g_nq), VectorMap(s + g_nq, g_nq),
                    VectorMap(s + 2 * g_nq, g_nq));
}

void gravity(const double *s)
{
    pinocchio::computeGeneralizedGravity(*g_model, *g_data, VectorMap(s, g_nq));
}

void forward_dynamics(const double *s)
{
    pinocchio::aba(*g_model, *g_data, VectorMap(s, g_nq), VectorMap(s + g_nq, g_nq),
                   VectorMap(s + 2 * g_nq, g_nq));
}

void model(const double *s)
{
    pinocchio::computeAllTerms(*g_model, *g_data, VectorMap(s, g_nq), VectorMap(s + g_nq, g_nq));
    pinocchio::updateFramePlacement(*g_model, *g_data, g_tool);
    pinocchio::getFrameJacobian(*g_model, *g_data, g_tool, pinocchio::LOCAL_WORLD_ALIGNED,
                                g_jacobian);
}

void jacobian0_dot(const double *s)
{
    pinocchio::computeJointJacobiansTimeVariation(*g_model, *g_data, VectorMap(s, g_nq),
                                                  VectorMap(s + g_nq, g_nq));
    pinocchio::getFrameJacobianTimeVariation(*g_model, *g_data, g_tool,
                                             pinocchio::LOCAL_WORLD_ALIGNED, g_jacobian);
}

void mass_matrix_inverse(const double *s)
{
    pinocchio::computeMinverse(*g_model, *g_data, VectorMap(s, g_nq));
}

void inverse_dynamics_derivatives(const double *s)
{
    pinocchio::computeRNEADerivatives(*g_model, *g_data, VectorMap(s, g_nq),
                                      VectorMap(s + g_nq, g_nq), VectorMap(s + 2 * g_nq, g_nq));
}

void forward_dynamics_derivatives(const double *s)
{
    pinocchio::computeABADerivatives(*g_model, *g_data, VectorMap(s, g_nq),
                                     VectorMap(s + g_nq, g_nq), VectorMap(s + 2 * g_nq, g_nq));
}

// Pinocchio fills only the upper triangle of Minv
Eigen::MatrixXd symmetric_minv()
{
    Eigen::MatrixXd M = g_data->Minv;
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    return M;
}

// One timed loop: the algorithm over the pool, one output entry summed so it stays live.
template <void (*Algorithm)(const double *), typename Pick>
double loop(const double *pool, long n_pool, long iters, long stride, Pick pick)
{
    double acc = 0.0;
    long k = 0;
    for (long i = 0; i < iters; ++i) {
        Algorithm(pool + k * stride);
        acc += pick();
        BENCH_KEEP(g_data.get());
        if (++k == n_pool) {
            k = 0;
        }
    }
    return acc;
}

} // namespace

extern "C" {

int bench_setup(const char *arg) { return load_model(arg) && g_nq == BENCH_NQ ? 0 : 1; }

double bench_loop_fk(const double *pool, long n_pool, long iters)
{
    return loop<fk>(pool, n_pool, iters, g_nq,
                    [] { return g_data->oMf[g_tool].translation()[0]; });
}

double bench_loop_jacobian0(const double *pool, long n_pool, long iters)
{
    return loop<jacobian0>(pool, n_pool, iters, g_nq, [] { return g_jacobian(0, 0); });
}

double bench_loop_mass_matrix(const double *pool, long n_pool, long iters)
{
    return loop<mass_matrix>(pool, n_pool, iters, g_nq, [] { return g_data->M(0, 0); });
}

double bench_loop_inverse_dynamics(const double *pool, long n_pool, long iters)
{
    return loop<inverse_dynamics>(pool, n_pool, iters, 3 * g_nq, [] { return g_data->tau[0]; });
}

double bench_loop_gravity(const double *pool, long n_pool, long iters)
{
    return loop<gravity>(pool, n_pool, iters, g_nq, [] { return g_data->g[0]; });
}

double bench_loop_forward_dynamics(const double *pool, long n_pool, long iters)
{
    return loop<forward_dynamics>(pool, n_pool, iters, 3 * g_nq, [] { return g_data->ddq[0]; });
}

double bench_loop_model(const double *pool, long n_pool, long iters)
{
    return loop<model>(pool, n_pool, iters, 2 * g_nq, [] { return g_data->nle[0]; });
}

double bench_loop_jacobian0_dot(const double *pool, long n_pool, long iters)
{
    return loop<jacobian0_dot>(pool, n_pool, iters, 2 * g_nq, [] { return g_jacobian(0, 0); });
}

static void call_jacobian0_dot(const double *s, double *out)
{
    jacobian0_dot(s);
    copy_row_major(g_jacobian, out);
}

double bench_loop_mass_matrix_inverse(const double *pool, long n_pool, long iters)
{
    return loop<mass_matrix_inverse>(pool, n_pool, iters, g_nq,
                                     [] { return g_data->Minv(0, 0); });
}

double bench_loop_inverse_dynamics_derivatives(const double *pool, long n_pool, long iters)
{
    return loop<inverse_dynamics_derivatives>(pool, n_pool, iters, 3 * g_nq,
                                              [] { return g_data->dtau_dq(0, 0); });
}

double bench_loop_forward_dynamics_derivatives(const double *pool, long n_pool, long iters)
{
    return loop<forward_dynamics_derivatives>(pool, n_pool, iters, 3 * g_nq,
                                              [] { return g_data->ddq_dq(0, 0); });
}

static void call_mass_matrix_inverse(const double *s, double *out)
{
    mass_matrix_inverse(s);
    copy_row_major(symmetric_minv(), out);
}

static void call_inverse_dynamics_derivatives(const double *s, double *out)
{
    inverse_dynamics_derivatives(s);
    copy_row_major(g_data->dtau_dq, out);
    copy_row_major(g_data->dtau_dv, out + g_nq * g_nq);
}

static void call_forward_dynamics_derivatives(const double *s, double *out)
{
    forward_dynamics_derivatives(s);
    copy_row_major(g_data->ddq, out);
    out += g_nq;
    copy_row_major(g_data->ddq_dq, out);
    out += g_nq * g_nq;
    copy_row_major(g_data->ddq_dv, out);
    out += g_nq * g_nq;
    copy_row_major(symmetric_minv(), out);
}

static void call_fk(const double *s, double *out)
{
    fk(s);
    copy_row_major(g_data->oMf[g_tool].toHomogeneousMatrix(), out);
}

static void call_jacobian0(const double *s, double *out)
{
    jacobian0(s);
    copy_row_major(g_jacobian, out);
}

static void call_mass_matrix(const double *s, double *out)
{
    mass_matrix(s);
    Eigen::MatrixXd M = g_data->M;
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    copy_row_major(M, out);
}

static void call_inverse_dynamics(const double *s, double *out)
{
    inverse_dynamics(s);
    copy_row_major(g_data->tau, out);
}

static void call_gravity(const double *s, double *out)
{
    gravity(s);
    copy_row_major(g_data->g, out);
}

static void call_forward_dynamics(const double *s, double *out)
{
    forward_dynamics(s);
    copy_row_major(g_data->ddq, out);
}

static void call_model(const double *s, double *out)
{
    model(s);
    copy_row_major(g_data->oMf[g_tool].toHomogeneousMatrix(), out);
    out += 16;
    copy_row_major(g_jacobian, out);
    out += 6 * g_nq;
    Eigen::MatrixXd M = g_data->M;
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    copy_row_major(M, out);
    out += g_nq * g_nq;
    copy_row_major(g_data->nle - g_data->g, out);
    out += g_nq;
    copy_row_major(g_data->g, out);
}

const bench_entry bench_entries[] = {
    {"fk", BENCH_NQ, 16, bench_loop_fk, call_fk},
    {"jacobian0", BENCH_NQ, 6 * BENCH_NQ, bench_loop_jacobian0, call_jacobian0},
    {"mass_matrix", BENCH_NQ, BENCH_NQ * BENCH_NQ, bench_loop_mass_matrix, call_mass_matrix},
    {"inverse_dynamics", 3 * BENCH_NQ, BENCH_NQ, bench_loop_inverse_dynamics,
     call_inverse_dynamics},
    {"gravity", BENCH_NQ, BENCH_NQ, bench_loop_gravity, call_gravity},
    {"forward_dynamics", 3 * BENCH_NQ, BENCH_NQ, bench_loop_forward_dynamics,
     call_forward_dynamics},
    {"model", 2 * BENCH_NQ, 16 + 6 * BENCH_NQ + BENCH_NQ * BENCH_NQ + 2 * BENCH_NQ,
     bench_loop_model, call_model},
    {"jacobian0_dot", 2 * BENCH_NQ, 6 * BENCH_NQ, bench_loop_jacobian0_dot, call_jacobian0_dot},
    {"mass_matrix_inverse", BENCH_NQ, BENCH_NQ * BENCH_NQ, bench_loop_mass_matrix_inverse,
     call_mass_matrix_inverse},
    {"inverse_dynamics_derivatives", 3 * BENCH_NQ, 2 * BENCH_NQ * BENCH_NQ,
     bench_loop_inverse_dynamics_derivatives, call_inverse_dynamics_derivatives},
    {"forward_dynamics_derivatives", 3 * BENCH_NQ, BENCH_NQ + 3 * BENCH_NQ * BENCH_NQ,
     bench_loop_forward_dynamics_derivatives, call_forward_dynamics_derivatives},
};
const long bench_entry_count = 11;
}
