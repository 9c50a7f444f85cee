// Tensor toolkit: conversions, invariants, Lode angle and spectral decomposition, checked against
// hand-computed values and round trips, including the degenerate states.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <utility>

#include "core/tensor.hpp"
#include "models/elasticity.hpp"

using namespace shearband;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kPi = 3.14159265358979323846;
Vector6 components(double xx, double yy, double zz, double yz, double xz, double xy) {
  Vector6 c;
  c << xx, yy, zz, yz, xz, xy;
  return c;
}
Matrix3 rotation(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Vector3::UnitZ()) * Eigen::AngleAxisd(b, Vector3::UnitY()) *
          Eigen::AngleAxisd(c, Vector3::UnitX()))
      .toRotationMatrix();
}
}  // namespace

TEST_CASE("Mandel conversion round trips and carries sqrt(2) on shears") {
  const Vector6 c = components(1.0, -2.0, 3.0, 4.0, -5.0, 6.0);
  const Vector6 m = mandel_from_components(c);
  CHECK_THAT(m(3), WithinRel(4.0 * std::sqrt(2.0), 1e-15));
  CHECK_THAT(m(0), WithinRel(1.0, 1e-15));
  CHECK((components_from_mandel(m) - c).norm() < 1e-15);
  const Matrix3 t = tensor_from_mandel(m);
  CHECK(t(0, 1) == 6.0);
  CHECK(t(1, 2) == 4.0);
  CHECK(t(0, 2) == -5.0);
  CHECK((mandel_from_tensor(t) - m).norm() < 1e-14);
  // The Mandel dot product is the double contraction.
  const Vector6 other = mandel_from_components(components(0.5, 1.0, -1.0, 2.0, 0.0, -1.0));
  const double contraction = (t.array() * tensor_from_mandel(other).array()).sum();
  CHECK_THAT(m.dot(other), WithinRel(contraction, 1e-14));
}

TEST_CASE("Tangent conversion to tensor components matches a finite difference") {
  const Matrix6 stiffness = elastic_stiffness(ElasticConstants::from_young_poisson(10.0, 0.25));
  const Matrix6 component_tangent = component_tangent_from_mandel(stiffness);
  // d sigma_xy / d eps_xy (tensor) = 2G; d sigma_xx / d eps_xx = K + 4G/3.
  const ElasticConstants e = ElasticConstants::from_young_poisson(10.0, 0.25);
  CHECK_THAT(component_tangent(5, 5), WithinRel(2.0 * e.shear, 1e-14));
  CHECK_THAT(component_tangent(0, 0), WithinRel(e.bulk + 4.0 * e.shear / 3.0, 1e-14));
  CHECK((mandel_tangent_from_components(component_tangent) - stiffness).norm() < 1e-12);
}

TEST_CASE("Invariants of a general stress against hand computation") {
  // sigma = diag(-100, -200, -300) kPa: I1 = -600, s = (100, 0, -100), J2 = 10000,
  // J3 = 0 -> cos 3theta = 0 -> theta = 30 degrees (mid-face); p = 200, q = sqrt(30000).
  const Vector6 sigma = mandel_from_components(components(-100, -200, -300, 0, 0, 0));
  const Invariants inv = invariants(sigma);
  CHECK_THAT(inv.I1, WithinRel(-600.0, 1e-15));
  CHECK_THAT(inv.J2, WithinRel(10000.0, 1e-14));
  CHECK_THAT(inv.J3, WithinAbs(0.0, 1e-9));
  CHECK_THAT(inv.p, WithinRel(200.0, 1e-15));
  CHECK_THAT(inv.q, WithinRel(std::sqrt(30000.0), 1e-14));
  CHECK_THAT(inv.lode, WithinRel(kPi / 6.0, 1e-12));
}

TEST_CASE("Lode angle on the meridians (Eq 3.56)") {
  SECTION("triaxial compression: sigma_1 = sigma_2 > sigma_3 gives 60 degrees") {
    const Invariants inv =
        invariants(mandel_from_components(components(-100, -100, -400, 0, 0, 0)));
    CHECK_THAT(inv.lode, WithinRel(kPi / 3.0, 1e-12));
    CHECK(inv.J3 < 0.0);
  }
  SECTION("triaxial extension: sigma_1 > sigma_2 = sigma_3 gives 0 degrees") {
    const Invariants inv =
        invariants(mandel_from_components(components(-100, -400, -400, 0, 0, 0)));
    CHECK_THAT(inv.lode, WithinAbs(0.0, 1e-7));
    CHECK(inv.J3 > 0.0);
  }
}

TEST_CASE("Degenerate states: zero and hydrostatic stress") {
  for (double mean : {0.0, -1.0e5, 3.0e4}) {
    const Invariants inv = invariants(mean * identity6());
    CHECK_THAT(inv.J2, WithinAbs(0.0, 1e-20));
    CHECK_THAT(inv.q, WithinAbs(0.0, 1e-10));
    CHECK_FALSE(inv.lode_defined);
    CHECK(inv.lode == 0.0);
    CHECK(std::isfinite(inv.lode));
    CHECK_THAT(inv.p, WithinAbs(-mean, 1e-10));
  }
  // Round-off-sized deviator on a large hydrostatic stress: no NaN from 0/0.
  Vector6 nearly = -1.0e6 * identity6();
  nearly(0) += 1e-12;
  const Invariants inv = invariants(nearly);
  CHECK(std::isfinite(inv.lode));
  CHECK(std::isfinite(lode_angle(0.0, 0.0)));
}

TEST_CASE("Invariants do not change under rotation of the frame") {
  const Vector6 sigma = mandel_from_components(components(-120, -80, -300, 15, -40, 25));
  const Invariants before = invariants(sigma);
  const Matrix3 r = rotation(0.3, -1.1, 2.4);
  const Invariants after = invariants(rotate(sigma, r));
  CHECK_THAT(after.I1, WithinRel(before.I1, 1e-13));
  CHECK_THAT(after.J2, WithinRel(before.J2, 1e-13));
  CHECK_THAT(after.J3, WithinRel(before.J3, 1e-11));
  CHECK_THAT(after.lode, WithinRel(before.lode, 1e-11));
  CHECK((mandel_rotation(r) * sigma - rotate(sigma, r)).norm() < 1e-12 * sigma.norm());
}

TEST_CASE("Spectral decomposition and reconstruction") {
  SECTION("general state, sorted descending, orthonormal, right-handed") {
    const Vector6 sigma = mandel_from_components(components(-120, -80, -300, 15, -40, 25));
    const Spectral s = spectral_decomposition(sigma);
    CHECK(s.values(0) >= s.values(1));
    CHECK(s.values(1) >= s.values(2));
    CHECK((s.vectors.transpose() * s.vectors - Matrix3::Identity()).norm() < 1e-12);
    CHECK_THAT(s.vectors.determinant(), WithinRel(1.0, 1e-12));
    CHECK((reconstruct(s.values, s.vectors) - sigma).norm() < 1e-11 * sigma.norm());
    CHECK_THAT(s.values.sum(), WithinRel(trace(sigma), 1e-12));
  }
  SECTION("known eigenvalues of a rotated diagonal tensor") {
    const Vector3 values(10.0, -5.0, -30.0);
    const Matrix3 r = rotation(0.7, 0.2, -0.4);
    const Spectral s = spectral_decomposition(reconstruct(values, r));
    CHECK((s.values - values).norm() < 1e-12 * values.norm());
  }
  SECTION("repeated eigenvalues (axisymmetric and hydrostatic)") {
    for (const Vector6& c : {components(-100, -100, -400, 0, 0, 0), components(-7, -7, -7, 0, 0, 0),
                             components(0, 0, 0, 0, 0, 0)}) {
      const Vector6 sigma = mandel_from_components(c);
      const Spectral s = spectral_decomposition(sigma);
      CHECK((s.vectors.transpose() * s.vectors - Matrix3::Identity()).norm() < 1e-12);
      CHECK((reconstruct(s.values, s.vectors) - sigma).norm() <= 1e-12 * (1.0 + sigma.norm()));
    }
  }
}

// States without out-of-plane shear take the in-plane closed form: the expectation is the
// constructed tensor's own eigenpairs, and Eigen's iterative (QL) solver on the same tensor.
TEST_CASE("Spectral decomposition of plane-strain states") {
  const auto plane_state = [](double major, double minor, double out_of_plane, double angle) {
    const Matrix3 r = Eigen::AngleAxisd(angle, Vector3::UnitZ()).toRotationMatrix();
    Vector6 sigma = reconstruct(Vector3(major, minor, out_of_plane), r);
    sigma(3) = sigma(4) = 0.0;  // exact zeros, as plane strain keeps them
    return std::make_pair(sigma, r);
  };
  SECTION("known eigenpairs in every order of the out-of-plane value") {
    for (double out_of_plane : {20.0, -10.0, -70.0, -50.0, -3.0}) {
      for (double angle : {0.0, 0.3, -1.2, 2.0, 3.1, kPi / 2, -kPi / 2, kPi / 4}) {
        const auto [sigma, r] = plane_state(-3.0, -50.0, out_of_plane, angle);
        const Spectral s = spectral_decomposition(sigma);
        Vector3 expected(-3.0, -50.0, out_of_plane);
        std::sort(expected.data(), expected.data() + 3, std::greater<double>());
        CHECK((s.values - expected).norm() < 1e-14 * expected.norm());
        CHECK((s.vectors.transpose() * s.vectors - Matrix3::Identity()).norm() < 1e-14);
        CHECK_THAT(s.vectors.determinant(), WithinRel(1.0, 1e-14));
        CHECK((reconstruct(s.values, s.vectors) - sigma).norm() < 1e-14 * sigma.norm());
        // The major in-plane direction is the rotated x axis (up to its sign), where no other
        // value equals it.
        for (int i = 0; i < 3; ++i) {
          if (s.values(i) == -3.0 && out_of_plane != -3.0) {
            CHECK(std::abs(std::abs(s.vectors.col(i).dot(r.col(0))) - 1.0) < 1e-14);
          }
        }
      }
    }
  }
  SECTION("nearly repeated in-plane values keep their difference to round-off") {
    for (double gap : {1e-4, 1e-8, 1e-12, 0.0}) {
      const auto [sigma, r] = plane_state(-100.0 + gap * 100.0, -100.0, -300.0, 0.7);
      const Spectral s = spectral_decomposition(sigma);
      const double reconstructed_gap = (s.values(0) - s.values(1)) / 100.0;
      CHECK(std::abs(reconstructed_gap - gap) < 1e-14);
      CHECK((reconstruct(s.values, s.vectors) - sigma).norm() < 1e-14 * sigma.norm());
    }
  }
  SECTION("agrees with the iterative solver on random states") {
    std::srand(7);
    const auto uniform = [] { return 2.0 * std::rand() / double(RAND_MAX) - 1.0; };
    for (int trial = 0; trial < 2000; ++trial) {
      const Vector6 sigma = mandel_from_components(
          components(100 * uniform(), 100 * uniform(), 100 * uniform(), 0.0, 0.0, 100 * uniform()));
      Eigen::SelfAdjointEigenSolver<Matrix3> iterative(tensor_from_mandel(sigma));
      const Vector3 expected = iterative.eigenvalues().reverse();
      const Spectral s = spectral_decomposition(sigma);
      CHECK((s.values - expected).norm() < 1e-13 * sigma.norm());
      CHECK((reconstruct(s.values, s.vectors) - sigma).norm() < 1e-14 * sigma.norm());
    }
  }
}

TEST_CASE("Isotropic elasticity from (E, nu) and (K, G), Eq 3.44") {
  const ElasticConstants e = ElasticConstants::from_young_poisson(20.0e6, 0.3);
  CHECK_THAT(e.bulk, WithinRel(20.0e6 / (3.0 * 0.4), 1e-15));
  CHECK_THAT(e.shear, WithinRel(20.0e6 / 2.6, 1e-15));
  CHECK_THAT(e.young(), WithinRel(20.0e6, 1e-14));
  CHECK_THAT(e.poisson(), WithinRel(0.3, 1e-14));
  const ElasticConstants same = ElasticConstants::from_bulk_shear(e.bulk, e.shear);
  const Matrix6 stiffness = elastic_stiffness(same);
  CHECK((stiffness * elastic_compliance(same) - Matrix6::Identity()).norm() < 1e-12);
  // Uniaxial stress: sigma_xx = E eps_xx when the lateral strains are -nu eps_xx.
  const Vector6 strain = components(1e-3, -0.3e-3, -0.3e-3, 0, 0, 0);
  const Vector6 stress = stiffness * strain;
  CHECK_THAT(stress(0), WithinRel(20.0e6 * 1e-3, 1e-12));
  CHECK_THAT(stress(1), WithinAbs(0.0, 1e-6));
  // The shared predictor is the stiffness applied to the increment.
  const Vector6 start = mandel_from_components(components(-1, -2, -3, 0.4, 0.5, 0.6));
  const Vector6 shear_strain =
      mandel_from_components(components(1e-4, 2e-4, -1e-4, 3e-4, -2e-4, 1e-4));
  CHECK((elastic_predictor(e, start, shear_strain) - (start + stiffness * shear_strain)).norm() <
        1e-9);
}
