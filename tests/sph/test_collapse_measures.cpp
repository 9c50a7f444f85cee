// Run-out, final height, free-surface profile and failure-surface extraction (sph/analysis) on
// synthetic particle sets whose answers follow from the lattice: an undeformed column, a wedge
// deposit with a closed-form surface, ejected particles, and a band around a known circle.
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>
#include <random>

#include "core/errors.hpp"
#include "sph/analysis/collapse_measures.hpp"
#include "sph/analysis/failure_surface.hpp"
#include "sph/geometry/presets.hpp"

using namespace shearband;
using namespace shearband::sph;
using namespace shearband::sph::analysis;
using Catch::Matchers::WithinAbs;

namespace {
std::vector<Point> lattice_fill(const geometry::Polygon& polygon, double dx) {
  std::vector<Point> positions;
  for (const auto& p : geometry::fill_regions({polygon}, geometry::Lattice{dx, Point::Zero()}))
    positions.push_back(p.position);
  return positions;
}
}  // namespace

TEST_CASE("main deposit: the largest cluster of a direct search over every pair") {
  // Clumps, chains and scattered particles whose links (closer than 1.5 dx) a direct O(n^2)
  // union over every pair finds: main_deposit, which links neighbouring cells only, must pick
  // the same particles, ties included (the cluster holding the lowest index).
  const double dx = 0.01, link = 1.5 * dx;
  std::mt19937 random(19);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Point> positions;
    const int clumps = 1 + trial % 4;
    for (int c = 0; c < clumps; ++c) {
      const Point centre(0.3 * uniform(random) - 0.1, 0.2 * uniform(random) - 0.05);
      const int count = 20 + int(60 * uniform(random));
      for (int k = 0; k < count; ++k)
        positions.push_back(centre + Point(0.08 * uniform(random), 0.04 * uniform(random)));
    }
    for (int k = 0; k < 15; ++k)  // scattered, on and off cell edges
      positions.push_back(Point(std::round(40 * uniform(random)) * link - 0.2,
                                std::round(20 * uniform(random)) * link - 0.1));
    const int n = int(positions.size());
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](int i) {
      while (parent[i] != i) i = parent[i];
      return i;
    };
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if ((positions[i] - positions[j]).squaredNorm() < link * link) parent[find(i)] = find(j);
    std::vector<int> size(n, 0);
    for (int i = 0; i < n; ++i) ++size[find(i)];
    int largest = 0;
    for (int i = 1; i < n; ++i)
      if (size[find(i)] > size[find(largest)]) largest = i;
    std::vector<int> expected;
    for (int i = 0; i < n; ++i)
      if (find(i) == find(largest)) expected.push_back(i);
    INFO("trial " << trial << ": " << n << " particles, largest cluster " << expected.size());
    CHECK(main_deposit(positions, link) == expected);
  }
}

TEST_CASE("undeformed Bui 2008 column: front L0, run-out 0, final height H0, flat profile") {
  const double dx = 0.002;
  const geometry::ColumnGeometry column{0.2, 0.1, 0.5, 0.15};
  const auto positions = lattice_fill(geometry::column_polygon(column), dx);
  const CollapseMeasures m = measure_collapse(positions, column.width, DepositFrame{dx});
  CHECK_THAT(m.front, WithinAbs(0.2, 1e-12));
  CHECK_THAT(m.runout, WithinAbs(0.0, 1e-12));
  CHECK_THAT(m.final_height, WithinAbs(0.1, 1e-12));
  CHECK_THAT(m.height_at_wall, WithinAbs(0.1, 1e-12));
  CHECK(m.deposit_count == 5000);
  CHECK(m.ejected_count == 0);
  REQUIRE(m.profile.size() == 100);
  for (std::size_t i = 0; i < m.profile.size(); ++i) {
    CHECK_THAT(m.profile[i].x, WithinAbs((i + 0.5) * dx, 1e-12));
    CHECK_THAT(m.profile[i].height, WithinAbs(0.1, 1e-12));
  }
}

TEST_CASE("ejected particles and clusters do not move the front; a thin tip does") {
  const double dx = 0.002;
  auto positions = lattice_fill(geometry::column_polygon({0.2, 0.1, 0.5, 0.15}), dx);
  positions.push_back(Point(0.45, 0.03));  // a lone particle far ahead
  for (int k = 0; k < 12; ++k)             // a 3 x 4 clump beyond a one-cell gap
    positions.push_back(Point(0.2 + dx + 0.5 * dx + (k % 3) * dx, 0.05 + (k / 3) * dx));
  const CollapseMeasures m = measure_collapse(positions, 0.2, DepositFrame{dx});
  CHECK_THAT(m.runout, WithinAbs(0.0, 1e-12));
  CHECK(m.ejected_count == 13);
  // A monolayer tongue on the floor touching the body at dx spacing belongs to the deposit.
  for (int k = 0; k < 10; ++k) positions.push_back(Point(0.2 + (k + 0.5) * dx, 0.5 * dx));
  const CollapseMeasures tongue = measure_collapse(positions, 0.2, DepositFrame{dx});
  CHECK_THAT(tongue.runout, WithinAbs(10 * dx, 1e-12));
}

TEST_CASE("wedge deposit: profile within dx/2 of the closed-form surface, front near the tip") {
  // Flat top at 0.1 m to x = 0.1, then a face down to the floor at x = 0.3.
  const double dx = 0.0025;
  const geometry::Polygon wedge{{{0, 0}, {0.3, 0}, {0.1, 0.1}, {0, 0.1}}, 0};
  const auto positions = lattice_fill(wedge, dx);
  const CollapseMeasures m = measure_collapse(positions, 0.2, DepositFrame{dx});
  auto surface = [](double x) { return x <= 0.1 ? 0.1 : 0.1 * (0.3 - x) / 0.2; };
  for (const ProfilePoint& p : m.profile) CHECK(std::abs(p.height - surface(p.x)) <= 0.5 * dx);
  // The lowest row's centres (y = dx/2) end where the face is at x = 0.3 - dx.
  CHECK(std::abs(m.front - (0.3 - dx)) <= 0.5 * dx + 1e-12);
  CHECK_THAT(m.runout, WithinAbs(m.front - 0.2, 1e-15));
  CHECK_THAT(m.final_height, WithinAbs(0.1, 1e-12));
  const std::string csv = profile_csv(m.profile);
  CHECK(csv.rfind("x,height\n", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == static_cast<long>(m.profile.size()) + 1);
}

TEST_CASE("maximum displacement is the largest magnitude") {
  CHECK_THAT(max_displacement({Point(0.3, 0.4), Point(-0.6, 0.0), Point(0.0, 0.1)}),
             WithinAbs(0.6, 1e-15));
}

TEST_CASE("failure surface follows a circular band in the strain field") {
  // Strain exp(-(d / w)^2) with d the distance to the circle of centre (10, 14) and radius 10:
  // the band's centre line is the lower arc y = 14 - sqrt(100 - (x - 10)^2).
  const double dx = 0.1, w = 0.5;
  const auto positions =
      lattice_fill(geometry::Polygon{{{0, 0}, {20, 0}, {20, 10}, {0, 10}}, 0}, dx);
  std::vector<double> strain;
  for (const Point& p : positions) {
    const double d = (p - Point(10.0, 14.0)).norm() - 10.0;
    strain.push_back(std::exp(-(d / w) * (d / w)));
  }
  const auto band = failure_surface(positions, strain, 0.5, dx, 0.0);
  int checked = 0;
  for (const BandPoint& b : band) {
    if (std::abs(b.x - 10.0) > 6.0) continue;  // where the arc is flatter than 3:4
    const double arc = 14.0 - std::sqrt(100.0 - (b.x - 10.0) * (b.x - 10.0));
    CHECK(std::abs(b.y - arc) <= dx);
    CHECK(b.y_low <= arc);
    CHECK(b.y_high >= arc);
    ++checked;
  }
  CHECK(checked == 120);
  CHECK(failure_surface_csv(band).rfind("x,y,y_low,y_high,count\n", 0) == 0);
  CHECK_THROWS_AS(failure_surface(positions, {1.0}, 0.5, dx, 0.0), InputError);
}

TEST_CASE("a deposit spreading towards -x measures as its mirror image towards +x") {
  // The wedge of the test above, and its mirror image x -> 0.5 - x: the spreading measure from
  // the initial extent [0, 0.2] (mirrored [0.3, 0.5]) must find +x and -x and the same lengths.
  const double dx = 0.0025, mirror = 0.5;
  const auto forward =
      lattice_fill(geometry::Polygon{{{0, 0}, {0.3, 0}, {0.1, 0.1}, {0, 0.1}}, 0}, dx);
  std::vector<Point> backward;
  for (const Point& p : forward) backward.emplace_back(mirror - p.x(), p.y());
  const CollapseMeasures plus = measure_spreading(forward, 0.0, 0.2, DepositFrame{dx});
  const CollapseMeasures minus =
      measure_spreading(backward, mirror - 0.2, mirror, DepositFrame{dx});
  CHECK(plus.direction == 1);
  CHECK(minus.direction == -1);
  // The wedge's lowest row ends dx/2 short of the face's foot at 0.3 (test above).
  CHECK(std::abs(plus.front - (0.3 - dx)) <= 0.5 * dx + 1e-12);
  CHECK_THAT(minus.front, WithinAbs(plus.front, 1e-12));
  CHECK_THAT(minus.runout, WithinAbs(plus.front - 0.2, 1e-12));
  CHECK_THAT(minus.final_height, WithinAbs(0.1, 1e-12));
  CHECK_THAT(minus.height_at_wall, WithinAbs(0.1, 1e-12));
  REQUIRE(minus.profile.size() == plus.profile.size());
  for (std::size_t i = 0; i < plus.profile.size(); ++i) {
    const ProfilePoint& mirrored = minus.profile[minus.profile.size() - 1 - i];
    CHECK_THAT(mirrored.x, WithinAbs(mirror - plus.profile[i].x, 1e-12));
    CHECK_THAT(mirrored.height, WithinAbs(plus.profile[i].height, 1e-12));
  }
  // The extent at t = 0 of the undeformed column is its polygon, at cell edges.
  const auto column = lattice_fill(geometry::column_polygon({0.2, 0.1, 0.5, 0.15}), dx);
  const auto [low, high] = deposit_extent(column, DepositFrame{dx});
  CHECK_THAT(low, WithinAbs(0.0, 1e-12));
  CHECK_THAT(high, WithinAbs(0.2, 1e-12));
  const CollapseMeasures still = measure_spreading(column, low, high, DepositFrame{dx});
  CHECK(still.direction == 1);  // no advance either way: +x
  CHECK_THAT(still.runout, WithinAbs(0.0, 1e-12));
}

namespace {
// Columns k = 0, 1, ... of n[k] particles stacked from the floor on a lattice of spacing dx.
std::vector<Point> stacked_columns(const std::vector<int>& n, double dx) {
  std::vector<Point> positions;
  for (std::size_t k = 0; k < n.size(); ++k)
    for (int j = 0; j < n[k]; ++j) positions.emplace_back((k + 0.5) * dx, (j + 0.5) * dx);
  return positions;
}
}  // namespace

TEST_CASE("front at a thickness: a triangular surface is crossed where its line is that high") {
  // The surface h(x) = 0.1 (0.3 - x) / 0.3 sampled at column centres: linear interpolation
  // between samples of a line is the line, so the crossing of t is x = 0.3 - 3 t (0.24 m for
  // 20 mm, 0.18 m for 40 mm), and its mirror image x -> 0.6 - x read towards -x.
  const double dx = 0.01;
  std::vector<ProfilePoint> profile, mirrored;
  for (int k = 0; k < 30; ++k) {
    const double x = (k + 0.5) * dx;
    profile.push_back({x, 0.1 * (0.3 - x) / 0.3});
  }
  for (auto p = profile.rbegin(); p != profile.rend(); ++p)
    mirrored.push_back({0.6 - p->x, p->height});
  CHECK_THAT(surface_crossing(profile, 0.02, 1), WithinAbs(0.24, 1e-12));
  CHECK_THAT(surface_crossing(profile, 0.04, 1), WithinAbs(0.18, 1e-12));
  CHECK_THAT(surface_crossing(mirrored, 0.02, -1), WithinAbs(0.36, 1e-12));
  CHECK_THAT(surface_crossing(mirrored, 0.04, -1), WithinAbs(0.42, 1e-12));
  // Higher than the peak (0.1 (0.3 - 0.005) / 0.3 = 0.0983 m): nowhere that thick.
  CHECK(std::isnan(surface_crossing(profile, 0.099, 1)));
  CHECK(std::isnan(surface_crossing({}, 0.02, 1)));
}

TEST_CASE("front at a thickness: the furthest crossing, past a dip, and a blunt end") {
  // Heights 50, 30, 10, 10, 30, 10 mm at x = 5, 15, ..., 55 mm: 20 mm is crossed three times;
  // the furthest is between the hump at 45 mm (30 mm high) and 55 mm (10 mm), half way: 50 mm.
  const std::vector<ProfilePoint> dip = {{0.005, 0.05}, {0.015, 0.03}, {0.025, 0.01},
                                         {0.035, 0.01}, {0.045, 0.03}, {0.055, 0.01}};
  CHECK_THAT(surface_crossing(dip, 0.02, 1), WithinAbs(0.050, 1e-12));
  // Read towards -x the furthest point 20 mm high is the one at 5 mm, with nothing beyond it.
  CHECK_THAT(surface_crossing(dip, 0.02, -1), WithinAbs(0.005, 1e-12));
  // A last column at least t high has no column beyond to interpolate to: its centre, as the
  // run-out study's level_crossing gives (scripts/column-collapse-runout-study.sh).
  const std::vector<ProfilePoint> blunt = {{0.005, 0.05}, {0.015, 0.04}};
  CHECK_THAT(surface_crossing(blunt, 0.02, 1), WithinAbs(0.015, 1e-12));
}

TEST_CASE(
    "front at a thickness: a trapezoid's face, a thin tongue beyond it moves only the front") {
  // dx = 10 mm, columns of 6 particles to x = 0.1 m (top 60 mm), a face of 5, 4, 3, 2 particles
  // (tops 50, 40, 30, 20 mm at centres 105, 115, 125, 135 mm), then a tongue one particle thick
  // to x = 0.3 m. By hand: 25 mm lies between 30 mm at 125 mm and 20 mm at 135 mm, half way:
  // 130 mm; 45 mm between 50 at 105 and 40 at 115 mm: 110 mm. The initial width is 0.1 m.
  const double dx = 0.01, width = 0.1;
  std::vector<int> n(30, 1);
  for (int k = 0; k < 10; ++k) n[k] = 6;
  for (int k = 10; k < 14; ++k) n[k] = 15 - k;
  DepositFrame frame{dx};
  frame.thickness = 0.025;
  std::vector<Point> positions = stacked_columns(n, dx);
  const CollapseMeasures m = measure_collapse(positions, width, frame);
  CHECK_THAT(m.front, WithinAbs(0.3, 1e-12));
  CHECK_THAT(m.front_at_thickness, WithinAbs(0.130, 1e-12));
  CHECK_THAT(m.runout_at_thickness, WithinAbs(0.030, 1e-12));
  frame.thickness = 0.045;
  CHECK_THAT(measure_collapse(positions, width, frame).front_at_thickness, WithinAbs(0.110, 1e-12));
  // Ten more tongue particles: the last-particle front moves by 0.1 m, the body's does not.
  frame.thickness = 0.025;
  for (int k = 30; k < 40; ++k) positions.emplace_back((k + 0.5) * dx, 0.5 * dx);
  const CollapseMeasures longer = measure_collapse(positions, width, frame);
  CHECK_THAT(longer.front, WithinAbs(0.4, 1e-12));
  CHECK_THAT(longer.front_at_thickness, WithinAbs(0.130, 1e-12));
  // The mirror image x -> 0.5 - x spreading towards -x from its extent [0.4, 0.5]: the same
  // lengths, measured from the wall at 0.5.
  std::vector<Point> backward;
  for (const Point& p : positions) backward.emplace_back(0.5 - p.x(), p.y());
  const CollapseMeasures minus = measure_spreading(backward, 0.5 - width, 0.5, frame);
  CHECK(minus.direction == -1);
  CHECK_THAT(minus.front_at_thickness, WithinAbs(0.130, 1e-12));
  CHECK_THAT(minus.runout_at_thickness, WithinAbs(0.030, 1e-12));
}

TEST_CASE("front at a thickness: a deposit lower than the thickness, or none asked for, is NaN") {
  // Three particles high (cell tops 30 mm): nowhere 40 mm thick.
  const double dx = 0.01;
  const std::vector<Point> positions = stacked_columns(std::vector<int>(20, 3), dx);
  DepositFrame frame{dx};
  frame.thickness = 0.04;
  const CollapseMeasures low = measure_collapse(positions, 0.1, frame);
  CHECK_THAT(low.runout, WithinAbs(0.1, 1e-12));  // the last-particle front is defined
  CHECK(std::isnan(low.front_at_thickness));
  CHECK(std::isnan(low.runout_at_thickness));
  frame.thickness = 0.0;
  CHECK(std::isnan(measure_collapse(positions, 0.1, frame).front_at_thickness));
  frame.thickness = -0.01;
  CHECK_THROWS_AS(measure_collapse(positions, 0.1, frame), InputError);
}
