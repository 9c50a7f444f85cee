// The biaxial scene with [heterogeneity] (thesis §5.5.2, Eqs 5.31-5.32): one model per soil
// particle. Checked against the homogeneous run (c3 = 0 gives its bytes), against the closed-form
// bounds of the Weibull factors (every factor 1 - c3 zeta lies in [1 - c3 zeta_max, 1], so an
// elastic specimen is softer than the homogeneous one, but not softer than its weakest factor),
// and for repeatability by seed.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "scene_test_support.hpp"

using namespace shearband;
using namespace shearband::testing;

namespace {
std::string heterogeneous(double c3, int seed) {
  std::ostringstream table;
  table << "[heterogeneity]\nc1 = 2.0\nc2 = 0.5\nc3 = " << c3 << "\nseed = " << seed
        << "\nproperties = \"young\"\n";
  return std::string(kElasticBiaxial) + table.str();
}

// The last row's deviatoric stress of a run's history.
double final_deviatoric_stress(const std::string& folder) {
  std::istringstream in(contents(folder + "/history.csv"));
  std::string line, header, last;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  std::stringstream names(header), values(last);
  std::string name, value;
  while (std::getline(names, name, ',') && std::getline(values, value, ',')) {
    if (name == "deviatoric_stress") return std::stod(value);
  }
  return NAN;
}
}  // namespace

TEST_CASE("a heterogeneous biaxial: c3 = 0 is the homogeneous run, c3 > 0 is bounded softer") {
  for (const char* name : {"hetero_none", "hetero_zero", "hetero_a", "hetero_b"})
    std::filesystem::remove_all(output_folder(name));
  run(kElasticBiaxial, "hetero_none");
  run(heterogeneous(0.0, 7), "hetero_zero");
  run(heterogeneous(0.1, 7), "hetero_a");
  run(heterogeneous(0.1, 7), "hetero_b");
  const std::string none = contents(output_folder("hetero_none") + "/history.csv");
  REQUIRE_FALSE(none.empty());
  CHECK(contents(output_folder("hetero_zero") + "/history.csv") == none);
  const std::string a = contents(output_folder("hetero_a") + "/history.csv");
  CHECK(a != none);
  CHECK(contents(output_folder("hetero_b") + "/history.csv") == a);

  // Eq 5.31's density peaks at r = c2 ((c1 - 1) / c1)^(1/c1): for c1 = 2, c2 = 0.5 that is
  // zeta_max = (c1/c2) sqrt(1/2) exp(-1/2).
  const double zeta_max = 4.0 * std::sqrt(0.5) * std::exp(-0.5);
  const double homogeneous = final_deviatoric_stress(output_folder("hetero_none"));
  const double softer = final_deviatoric_stress(output_folder("hetero_a"));
  REQUIRE(homogeneous > 0.0);
  CHECK(softer < homogeneous);
  CHECK(softer > (1.0 - 0.1 * zeta_max) * homogeneous);
}

namespace {
// The columns of a run's history.csv by name.
std::map<std::string, std::vector<double>> history_columns(const std::string& folder) {
  std::istringstream in(contents(folder + "/history.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (std::size_t c = 0; c < names.size() && std::getline(cells, cell, ','); ++c) {
      columns[names[c]].push_back(std::stod(cell));
    }
  }
  return columns;
}
}  // namespace

TEST_CASE(
    "heterogeneous softening biaxial: det Q <= 0 before the peak inside the later band, "
    "second-order work vanishing at the peak") {
  // Thesis §5.5.2, Figs 5.17-5.20: Table 5.1 soil (examples/sph/biaxial-softening.toml, nonlocal
  // l_c = 3 mm) with the Weibull field of Eqs 5.31-5.32 on E and phi, the thesis' two degrees of
  // randomness c3 = 0.1 and 0.3 (its c1, c2 are not in the text: c1 = 2, c2 = 0.5 here), dx = 4 mm
  // (20 x 30 particles), to 3 % axial strain. c3 = 0.1 forms an X of two bands, c3 = 0.3 with
  // seed 2 a tilted X whose first det Q <= 0 is inside the specimen, not at a platen corner
  // (docs/validation.md, "Heterogeneous localisation", has seeds 1-3 and why seed 3 is not used).
  const auto [c3, seed] = GENERATE(table<const char*, const char*>({{"0.1", "1"}, {"0.3", "2"}}));
  INFO("c3 = " << c3 << ", seed " << seed);
  sph::RunOptions options;
  const std::string folder = output_folder(std::string("heterogeneous_localisation_") + c3);
  options.directory = folder;
  const nlohmann::json summary = run_file(
      std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/biaxial-softening.toml",
      {"sph.spacing=0.004", "loading.axial_strain=0.03", "output.frames=0", "output.plots=false",
       "output.localisation=true", "heterogeneity.c1=2.0", "heterogeneity.c2=0.5",
       std::string("heterogeneity.c3=") + c3, std::string("heterogeneity.seed=") + seed},
      options);
  const nlohmann::json& localisation = summary["localisation"];
  const nlohmann::json& band = summary["shear_band"];
  INFO(localisation.dump() << "\n" << band.dump());
  const double peak_strain = summary["axial_strain_at_peak"].get<double>();
  REQUIRE(localisation["detQ_onset"].is_object());
  REQUIRE(localisation["second_order_work_onset"].is_object());
  const double detq_strain = localisation["detQ_onset"]["axial_strain"].get<double>();
  const double work_strain = localisation["second_order_work_onset"]["axial_strain"].get<double>();

  // (a) Eq 5.34 first holds before the peak of q (Fig 5.17-5.18: at the end of the elastic part),
  // and where it first holds the band forms: the particles lie, at the end of the run, within
  // the band's half thickness (the measure's full width at half maximum) of its centre line, with
  // a margin of one spacing: the measure places the band's edges between lattice rows one
  // spacing apart, so a particle of the row at the edge may sit up to one spacing outside them
  // (for an X, within either band).
  CHECK(detq_strain < peak_strain);
  REQUIRE(band["valid"].get<bool>());
  const double spacing = 0.004;
  // The band's axis, and for a conjugate pair (an X) the second band's too.
  struct Axis {
    double direction, x, y, reach;
  };
  constexpr double kRadians = 3.14159265358979323846 / 180.0;
  std::vector<Axis> axes = {{band["direction"].get<double>() * kRadians,
                             band["centre"][0].get<double>(), band["centre"][1].get<double>(),
                             0.5 * band["thickness"].get<double>() + spacing}};
  if (band["bands"].get<int>() == 2) {
    const nlohmann::json& second = band["conjugate"];
    axes.push_back({second["direction"].get<double>() * kRadians, second["centre"][0].get<double>(),
                    second["centre"][1].get<double>(),
                    0.5 * second["thickness"].get<double>() + spacing});
  }
  const nlohmann::json& first = localisation["detQ_onset_particles"]["position_at_end"];
  REQUIRE(first.size() >= 1);
  for (const auto& p : first) {
    bool inside = false;
    for (const Axis& axis : axes) {
      const double across = -(p[0].get<double>() - axis.x) * std::sin(axis.direction) +
                            (p[1].get<double>() - axis.y) * std::cos(axis.direction);
      inside = inside || std::abs(across) <= axis.reach;
    }
    CHECK(inside);
  }

  // (b) Second-order work. While the soil is elastic (after the loading ramp of 0.15 %, before
  // det Q first turns negative) every particle follows the plane-strain biaxial increment
  // d sigma = (0, 1, nu) d sigma_y at constant sigma_x, for which the normalised work
  // d sigma : d eps / (|d sigma| |d eps|) is (1 - nu) / (sqrt(1 + nu^2) sqrt((1 - nu)^2 + nu^2))
  // = 0.951 at nu = 0.2 whatever E (the field scales E, not nu). Past yield it vanishes: the
  // volume sum of d sigma : d eps equals the work of the boundary traction increments (Hill's
  // lemma), d q d eps_a per unit volume at constant confinement, so it changes sign only where q
  // is stationary, on the flat top of the curve (within 2 % of the peak), and there it must be
  // far below its elastic value at the peak row (Figs 5.19b-5.20b: the peak just past zero).
  const auto columns = history_columns(folder);
  const auto& strain = columns.at("axial_strain");
  const auto& q = columns.at("deviatoric_stress");
  const auto& work = columns.at("d2W_normalised");
  const double nu = 0.2;
  const double elastic =
      (1.0 - nu) / (std::sqrt(1.0 + nu * nu) * std::sqrt((1.0 - nu) * (1.0 - nu) + nu * nu));
  double sum = 0.0, peak = 0.0, at_peak = 0.0, low = 1.0, high = 0.0;
  int count = 0;
  for (std::size_t r = 0; r < strain.size(); ++r) {
    if (strain[r] > 0.002 && strain[r] < detq_strain) {
      sum += work[r];
      ++count;
    }
    if (q[r] > peak) {
      peak = q[r];
      at_peak = work[r];
    }
  }
  for (std::size_t r = 0; r < strain.size(); ++r) {
    if (q[r] < 0.98 * peak) continue;
    low = std::min(low, strain[r]);
    high = std::max(high, strain[r]);
  }
  REQUIRE(count > 10);
  CHECK(sum / count == Approx(elastic).epsilon(0.02));
  CHECK(work_strain > detq_strain);
  CHECK(work_strain >= low);
  CHECK(work_strain <= high);
  CHECK(std::abs(at_peak) < 0.2 * elastic);
}
