// Mass properties of analytic shapes against their closed forms, invariances, the parallel-axis
// theorem and the inertia checks.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "meshes/mass_properties.h"
#include "meshes/mesh_generator.h"
#include "mesh_test_utils.h"

namespace exo::meshes {
namespace {

using test::relDiff;
using test::someRotation;
constexpr double kPi = std::numbers::pi;

/// Inertia of a uniform box of mass m about its centre, in its own axes.
Matrix3 boxInertia(double m, const Vector3& s) {
  return Vector3(m / 12 * (s.y() * s.y() + s.z() * s.z()), m / 12 * (s.x() * s.x() + s.z() * s.z()),
                 m / 12 * (s.x() * s.x() + s.y() * s.y()))
      .asDiagonal();
}

/// Exact regular N-gon prism (circumradius r, length L along y), density rho. Polygon area
/// A = N r^2 sin(2pi/N) / 2, polar second moment J = N r^4 sin(2pi/N) (2 + cos(2pi/N)) / 12
/// (isotropic in-plane for N >= 3).
struct Prism {
  double volume;
  Matrix3 inertia;
};
Prism prism(double r, double L, int N, double rho) {
  const double th = 2 * kPi / N;
  const double A = 0.5 * N * r * r * std::sin(th);
  const double J = N * std::pow(r, 4) * std::sin(th) * (2 + std::cos(th)) / 12;
  const double m = rho * A * L;
  const double Ixz = rho * L * J / 2 + m * L * L / 12;
  return {A * L, Vector3(Ixz, rho * L * J, Ixz).asDiagonal()};
}

TEST(MassProperties, BoxOffOriginAndRotatedMatchesClosedFormTo1e9) {
  const Vector3 size(0.3, 0.2, 0.1);
  const Matrix3 R = someRotation();
  const Vector3 p(12.5, -7.25, 3.1);
  const double rho = 2700;
  const auto props = calcMassProperties(transformed(makeBox({size}), R, p), MassSpec::density(rho));
  const double V = size.prod(), m = rho * V;
  EXPECT_NEAR(props.volume, V, 1e-9 * V);
  EXPECT_NEAR(props.mass, m, 1e-9 * m);
  EXPECT_LT((props.com - p).norm(), 1e-9 * size.norm());
  EXPECT_LT(relDiff(props.inertiaCom, R * boxInertia(m, size) * R.transpose()), 1e-9);
}

TEST(MassProperties, BoxTenKilometresFromTheOriginKeeps1e9) {
  // Integrating about the origin would lose (1e4 / 0.1)^2 * eps ~ 1e-6 of the inertia here.
  const Vector3 size(0.3, 0.2, 0.1);
  const Matrix3 R = someRotation();
  const Vector3 p(1e4, -2e4, 5e3);
  const auto props = calcMassProperties(transformed(makeBox({size}), R, p), MassSpec::mass(2.0));
  EXPECT_NEAR(props.volume, size.prod(), 1e-9 * size.prod());
  EXPECT_LT((props.com - p).norm(), 1e-9 * p.norm());
  EXPECT_LT(relDiff(props.inertiaCom, R * boxInertia(2.0, size) * R.transpose()), 1e-9);
}

TEST(MassProperties, PrismCylinderMatchesExactPolygonPrismTo1e9) {
  const int N = 96;
  const Matrix3 R = someRotation();
  const Vector3 p(-0.4, 1.3, 0.25);
  const double rho = 1200;
  const auto mesh = transformed(makeCylinder({0.02, 0.28, N}), R, p);
  const auto props = calcMassProperties(mesh, MassSpec::density(rho));
  const Prism exact = prism(0.02, 0.28, N, rho);
  EXPECT_NEAR(props.volume, exact.volume, 1e-9 * exact.volume);
  EXPECT_LT((props.com - p).norm(), 1e-9 * 0.28);
  EXPECT_LT(relDiff(props.inertiaCom, R * exact.inertia * R.transpose()), 1e-9);
  // And the prism converges to the circular cylinder: (1 - sin(th)/th) ~ th^2/6 = 7e-4 for N=96.
  const double Vcyl = kPi * 0.02 * 0.02 * 0.28;
  EXPECT_NEAR(props.volume, Vcyl, 1e-3 * Vcyl);
}

TEST(MassProperties, HollowTubeIsTheDifferenceOfTwoPrismsTo1e9) {
  const TubeParams tp{0.02, 0.003, 0.25, 40};
  const Matrix3 R = someRotation();
  const auto props = calcMassProperties(transformed(makeTube(tp), R, Vector3(1, 2, 3)),
                                        MassSpec::density(2700));
  const Prism outer = prism(0.02, 0.25, 40, 2700), inner = prism(0.017, 0.25, 40, 2700);
  EXPECT_NEAR(props.volume, outer.volume - inner.volume, 1e-9 * outer.volume);
  EXPECT_LT(relDiff(props.inertiaCom, R * (outer.inertia - inner.inertia) * R.transpose()), 1e-9);
}

TEST(MassProperties, ArrowIsAPrismPlusAPyramidTo1e9) {
  // Regular N-gon prism shaft of length Ls plus a pyramid of height h on an N-gon base: volume
  // A(rh) h / 3, centroid h/4 above the base.
  const ArrowParams a{0.1, 0.004, 0.01, 0.025, 16};
  const double th = 2 * kPi / a.segments;
  const auto area = [&](double r) { return 0.5 * a.segments * r * r * std::sin(th); };
  const double Ls = a.length - a.headLength;
  const double Vs = area(a.shaftRadius) * Ls, Vh = area(a.headRadius) * a.headLength / 3;
  const double comY = (Vs * Ls / 2 + Vh * (Ls + a.headLength / 4)) / (Vs + Vh);
  const auto props = calcMassProperties(transformed(makeArrow(a), someRotation(), Vector3(2, 0, 1)),
                                        MassSpec::density(1));
  EXPECT_NEAR(props.volume, Vs + Vh, 1e-9 * (Vs + Vh));
  EXPECT_LT((props.com - (someRotation() * Vector3(0, comY, 0) + Vector3(2, 0, 1))).norm(), 1e-9 * a.length);
}

TEST(MassProperties, FineSphereConvergesToTwoFifthsMR2) {
  // The polyhedron is inscribed, so the error is second order in the angular step: it must be
  // below 1e-3 at 256 x 128 and shrink about 4x when the step halves.
  const double r = 0.1;
  const auto err = [&](int seg) {
    const auto props = calcMassProperties(
        transformed(makeEllipsoid({Vector3::Constant(r), seg, seg / 2}), someRotation(),
                    Vector3(3, -1, 2)),
        MassSpec::density(1000));
    const double V = 4.0 / 3 * kPi * r * r * r;
    const double I = 0.4 * 1000 * V * r * r;
    EXPECT_LT((props.com - Vector3(3, -1, 2)).norm(), 1e-12 * 4);
    EXPECT_LT(relDiff(props.inertiaCom, I * Matrix3::Identity()), 2.0 * std::abs(props.volume - V) / V + 1e-9);
    return std::abs(props.volume - V) / V;
  };
  const double e1 = err(128), e2 = err(256);
  EXPECT_LT(e2, 1e-3);
  EXPECT_GT(e1 / e2, 3.5);
  EXPECT_LT(e1 / e2, 4.5);
}

TEST(MassProperties, EllipsoidRotatedMatchesClosedFormTo2e4) {
  const Vector3 a(0.045, 0.095, 0.025);
  const Matrix3 R = someRotation();
  const auto props = calcMassProperties(transformed(makeEllipsoid({a, 512, 256}), R, Vector3(0.3, 0, 0)),
                                        MassSpec::mass(0.47));
  const Matrix3 I = (0.47 / 5 * Vector3(a.y() * a.y() + a.z() * a.z(), a.x() * a.x() + a.z() * a.z(),
                                        a.x() * a.x() + a.y() * a.y()))
                        .asDiagonal();
  EXPECT_NEAR(props.mass, 0.47, 1e-12);
  EXPECT_NEAR(props.volume, 4.0 / 3 * kPi * a.prod(), 2e-4 * 4.0 / 3 * kPi * a.prod());
  EXPECT_LT(relDiff(props.inertiaCom, R * I * R.transpose()), 2e-4);
}

TEST(MassProperties, CapsuleMatchesCylinderPlusHemispheresTo1e3) {
  const double r = 0.05, L = 0.28, h = L - 2 * r, rho = 1000;
  const auto props = calcMassProperties(makeCapsule({r, L, 256, 64}), MassSpec::density(rho));
  const double mc = rho * kPi * r * r * h, ms = rho * 4.0 / 3 * kPi * r * r * r;
  const double Iaxis = mc * r * r / 2 + ms * 2 * r * r / 5;
  // Hemisphere pair about the centre: sphere 2/5 m r^2 shifted by h/2 plus the offset of each
  // hemisphere COM (3r/8): I = ms (2r^2/5 + h^2/4 + 3hr/8).
  const double Itrans = mc * (3 * r * r + h * h) / 12 + ms * (0.4 * r * r + h * h / 4 + 3 * h * r / 8);
  EXPECT_NEAR(props.volume, (mc + ms) / rho, 1e-3 * (mc + ms) / rho);
  EXPECT_LT(props.com.norm(), 1e-12);
  EXPECT_LT(relDiff(props.inertiaCom, Vector3(Itrans, Iaxis, Itrans).asDiagonal()), 1e-3);
}

TEST(MassProperties, RigidMotionMovesComAndRotatesInertiaOnly) {
  const auto mesh = makeCapsule({0.04, 0.26, 24, 6});
  const auto base = calcMassProperties(mesh, MassSpec::density(1100));
  const Matrix3 R = someRotation();
  const Vector3 p(-5, 0.2, 40);
  const auto moved = calcMassProperties(transformed(mesh, R, p), MassSpec::density(1100));
  EXPECT_NEAR(moved.volume, base.volume, 1e-12 * base.volume);
  EXPECT_LT((moved.com - (R * base.com + p)).norm(), 1e-12 * p.norm());
  EXPECT_LT(relDiff(moved.inertiaCom, R * base.inertiaCom * R.transpose()), 1e-9);
}

TEST(MassProperties, MassAndDensityScaleInertiaLinearly) {
  const auto mesh = transformed(makeTube({}), someRotation(), Vector3(0.1, 0.2, 0.3));
  const auto a = calcMassProperties(mesh, MassSpec::density(1000));
  const auto b = calcMassProperties(mesh, MassSpec::density(3000));
  const auto c = calcMassProperties(mesh, MassSpec::mass(1.5));
  EXPECT_LT(relDiff(b.inertiaCom, 3 * a.inertiaCom), 1e-14);
  EXPECT_NEAR(c.mass, 1.5, 1e-15);
  EXPECT_LT(relDiff(c.inertiaCom, (1.5 / a.mass) * a.inertiaCom), 1e-14);
  EXPECT_LT(relDiff(withMass(a, 1.5).inertiaCom, c.inertiaCom), 1e-14);
  EXPECT_EQ(c.com, a.com);
}

TEST(MassProperties, ParallelAxisMatchesDirectIntegrationAboutThePoint) {
  // Independent computation: integrals taken directly about O (tests/meshes/mesh_test_utils.h).
  const auto mesh = transformed(makeCapsule({0.05, 0.28, 20, 5}), someRotation(), Vector3(0.3, -0.2, 0.1));
  const auto props = calcMassProperties(mesh, MassSpec::density(1000));
  const Vector3 o(1.0, 0.5, -0.7);
  const auto direct = test::integrateAbout(mesh, o);
  EXPECT_NEAR(props.volume, direct.volume, 1e-12 * direct.volume);
  EXPECT_LT((props.com - (o + direct.firstMoment / direct.volume)).norm(), 1e-12);
  EXPECT_LT(relDiff(calcInertiaAboutPoint(props, o), 1000 * direct.inertiaAboutO), 1e-9);
}

TEST(MassProperties, InertiaInFrameEqualsInertiaOfTheMeshExpressedInThatFrame) {
  const auto mesh = makeEllipsoid({Vector3(0.05, 0.1, 0.02), 16, 8});
  const auto props = calcMassProperties(mesh, MassSpec::mass(2.0));
  const Matrix3 R_MF = someRotation();
  const Vector3 p_MF(0.2, -0.3, 0.05);
  // The same solid with coordinates in F: p_F = R_MF^T (p_M - p_MF).
  const auto inF = calcMassProperties(transformed(mesh, R_MF.transpose(), -R_MF.transpose() * p_MF),
                                      MassSpec::mass(2.0));
  EXPECT_LT(relDiff(calcInertiaInFrame(props, R_MF, p_MF), calcInertiaAboutPoint(inF, Vector3::Zero())),
            1e-9);
}

TEST(MassProperties, PrincipalAxesRecoverTheBoxRotation) {
  const Vector3 size(0.3, 0.2, 0.1);  // moments ascending: z-size smallest gives the largest Ix
  const Matrix3 R = someRotation();
  const auto props = calcMassProperties(transformed(makeBox({size}), R, Vector3(1, 1, 1)), MassSpec::mass(1.0));
  const auto pi = calcPrincipalInertia(props.inertiaCom);
  const Matrix3 I0 = boxInertia(1.0, size);
  EXPECT_NEAR(pi.moments(0), I0(0, 0), 1e-12);  // x: (0.2^2 + 0.1^2)/12 smallest
  EXPECT_NEAR(pi.moments(1), I0(1, 1), 1e-12);
  EXPECT_NEAR(pi.moments(2), I0(2, 2), 1e-12);
  EXPECT_NEAR(pi.axes.determinant(), 1.0, 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs(pi.axes.col(k).dot(R.col(k))), 1.0, 1e-9);
  EXPECT_LT(relDiff(pi.axes * pi.moments.asDiagonal() * pi.axes.transpose(), props.inertiaCom), 1e-12);
}

TEST(MassProperties, InsideOutMeshIsRefusedAsNegativeVolume) {
  auto mesh = makeBox({});
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  try {
    calcMassProperties(mesh, MassSpec::density(1000), "box.stl");
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("box.stl: enclosed volume is -0.001 m^3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("negative"), std::string::npos);
  }
}

TEST(MassProperties, BadDensityOrMassIsRefused) {
  EXPECT_THROW(calcMassProperties(makeBox({}), MassSpec::density(0)), Error);
  EXPECT_THROW(calcMassProperties(makeBox({}), MassSpec::mass(-1)), Error);
  EXPECT_THROW(calcMassProperties(makeBox({}), MassSpec::mass(std::nan(""))), Error);
}

TEST(InertiaCheck, AcceptsRealBodiesAndRejectsImpossibleInertias) {
  const auto box = calcMassProperties(makeBox({Vector3(1.0, 0.01, 0.01)}), MassSpec::mass(1));
  EXPECT_NO_THROW(validate(box, "thin rod"));
  const auto msg = [](double m, const Matrix3& I) {
    try {
      validateInertia(m, I, "link2");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(msg(1, Vector3(1, 1, 1.5).asDiagonal()), "no throw");
  EXPECT_NE(msg(1, Vector3(1, 1, -1).asDiagonal()).find("link2: inertia is not positive definite"),
            std::string::npos);
  EXPECT_NE(msg(1, Vector3(1, 1, 2.1).asDiagonal()).find("violate the triangle inequality"),
            std::string::npos);
  EXPECT_NE(msg(0, Vector3(1, 1, 1).asDiagonal()).find("link2: mass must be > 0"), std::string::npos);
  Matrix3 asym = Matrix3::Identity();
  asym(0, 1) = 0.1;
  EXPECT_NE(msg(1, asym).find("not symmetric"), std::string::npos);
  // Off-diagonal coupling can break the triangle inequality only in the principal frame.
  const Matrix3 R = someRotation();
  EXPECT_NE(msg(1, R * Vector3(0.5, 0.6, 1.2).asDiagonal() * R.transpose()).find("triangle"),
            std::string::npos);
}

TEST(Generator, BadParametersNameTheField) {
  EXPECT_THROW(makeCylinder({0.02, 0.1, 2}), Error);
  try {
    makeCapsule({0.1, 0.1, 8, 2});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("capsule.length"), std::string::npos);
  }
}

}  // namespace
}  // namespace exo::meshes
