// The shear-band measure (sph/analysis/shear_band_measure.hpp) as the biaxial and triaxial scenes
// use it for their shear_band_angle keys, on synthetic particle
// fields with a known band geometry: a single band and X-shaped pairs at inclinations spanning
// the Roscoe (45 deg), Arthur (45 + phi/4 + psi/4) and Coulomb (45 + phi/2) values, on jittered
// particles with background noise.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "sph/analysis/shear_band_measure.hpp"

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Field {
  std::vector<double> x, y, strain;
};

// A 50 mm x 100 mm specimen on a 2 mm lattice, jittered by 0.3 dx, with a band of Gaussian
// profile (half-width 3 mm, peak strain 0.4) along each given line through (0, centre) at the
// given inclinations, on top of a uniform 0.02 strain with 0.01 noise.
Field banded(const std::vector<double>& inclinations, double centre, unsigned seed) {
  const double dx = 0.002;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * dx, 0.3 * dx), noise(-0.01, 0.01);
  Field field;
  for (int row = 0; row < 50; ++row) {
    for (int column = 0; column < 25; ++column) {
      const double x = (column + 0.5) * dx - 0.025 + jitter(random);
      const double y = (row + 0.5) * dx + jitter(random);
      double strain = 0.02 + noise(random);
      for (double degrees : inclinations) {
        const double a = degrees * kPi / 180.0;
        const double distance = -(x - 0.0) * std::sin(a) + (y - centre) * std::cos(a);
        strain += 0.4 * std::exp(-0.5 * distance * distance / (0.003 * 0.003));
      }
      field.x.push_back(x);
      field.y.push_back(y);
      field.strain.push_back(strain);
    }
  }
  return field;
}
}  // namespace

TEST_CASE("shear band angle of a single synthetic band") {
  for (double inclination : {35.0, 45.0, 52.6, 60.0, 127.4}) {
    const Field field = banded({inclination}, 0.05, 3);
    const double expected = inclination <= 90.0 ? inclination : 180.0 - inclination;
    INFO("band at " << inclination << " deg");
    CHECK(shearband::sph::measure_shear_band(field.x, field.y, field.strain, 0.002).inclination ==
          Approx(expected).margin(1.5));
  }
}

TEST_CASE("shear band angle of a synthetic X-shaped pair of bands") {
  // Both branches at +-theta crossing at mid-height (the fixed-cap pattern of thesis Fig 4.6),
  // and crossing off centre.
  for (double inclination : {45.0, 50.0, 55.0}) {
    for (double centre : {0.05, 0.04}) {
      const Field field = banded({inclination, 180.0 - inclination}, centre, 11);
      INFO("X at " << inclination << " deg crossing at y = " << centre);
      CHECK(shearband::sph::measure_shear_band(field.x, field.y, field.strain, 0.002).inclination ==
            Approx(inclination).margin(1.5));
    }
  }
}

TEST_CASE("shear band angle is zero without localisation") {
  const Field field = banded({}, 0.05, 5);
  std::vector<double> uniform(field.strain.size(), 0.01);
  CHECK(shearband::sph::measure_shear_band(field.x, field.y, uniform, 0.002).inclination == 0.0);
}

TEST_CASE(
    "shear band validity: a band or an X is valid, a diffuse patch or a uniform field is not") {
  using shearband::sph::measure_shear_band;
  for (double inclination : {45.0, 52.6}) {
    const Field single = banded({inclination}, 0.05, 3);
    const auto band = measure_shear_band(single.x, single.y, single.strain, 0.002);
    INFO("single band at " << inclination << ": contrast " << band.contrast);
    CHECK(band.valid);
    // The Gaussian profile of banded() (sigma = 3 mm, on 0.02 background) is 2.355 sigma =
    // 7.1 mm wide at half height, measured across the band.
    CHECK(band.thickness == Approx(2.355 * 0.003).epsilon(0.1));
    CHECK(band.bands == 1);
    const Field cross = banded({inclination, 180.0 - inclination}, 0.05, 11);
    const auto pair = measure_shear_band(cross.x, cross.y, cross.strain, 0.002);
    CHECK(pair.valid);
    CHECK(pair.bands == 2);
  }
  // A round patch of strain (radius 12 mm) at the centre: localised but no band.
  Field patch = banded({}, 0.05, 7);
  for (std::size_t i = 0; i < patch.x.size(); ++i) {
    const double r = std::hypot(patch.x[i], patch.y[i] - 0.05);
    patch.strain[i] += 0.4 * std::exp(-0.5 * r * r / (0.012 * 0.012));
  }
  const auto diffuse = measure_shear_band(patch.x, patch.y, patch.strain, 0.002);
  INFO("diffuse patch: contrast " << diffuse.contrast);
  CHECK_FALSE(diffuse.valid);
  std::vector<double> uniform(patch.strain.size(), 0.01);
  CHECK_FALSE(measure_shear_band(patch.x, patch.y, uniform, 0.002).valid);
}
