// Particles reordered by cell (PhysicsSettings::reorder_every, docs/sph.md "Particle order,
// session 12"): the engine moves its soil particles into the order of the neighbour search's
// cells, and what it shows per particle in the built numbering (particles_as_built) is the state
// of the same run without reordering to round-off; a checkpoint of a reordered engine continues
// bit for bit; the column collapse writes its outputs in the lattice's numbering, resumes to the
// same bytes and gives the same bytes with one and two threads.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <sstream>

#include "models/linear_elastic.hpp"
#include "scene_test_support.hpp"
#include "sph/engine.hpp"

using namespace shearband;
using namespace shearband::sph;

namespace {
constexpr double kSpacing = 0.01;
constexpr int kColumns = 24, kRows = 12, kGhostRows = 3;

// A soil block on a free-slip floor (ghost particles, Eq 3.28), shearing along the floor
// (v_x = rate * y) so that particles leave their cells and the lists are rebuilt. The soil is
// added in a shuffled order: the first reorder must move every particle.
Particles<2> shuffled_block(std::vector<int>& lattice_of) {
  const double rho = 2000.0;
  lattice_of.resize(kColumns * kRows);
  std::iota(lattice_of.begin(), lattice_of.end(), 0);
  std::mt19937 random(5);
  std::shuffle(lattice_of.begin(), lattice_of.end(), random);
  std::vector<int> index_of(lattice_of.size());
  for (std::size_t i = 0; i < lattice_of.size(); ++i) index_of[lattice_of[i]] = int(i);
  Particles<2> particles;
  for (const int site : lattice_of) {
    const int row = site / kColumns, column = site % kColumns;
    particles.add(Eigen::Vector2d((column + 0.5) * kSpacing, (row + 0.5) * kSpacing),
                  rho * kSpacing * kSpacing, rho, Vector6::Zero(), -1);
  }
  for (int layer = 0; layer < kGhostRows; ++layer) {
    for (int column = 0; column < kColumns; ++column) {
      particles.add(Eigen::Vector2d((column + 0.5) * kSpacing, -(layer + 0.5) * kSpacing),
                    rho * kSpacing * kSpacing, rho, Vector6::Zero(), 0,
                    index_of[layer * kColumns + column]);
    }
  }
  return particles;
}

std::vector<Wall<2>> floor_wall() {
  std::vector<Wall<2>> walls(1);
  walls[0].axis = 1;
  walls[0].side = 1.0;
  walls[0].plane = 0.0;
  walls[0].free_slip = true;
  return walls;
}

PhysicsSettings settings(long reorder_every) {
  PhysicsSettings physics;
  physics.spacing = kSpacing;
  physics.smoothing_ratio = 1.2;
  physics.density = 2000.0;
  physics.courant = 0.2;
  physics.kernel_correction.enabled = false;
  physics.confinement.surface_detector = false;
  physics.reorder_every = reorder_every;
  return physics;
}

void shear(Engine<2>& engine) {
  auto& velocity = engine.soil_velocity();
  for (std::size_t i = 0; i < engine.particles().soil_count; ++i) {
    velocity[i] << 20.0 * engine.particles().position[i][1], 0.0;
  }
}

const LinearElastic& elastic_model() {
  static const LinearElastic model(ElasticConstants::from_young_poisson(1e6, 0.3));
  return model;
}
}  // namespace

TEST_CASE("a reordered engine shows each particle in its built numbering, as a run in order") {
  std::vector<int> lattice_of;
  const Particles<2> particles = shuffled_block(lattice_of);
  Engine<2> plain(settings(0), elastic_model(), particles, floor_wall());
  Engine<2> reordered(settings(1), elastic_model(), particles, floor_wall());
  shear(plain);
  shear(reordered);
  constexpr long kSteps = 300;
  for (long s = 0; s < kSteps; ++s) {
    plain.step();
    reordered.step();
  }
  REQUIRE(plain.reorders() == 0);
  REQUIRE(reordered.neighbour_rebuilds() > 2);
  CHECK(reordered.reorders() == reordered.neighbour_rebuilds());
  // The particles were moved: the built numbering was a shuffle of the lattice, memory order
  // now follows the cells.
  const std::vector<int>& original = reordered.original_index();
  long moved = 0;
  for (std::size_t k = 0; k < original.size(); ++k) moved += original[k] != int(k);
  CHECK(moved > long(original.size()) / 2);
  // In the built numbering, the same state to round-off (the gathers add a particle's pairs in
  // another order after a rebuild); the sheared block has moved by several spacings, so a
  // particle read in memory order instead would be off by a spacing or more.
  const Particles<2>& as_built = reordered.particles_as_built();
  const Particles<2>& expected = plain.particles();
  REQUIRE(as_built.soil_count == expected.soil_count);
  double position_error = 0.0, stress_error = 0.0, stress_scale = 0.0, travel = 0.0;
  for (std::size_t i = 0; i < expected.soil_count; ++i) {
    position_error = std::max(position_error, (as_built.position[i] - expected.position[i]).norm());
    stress_error = std::max(
        stress_error, (as_built.state[i].stress - expected.state[i].stress).cwiseAbs().maxCoeff());
    stress_scale = std::max(stress_scale, expected.state[i].stress.cwiseAbs().maxCoeff());
    travel = std::max(travel, expected.displacement[i].norm());
  }
  INFO("position " << position_error << " m, stress " << stress_error << " of " << stress_scale
                   << " Pa, largest travel " << travel << " m");
  CHECK(travel > 3.0 * kSpacing);
  CHECK(position_error < 1e-12);
  CHECK(stress_error < 1e-9 * stress_scale);
  // The ghosts follow their own soil particle into its new slot.
  for (std::size_t b = as_built.soil_count; b < as_built.size(); ++b) {
    CHECK(as_built.mirror[b] == expected.mirror[b]);
    const int image = reordered.particles().mirror[b];
    CHECK(original[image] == expected.mirror[b]);
  }
}

TEST_CASE("a checkpoint of a reordered engine continues bit for bit") {
  std::vector<int> lattice_of;
  const Particles<2> particles = shuffled_block(lattice_of);
  Engine<2> straight(settings(1), elastic_model(), particles, floor_wall());
  shear(straight);
  for (long s = 0; s < 150; ++s) straight.step();
  REQUIRE(straight.reorders() > 1);
  std::stringstream checkpoint;
  straight.save(checkpoint);
  Engine<2> resumed(settings(1), elastic_model(), particles, floor_wall());
  resumed.restore(checkpoint);
  for (long s = 0; s < 150; ++s) {
    straight.step();
    resumed.step();
  }
  CHECK(resumed.reorders() == straight.reorders());
  CHECK(resumed.original_index() == straight.original_index());
  const Particles<2>& a = straight.particles();
  const Particles<2>& b = resumed.particles();
  CHECK(a.mirror == b.mirror);
  bool same = true;
  for (std::size_t i = 0; i < a.soil_count; ++i) {
    same = same && a.position[i] == b.position[i] && a.velocity[i] == b.velocity[i] &&
           a.density[i] == b.density[i] && a.state[i].stress == b.state[i].stress;
  }
  CHECK(same);
  CHECK(resumed.internal_work() == straight.internal_work());
}

namespace {
const std::string kExample =
    std::string(SHEARBAND_SOURCE_DIR) + "/examples/sph/column-collapse.toml";

std::vector<std::vector<double>> rows_of(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

std::vector<std::string> collapse(long reorder_every, int threads) {
  return {"sph.spacing=0.01",
          "loading.duration=0.2",
          "output.frames=1",
          "output.plots=false",
          "output.snapshots=[0.0, 0.2]",
          "sph.reorder_every=" + std::to_string(reorder_every),
          "run.threads=" + std::to_string(threads)};
}
}  // namespace

TEST_CASE("column-collapse scene: a reordered run writes the lattice's numbering and resumes") {
  using testing::contents;
  const std::string in_order = testing::output_folder("order_plain");
  const std::string reordered = testing::output_folder("order_reordered");
  const std::string stopped = testing::output_folder("order_stopped");
  const std::string two = testing::output_folder("order_two_threads");
  for (const auto& folder : {in_order, reordered, stopped, two})
    std::filesystem::remove_all(folder);
  sph::RunOptions options;
  options.directory = in_order;
  const nlohmann::json plain = testing::run_file(kExample, collapse(0, 1), options);
  options.directory = reordered;
  const nlohmann::json summary = testing::run_file(kExample, collapse(1, 1), options);
  REQUIRE(plain["status"] == "finished");
  REQUIRE(summary["status"] == "finished");
  CHECK(plain["particle_reorders"] == 0);
  // Every rebuild in a step reorders; the scene's first rate evaluation builds the lists once
  // before any step.
  CHECK(summary["particle_reorders"].get<long>() > 2);
  CHECK(summary["particle_reorders"].get<long>() <= summary["neighbour_rebuilds"].get<long>());

  // snapshot_01 is the lattice as built (x, y, deviatoric strain, displacement, material);
  // snapshot_02 the collapse at 0.2 s, particle for particle the run in order to round-off.
  CHECK(contents(reordered + "/snapshot_01.csv") == contents(in_order + "/snapshot_01.csv"));
  const auto lattice = rows_of(contents(in_order + "/snapshot_01.csv"));
  const auto expected = rows_of(contents(in_order + "/snapshot_02.csv"));
  const auto found = rows_of(contents(reordered + "/snapshot_02.csv"));
  REQUIRE(found.size() == expected.size());
  REQUIRE(found.size() == lattice.size());
  double position_error = 0.0, travel = 0.0;
  for (std::size_t i = 0; i < found.size(); ++i) {
    position_error = std::max({position_error, std::abs(found[i][0] - expected[i][0]),
                               std::abs(found[i][1] - expected[i][1])});
    travel = std::max(travel, expected[i][3]);
  }
  INFO("largest position difference " << position_error << " m, largest travel " << travel);
  CHECK(travel > 0.05);
  CHECK(position_error < 1e-6);  // the 10 mm lattice's spacing is 1e-2
  for (const char* key : {"runout", "final_height", "front"}) {
    INFO(key);
    CHECK(summary[key].get<double>() == Approx(plain[key].get<double>()).margin(1e-6));
  }

  // Stopped half way and resumed: the same bytes as the run straight through.
  const long steps = summary["steps"].get<long>();
  options.directory = stopped;
  options.stop_after_steps = steps / 2 + 3;
  CHECK(testing::run_file(kExample, collapse(1, 1), options)["status"] == "interrupted");
  options.stop_after_steps = 0;
  options.resume = stopped;
  CHECK(testing::run_file(kExample, collapse(1, 1), options)["status"] == "finished");
  for (const char* file : {"/history.csv", "/snapshot_02.csv", "/particles_000001.vtp",
                           "/free_surface_profile.csv", "/failure_surface.csv"}) {
    INFO(file);
    const std::string bytes = contents(reordered + file);
    CHECK(!bytes.empty());
    CHECK(contents(stopped + file) == bytes);
  }

  // Two threads: the same bytes as one.
  options = sph::RunOptions();
  options.directory = two;
  CHECK(testing::run_file(kExample, collapse(1, 2), options)["status"] == "finished");
  for (const char* file : {"/history.csv", "/snapshot_02.csv", "/particles_000001.vtp"}) {
    INFO(file);
    CHECK(contents(two + file) == contents(reordered + file));
  }
}
