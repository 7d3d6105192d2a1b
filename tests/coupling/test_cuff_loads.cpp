// The cuff comfort and null-space metrics (coupling/cuff_loads.h) against their documented
// formulas computed independently: contact stresses by hand over a grid of wrenches and patches,
// the null-space part of the cuff wrenches by an SVD projector on the scaled stack.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "core/rng.h"
#include "coupling/cuff_loads.h"

namespace exo::coupling {
namespace {

TEST(CuffLoads, PressureAndShearAreTheDocumentedForcesOverTheContactAreas) {
  Rng rng = makeRng(31);
  for (int n = 0; n < 200; ++n) {
    Vector6 w;
    for (int k = 0; k < 6; ++k) w[k] = sampleUniform(rng, -40, 40);
    const double width = sampleUniform(rng, 0.03, 0.12), d = sampleUniform(rng, 0.04, 0.14);
    const CuffStress s = calcCuffStress(w, width, d);
    // Transverse force (x, z) over the projected patch; axial force (y) and the axial torque as a
    // circumferential force tau_y / (d / 2) over the wrapped patch.
    const double pressure = std::sqrt(w[3] * w[3] + w[5] * w[5]) / (width * d);
    const double circumferential = w[1] / (0.5 * d);
    const double shear = std::sqrt(w[4] * w[4] + circumferential * circumferential) / (width * M_PI * d);
    EXPECT_NEAR(s.pressure, pressure, 1e-12 * pressure) << n;
    EXPECT_NEAR(s.shear, shear, 1e-12 * shear) << n;
  }
}

TEST(CuffLoads, NullSpaceNormIsTheScaledWrenchOutsideTheRangeOfTheScaledJacobian) {
  // |(I - P) W'| with P the orthogonal projector onto range(J') from an SVD, W' = [tau/ell; f]
  // and J' = [ell J_w; J_v] per cuff, for 1 to 3 cuffs, several ell, rank-deficient J included;
  // and zero for wrenches a joint torque produces (W' in range(J')).
  Rng rng = makeRng(37);
  for (int cuffs = 1; cuffs <= 3; ++cuffs) {
    for (double ell : {0.05, 0.1, 0.4}) {
      for (int n = 0; n < 10; ++n) {
        Eigen::MatrixXd J = Eigen::MatrixXd::Random(6 * cuffs, 5);
        if (n % 3 == 2) J.col(4) = J.col(0) - 0.5 * J.col(2);  // rank 4
        Eigen::VectorXd W(6 * cuffs);
        for (Eigen::Index k = 0; k < W.size(); ++k) W[k] = sampleUniform(rng, -20, 20);
        Eigen::MatrixXd Js = J;
        Eigen::VectorXd Ws = W;
        for (int c = 0; c < cuffs; ++c) {
          Js.middleRows(6 * c, 3) *= ell;
          Ws.segment(6 * c, 3) /= ell;
        }
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeThinU);
        const double tol = 1e-10 * svd.singularValues()[0];
        Eigen::Index rank = 0;
        for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) rank += svd.singularValues()[k] > tol;
        const Eigen::MatrixXd U = svd.matrixU().leftCols(rank);
        const double expected = (Ws - U * (U.transpose() * Ws)).norm();
        EXPECT_NEAR(calcNullSpaceWrenchNorm(J, W, ell), expected, 1e-9 * std::max(1.0, expected))
            << cuffs << " cuffs, ell " << ell << ", sample " << n;
        // A wrench stack a joint torque produces: W' = J' x, so W = [ell (J_w x) / ... ] scaled back.
        const Eigen::VectorXd x = Eigen::VectorXd::Random(5);
        Eigen::VectorXd inRange = Js * x;
        for (int c = 0; c < cuffs; ++c) inRange.segment(6 * c, 3) *= ell;  // back to [tau; f]
        EXPECT_LT(calcNullSpaceWrenchNorm(J, inRange, ell), 1e-9 * inRange.norm()) << cuffs << " cuffs, ell " << ell;
      }
    }
  }
}

}  // namespace
}  // namespace exo::coupling
