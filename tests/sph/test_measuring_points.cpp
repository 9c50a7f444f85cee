// Measuring points (thesis §5.2, Fig 5.3b): stress and strain interpolated at fixed positions,
// whatever the particle spacing. An elastic biaxial specimen with a free cap, loaded slowly
// enough to stay quasi-static (0.01 m/s, 40 ms for 0.4 %: about 50 P-wave transits), deforms
// uniformly, so at two points (the centre and a point off every lattice) and at two spacings
// (6.25 mm and 3.125 mm, 8 x 16 and 16 x 32 particles) the readings must agree with each other
// and with plane-strain elasticity: sigma_xx = -sigma_c (the confinement, Eq 4.8) and
// sigma_yy - sigma_xx = 2 G (eps_yy - eps_xx). Measured: sigma_yy -124.6 to -125.8 kPa and
// eps_yy -0.00408 to -0.00414 over the four readings.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sph/scene.hpp"
#include "tests/sph/scene_test_support.hpp"

using namespace shearband;
using namespace shearband::testing;

namespace {

struct Reading {
  double stress[6];
  double strain[6];
};

// The last reading of each point in measuring_points.csv.
std::vector<Reading> final_readings(const std::string& spacing) {
  std::string text = replaced(kElasticBiaxial, "spacing = 0.005", "spacing = " + spacing);
  text = replaced(text, "axial_velocity = 0.05", "axial_velocity = 0.01");
  text += "measuring_points = [0.0, 0.05, 0.0087, 0.0313]\n";  // [output] is the last table
  const std::string name = "measuring_" + spacing;
  run(text, name);
  const std::string folder = output_folder(name);
  std::ifstream csv(folder + "/measuring_points.csv");
  std::string line;
  std::getline(csv, line);
  REQUIRE(line.rfind("time,point,sig_xx,sig_yy,sig_zz,sig_yz,sig_xz,sig_xy,eps_xx", 0) == 0);
  std::vector<Reading> readings(2);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string cell;
    std::getline(fields, cell, ',');
    std::getline(fields, cell, ',');
    const int point = std::stoi(cell);
    if (point != 0 && point != 1) FAIL("unexpected point index " << point);
    for (double& value : readings[point].stress) {
      std::getline(fields, cell, ',');
      value = std::stod(cell);
    }
    for (double& value : readings[point].strain) {
      std::getline(fields, cell, ',');
      value = std::stod(cell);
    }
    ++rows;
  }
  REQUIRE(rows > 10);
  return readings;
}

}  // namespace

TEST_CASE("measuring points read the same stress and strain at every spacing") {
  const double young = 16.64e6, poisson = 0.3, confinement = 50e3;
  const double shear_modulus = young / (2.0 * (1.0 + poisson));
  const std::vector<Reading> coarse = final_readings("0.00625");
  const std::vector<Reading> fine = final_readings("0.003125");
  for (int point = 0; point < 2; ++point) {
    for (const Reading* reading : {&coarse[point], &fine[point]}) {
      INFO("point " << point << (reading == &coarse[point] ? " at 6.25 mm" : " at 3.125 mm")
                    << ": sig_xx " << reading->stress[0] << ", sig_yy " << reading->stress[1]
                    << ", eps_xx " << reading->strain[0] << ", eps_yy " << reading->strain[1]);
      CHECK(reading->stress[0] == Approx(-confinement).epsilon(0.02));
      const double deviator = reading->stress[1] - reading->stress[0];
      CHECK(deviator ==
            Approx(2.0 * shear_modulus * (reading->strain[1] - reading->strain[0])).epsilon(0.02));
      // The specimen's nominal axial strain is 0.4 %; the interior reads a little more
      // (the platen contact layer is stiffer than the soil), here 2-4 %.
      CHECK(reading->strain[1] == Approx(-0.004).epsilon(0.06));
    }
    // Independent of the resolution: the two spacings agree to 2.5 % (measured: 0.9 % of the
    // deviator in stress, 1.5 % in strain at the off-lattice point).
    const double scale = std::abs(coarse[point].stress[1] - coarse[point].stress[0]);
    CHECK(std::abs(coarse[point].stress[1] - fine[point].stress[1]) < 0.025 * scale);
    CHECK(std::abs(coarse[point].strain[1] - fine[point].strain[1]) <
          0.025 * std::abs(coarse[point].strain[1]));
  }
}
