// The Mohr-Coulomb yield value on the edges, where two principal stresses coincide and the
// closed-form eigenvalues lose about sqrt(round-off): issue 13's fuzzing found edge returns
// reported 1.4-2e-8 of the stress outside the surface by yield_value while an independent
// eigen-solution (Jacobi, in double precision) put them on it to 7e-12 Pa (docs/robustness.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "models/model.hpp"
#include "tests/models/model_config_support.hpp"

using namespace shearband;

namespace {

const char* kMohrCoulomb =
    "[material]\nmodel = \"mohr-coulomb\"\nE = 20.0e6\nnu = 0.3\ncohesion = 10.0e3\n"
    "friction_angle = 30.0\ndilation_angle = 10.0\n";

// A rotation from three angles (z-y-z Euler).
Matrix3 rotation(double a, double b, double c) {
  const auto about_z = [](double t) {
    Matrix3 r;
    r << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
    return r;
  };
  Matrix3 about_y;
  about_y << std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b);
  return about_z(a) * about_y * about_z(c);
}

}  // namespace

TEST_CASE("the yield value is zero to round-off on both edges, in any orientation") {
  const auto model = shearband_test::build_model(kMohrCoulomb, "test.toml");
  const double phi = 30.0 * M_PI / 180.0, c = 10e3;
  std::mt19937 random(13);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), minor(-2e5, 1e4);
  double largest = 0.0;
  for (int k = 0; k < 400; ++k) {
    // On the main plane (sigma_1 - sigma_3) + (sigma_1 + sigma_3) sin phi = 2 c cos phi, with
    // sigma_2 equal to sigma_1 (extension edge) or to sigma_3 (compression edge).
    const double s3 = minor(random);
    const double s1 =
        (2.0 * c * std::cos(phi) + s3 * (1.0 - std::sin(phi))) / (1.0 + std::sin(phi));
    const double s2 = k % 2 == 0 ? s1 : s3;
    const Matrix3 r = rotation(angle(random), angle(random), angle(random));
    const Matrix3 tensor = r * Vector3(s1, s2, s3).asDiagonal() * r.transpose();
    MaterialState state;
    state.stress = mandel_from_tensor(tensor);
    const double scale = std::max(std::abs(s1), std::abs(s3));
    largest = std::max(largest, std::abs(model->yield_value(state, StepContext{})) / scale);
  }
  CHECK(largest < 1e-12);
}

TEST_CASE("the fuzzing finding: an edge return's state is on the surface by yield_value") {
  const auto model = shearband_test::build_model(kMohrCoulomb, "test.toml");
  // The state `step` printed after the edge return (tensor components); Jacobi rotations in
  // double precision give principal stresses 6983.705312718566, 6983.705312718562,
  // -13689.900213221856 and a main-plane value of 7e-12 Pa.
  Vector6 components;
  components << -7001.9648357115639, 4360.8449709499491, 2918.630276976889, -3265.2908136275528,
      -7540.0794809140343, -6056.6046251488615;
  MaterialState state;
  state.stress = mandel_from_components(components);
  state.internal[0] = 0.033829513366600575;
  CHECK(std::abs(model->yield_value(state, StepContext{})) < 1e-8);  // Pa; was 2.1e-4
}
