#include "sph/analysis/collapse_measures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <utility>

#include "core/errors.hpp"
#include "sph/geometry/soil_lattice.hpp"

namespace shearband::sph::analysis {

namespace {

int root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

void check_frame(const DepositFrame& frame) {
  if (!(frame.spacing > 0.0) || !(frame.link_factor > 0.0) || !(frame.thickness >= 0.0))
    throw InputError(
        "deposit measures: expected dx > 0, link factor > 0 and thickness >= 0, found dx = " +
        std::to_string(frame.spacing) + ", link factor = " + std::to_string(frame.link_factor) +
        ", thickness = " + std::to_string(frame.thickness));
}

}  // namespace

std::vector<int> main_deposit(const std::vector<Point>& positions, double link_length) {
  const int n = static_cast<int>(positions.size());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  // Cells of side link_length: linked pairs are in the same or adjacent cells. The particles
  // sorted by cell (column, then row) make each cell a run, and the three cells of a
  // neighbouring column next to a cell one stretch of runs. The clusters do not depend on the
  // order the links are made in.
  const geometry::Lattice cells{link_length, Point::Zero()};
  struct Binned {
    long column, row;
    int index;
  };
  std::vector<Binned> order(n);
  for (int i = 0; i < n; ++i)
    order[i] = {cells.column(positions[i].x()), cells.row(positions[i].y()), i};
  const auto before = [](const Binned& a, const Binned& b) {
    return a.column != b.column ? a.column < b.column : a.row < b.row;
  };
  std::sort(order.begin(), order.end(), before);
  const double link_squared = link_length * link_length;
  const auto link = [&](int i, int j) {
    if ((positions[i] - positions[j]).squaredNorm() < link_squared)
      parent[root(parent, i)] = root(parent, j);
  };
  for (int first = 0; first < n;) {
    const long column = order[first].column, row = order[first].row;
    int last = first;
    while (last < n && order[last].column == column && order[last].row == row) ++last;
    // Within the cell, then the cell above (the next run when it is there), then the column to
    // the right, rows - 1 to + 1: every pair of adjacent cells once.
    for (int a = first; a < last; ++a)
      for (int b = a + 1; b < last; ++b) link(order[a].index, order[b].index);
    for (int b = last; b < n && order[b].column == column && order[b].row == row + 1; ++b)
      for (int a = first; a < last; ++a) link(order[a].index, order[b].index);
    const Binned lowest{column + 1, row - 1, 0};
    for (auto b = std::lower_bound(order.begin() + last, order.end(), lowest, before);
         b != order.end() && b->column == column + 1 && b->row <= row + 1; ++b)
      for (int a = first; a < last; ++a) link(order[a].index, b->index);
    first = last;
  }
  std::vector<int> size(n, 0);
  for (int i = 0; i < n; ++i) ++size[root(parent, i)];
  int largest = -1;
  for (int i = 0; i < n; ++i)  // first index of the largest cluster wins ties
    if (largest < 0 || size[root(parent, i)] > size[root(parent, largest)]) largest = i;
  std::vector<int> members;
  if (largest < 0) return members;
  const int cluster = root(parent, largest);
  for (int i = 0; i < n; ++i)
    if (root(parent, i) == cluster) members.push_back(i);
  return members;
}

std::vector<ProfilePoint> surface_profile(const std::vector<Point>& positions,
                                          const std::vector<int>& members,
                                          const DepositFrame& frame) {
  check_frame(frame);
  const geometry::Lattice columns{frame.spacing, Point(frame.wall_x, frame.floor)};
  std::map<long, double> top;
  for (int i : members) {
    const double height = positions[i].y() + 0.5 * frame.spacing - frame.floor;
    auto [it, inserted] = top.try_emplace(columns.column(positions[i].x()), height);
    if (!inserted) it->second = std::max(it->second, height);
  }
  std::vector<ProfilePoint> profile;
  for (const auto& [column, height] : top)
    profile.push_back({columns.centre(column, 0).x(), height});
  return profile;
}

double surface_crossing(const std::vector<ProfilePoint>& profile, double thickness, int direction) {
  const long n = static_cast<long>(profile.size());
  const long step = direction > 0 ? 1 : -1;
  // Walked from the far end back towards the wall, the first point that high is the furthest.
  for (long k = direction > 0 ? n - 1 : 0; k >= 0 && k < n; k -= step) {
    if (!(profile[k].height >= thickness)) continue;
    const long beyond = k + step;
    if (beyond < 0 || beyond >= n) return profile[k].x;
    const ProfilePoint &a = profile[k], &b = profile[beyond];
    return a.x + (b.x - a.x) * (a.height - thickness) / (a.height - b.height);
  }
  return NAN;
}

namespace {

// The measures of `deposit` (indices into positions), spreading as frame.direction says.
CollapseMeasures measures_of(const std::vector<Point>& positions, const std::vector<int>& deposit,
                             double initial_width, const DepositFrame& frame) {
  CollapseMeasures measures;
  measures.direction = frame.direction;
  measures.deposit_count = deposit.size();
  measures.ejected_count = positions.size() - deposit.size();
  if (deposit.empty()) return measures;
  const double half = 0.5 * frame.spacing;
  if (frame.direction > 0) {
    double furthest = -INFINITY;
    for (int i : deposit) furthest = std::max(furthest, positions[i].x());
    measures.front = furthest + half - frame.wall_x;
  } else {
    double furthest = INFINITY;
    for (int i : deposit) furthest = std::min(furthest, positions[i].x());
    measures.front = frame.wall_x - (furthest - half);
  }
  measures.runout = measures.front - initial_width;
  measures.profile = surface_profile(positions, deposit, frame);
  for (const ProfilePoint& point : measures.profile)
    measures.final_height = std::max(measures.final_height, point.height);
  const ProfilePoint& nearest =
      frame.direction > 0 ? measures.profile.front() : measures.profile.back();
  if (std::abs(nearest.x - frame.wall_x) < frame.spacing) measures.height_at_wall = nearest.height;
  if (frame.thickness > 0.0) {
    const double x = surface_crossing(measures.profile, frame.thickness, frame.direction);
    measures.front_at_thickness = frame.direction > 0 ? x - frame.wall_x : frame.wall_x - x;
    measures.runout_at_thickness = measures.front_at_thickness - initial_width;
  }
  return measures;
}

}  // namespace

CollapseMeasures measure_collapse(const std::vector<Point>& positions, double initial_width,
                                  const DepositFrame& frame) {
  check_frame(frame);
  const std::vector<int> deposit = main_deposit(positions, frame.link_factor * frame.spacing);
  return measures_of(positions, deposit, initial_width, frame);
}

std::pair<double, double> deposit_extent(const std::vector<Point>& positions,
                                         const DepositFrame& frame) {
  check_frame(frame);
  double low = INFINITY, high = -INFINITY;
  for (int i : main_deposit(positions, frame.link_factor * frame.spacing)) {
    low = std::min(low, positions[i].x());
    high = std::max(high, positions[i].x());
  }
  const double half = 0.5 * frame.spacing;
  return {low - half, high + half};
}

CollapseMeasures measure_spreading(const std::vector<Point>& positions, double low, double high,
                                   DepositFrame frame) {
  check_frame(frame);
  const std::vector<int> deposit = main_deposit(positions, frame.link_factor * frame.spacing);
  frame.direction = 1;
  frame.wall_x = low;
  CollapseMeasures forward = measures_of(positions, deposit, high - low, frame);
  frame.direction = -1;
  frame.wall_x = high;
  CollapseMeasures backward = measures_of(positions, deposit, high - low, frame);
  return backward.front > forward.front ? backward : forward;
}

double max_displacement(const std::vector<Point>& displacements) {
  double largest = 0.0;
  for (const Point& u : displacements) largest = std::max(largest, u.norm());
  return largest;
}

std::string profile_csv(const std::vector<ProfilePoint>& profile) {
  std::string text = "x,height\n";
  char line[64];
  for (const ProfilePoint& point : profile) {
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", point.x, point.height);
    text += line;
  }
  return text;
}

}  // namespace shearband::sph::analysis
