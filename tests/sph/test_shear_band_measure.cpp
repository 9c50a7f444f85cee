// The automatic shear-band measure on synthetic particle fields whose band is known in closed
// form: a Gaussian profile of standard deviation s has full width at half maximum
// 2 sqrt(2 ln 2) s, a top-hat band of width w has w; the inclination is the band's own. Two
// crossing bands are a conjugate pair (both directions found); two parallel bands and a uniform
// field are not a band (valid = false).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "sph/analysis/shear_band_measure.hpp"

using shearband::sph::measure_shear_band;
using shearband::sph::ShearBand;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kSpacing = 0.001;

struct Band {
  double inclination;  // degrees from x
  double centre_y;     // the band passes through (0, centre_y)
  double width;        // Gaussian: standard deviation; top hat: full width
  bool top_hat = false;
};

struct Field {
  std::vector<double> x, y, strain;
};

// A 50 mm x 100 mm specimen (x from -25 to 25 mm) on a 1 mm lattice jittered by 0.3 dx, a
// background strain 0.02 with +-0.01 noise, and 0.4 of extra strain in each band.
Field banded(const std::vector<Band>& bands, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> jitter(-0.3 * kSpacing, 0.3 * kSpacing),
      noise(-0.01, 0.01);
  Field field;
  for (int row = 0; row < 100; ++row) {
    for (int column = 0; column < 50; ++column) {
      const double x = (column + 0.5) * kSpacing - 0.025 + jitter(random);
      const double y = (row + 0.5) * kSpacing + jitter(random);
      double strain = 0.02 + noise(random);
      for (const Band& b : bands) {
        const double a = b.inclination * kPi / 180.0;
        const double d = -x * std::sin(a) + (y - b.centre_y) * std::cos(a);
        strain += b.top_hat ? (std::abs(d) <= 0.5 * b.width ? 0.4 : 0.0)
                            : 0.4 * std::exp(-0.5 * d * d / (b.width * b.width));
      }
      field.x.push_back(x);
      field.y.push_back(y);
      field.strain.push_back(strain);
    }
  }
  return field;
}

ShearBand measure(const Field& field) {
  return measure_shear_band(field.x, field.y, field.strain, kSpacing);
}
}  // namespace

TEST_CASE("shear band measure: inclination and half-maximum width of a Gaussian band") {
  const double full_width = 2.0 * std::sqrt(2.0 * std::log(2.0));
  for (double inclination : {35.0, 45.0, 52.6, 60.0, 127.4}) {
    for (double deviation : {0.0015, 0.003}) {
      INFO("band at " << inclination << " deg, standard deviation " << deviation << " m");
      const ShearBand band = measure(banded({{inclination, 0.05, deviation}}, 3));
      CHECK(band.valid);
      CHECK(band.direction == Approx(inclination).margin(1.0));
      CHECK(band.inclination ==
            Approx(inclination <= 90 ? inclination : 180 - inclination).margin(1.0));
      CHECK(band.thickness == Approx(full_width * deviation).epsilon(0.08));
      // The axis passes through (0, 0.05).
      const double a = inclination * kPi / 180.0;
      CHECK(std::abs(-band.centre_x * std::sin(a) + (band.centre_y - 0.05) * std::cos(a)) <
            0.5 * kSpacing);
    }
  }
}

TEST_CASE("shear band measure: width of a top-hat band") {
  for (double width : {0.004, 0.008, 0.012}) {
    INFO("top-hat band " << width << " m wide");
    const ShearBand band = measure(banded({{55.0, 0.045, width, true}}, 5));
    CHECK(band.valid);
    CHECK(band.inclination == Approx(55.0).margin(1.0));
    CHECK(band.thickness == Approx(width).margin(0.5 * kSpacing));
  }
}

TEST_CASE("shear band measure: crossing bands are a conjugate pair, parallel bands no band") {
  const double full_width = 2.0 * std::sqrt(2.0 * std::log(2.0));
  for (double inclination : {45.0, 55.0, 65.0}) {
    INFO("X at +-" << inclination << " deg");
    const ShearBand band =
        measure(banded({{inclination, 0.05, 0.002}, {180.0 - inclination, 0.05, 0.002}}, 11));
    CHECK(band.valid);
    CHECK(band.bands == 2);
    CHECK(band.inclination == Approx(inclination).margin(1.0));
    // The two directions are theta and 180 - theta, in either order.
    CHECK(std::min(band.direction, band.second_direction) == Approx(inclination).margin(1.0));
    CHECK(std::max(band.direction, band.second_direction) ==
          Approx(180.0 - inclination).margin(1.0));
    CHECK(band.thickness == Approx(full_width * 0.002).epsilon(0.1));
    CHECK(band.second_thickness == Approx(full_width * 0.002).epsilon(0.1));
  }
  const ShearBand parallel = measure(banded({{50.0, 0.03, 0.002}, {50.0, 0.07, 0.002}}, 13));
  CHECK_FALSE(parallel.valid);
}

TEST_CASE("shear band measure: a uniform field has no band") {
  Field field = banded({}, 5);
  std::fill(field.strain.begin(), field.strain.end(), 0.01);
  const ShearBand band = measure(field);
  CHECK_FALSE(band.valid);
  CHECK(band.reason == "uniform field: nothing localised");
}
