#include "integrity/protection.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace ut::integrity {

namespace {
// Largest eigenvalue of the symmetric 2x2 East-North block: the semi-major axis squared.
double en_lambda_max(const Eigen::Matrix3d &c) {
    const double half_sum = 0.5 * (c(0, 0) + c(1, 1));
    const double half_diff = 0.5 * (c(0, 0) - c(1, 1));
    const double cross = 0.5 * (c(0, 1) + c(1, 0));
    return half_sum + std::sqrt(half_diff * half_diff + cross * cross);
}
double safe_sqrt(double v) {
    return v > 0.0 ? std::sqrt(v) : 0.0;
}
}  // namespace

void standard_protection(const Eigen::Matrix3d &c, double k_h, double k_v, double *hpl_m, double *vpl_m) {
    *hpl_m = k_h * safe_sqrt(en_lambda_max(c));
    *vpl_m = k_v * safe_sqrt(c(2, 2));
}

void utpl(const Eigen::Matrix3d &c, double k, double *utpl_3d_m, double *utpl_h_m, double *utpl_v_m) {
    const Eigen::Matrix3d sym = 0.5 * (c + c.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym, Eigen::EigenvaluesOnly);
    *utpl_3d_m = k * safe_sqrt(eig.eigenvalues().maxCoeff());
    *utpl_h_m = k * safe_sqrt(en_lambda_max(sym));
    *utpl_v_m = k * safe_sqrt(sym(2, 2));
}

}  // namespace ut::integrity
