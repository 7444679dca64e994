// Protection levels from a covariance in local East-North-Up (docs/trench-model.md section 6).
#pragma once

#include <Eigen/Core>

namespace ut::integrity {

struct ProtectionLevels {
    double hpl_m, vpl_m;                   // MAAST / DO-229 form on the WLS covariance
    double utpl_3d_m, utpl_h_m, utpl_v_m;  // on the mixture's total covariance
};

// HPL = k_h sqrt((C_EE + C_NN)/2 + sqrt(((C_EE - C_NN)/2)^2 + C_EN^2)), VPL = k_v sqrt(C_UU).
void standard_protection(const Eigen::Matrix3d &wls_cov_enu_m2, double k_h, double k_v, double *hpl_m,
                         double *vpl_m);

// k sqrt(lambda_max) of the 3x3 and of the East-North block, and k sqrt(Sigma_UU).
void utpl(const Eigen::Matrix3d &total_cov_enu_m2, double k, double *utpl_3d_m, double *utpl_h_m,
          double *utpl_v_m);

}  // namespace ut::integrity
