// The seepage stage (seepage.hpp): hydraulic laws of a particle, the pair links with the wall
// images, the explicit step of the liquid content and its inverse.
#include "sph/terms/seepage.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "core/errors.hpp"
#include "sph/binary_io.hpp"
#include "sph/parallel.hpp"

namespace shearband::sph::terms {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}

const char* hydraulic_wall_name(HydraulicWall condition) {
  switch (condition) {
    case HydraulicWall::impermeable:
      return "impermeable";
    case HydraulicWall::prescribed:
      return "prescribed";
    case HydraulicWall::drained:
      return "drained";
  }
  return nullptr;
}

// ---- the hydraulic laws of one particle ----

HydraulicMaterial HydraulicMaterial::read(ConfigSection& material, bool flowing_air) {
  HydraulicMaterial hydraulic;
  hydraulic.retention = read_retention_curve(material);
  hydraulic.permeability = flowing_air
                               ? read_permeability(material, hydraulic.retention.law)
                               : read_liquid_permeability(material, hydraulic.retention.law);
  if (flowing_air) {
    hydraulic.air_density =
        material.number_or("air_density", hydraulic.air_density, Range::positive());
  }
  hydraulic.porosity = material.number("porosity", Range::open(0.0, 1.0));
  hydraulic.liquid_bulk_modulus =
      material.number_or("liquid_bulk_modulus", hydraulic.liquid_bulk_modulus, Range::positive());
  hydraulic.liquid_density =
      material.number_or("liquid_density", hydraulic.liquid_density, Range::positive());
  return hydraulic;
}

double HydraulicMaterial::storage_modulus() const {
  return 1.0 / (1.0 / liquid_bulk_modulus + skeleton_compressibility / porosity);
}

double HydraulicMaterial::skeleton_pore_factor(double pressure, double reference) const {
  return std::exp((pressure - reference) * skeleton_compressibility / porosity);
}

double HydraulicMaterial::pore_content(double pressure, double air_pressure,
                                       double reference) const {
  const double saturation = retention.saturation(air_pressure - pressure);
  if (reference == air_pressure) {  // one exponential, as before the reference was a parameter
    return saturation * std::exp((pressure - air_pressure) / storage_modulus());
  }
  return saturation * std::exp((pressure - air_pressure) / liquid_bulk_modulus) *
         skeleton_pore_factor(pressure, reference);
}

double HydraulicMaterial::pore_content_slope(double pressure, double air_pressure,
                                             double reference) const {
  // d/dp [S_r(p_a - p) e] = e (S_r / K - dS_r/ds): the storage n S_r / K_l - C n of Eq 6.51,
  // with the skeleton's S_r / K_dr when K = storage_modulus() includes it.
  const double suction = air_pressure - pressure;
  const double modulus = storage_modulus();
  const double scale = reference == air_pressure
                           ? std::exp((pressure - air_pressure) / modulus)
                           : std::exp((pressure - air_pressure) / liquid_bulk_modulus) *
                                 skeleton_pore_factor(pressure, reference);
  return scale *
         (retention.saturation(suction) / modulus - retention.saturation_derivative(suction));
}

double HydraulicMaterial::pressure_of(double content, double air_pressure, double guess,
                                      double reference) const {
  const double full = retention.saturation_max();
  if (content >= full) {
    if (reference == air_pressure) {
      return air_pressure + storage_modulus() * std::log(content / full);
    }
    return storage_modulus() * (std::log(content / full) + air_pressure / liquid_bulk_modulus +
                                reference * skeleton_compressibility / porosity);
  }
  // Below saturation the content rises strictly with p on p < p_a: bracket, then Newton with
  // bisection whenever a step leaves the bracket.
  double high = air_pressure, low = std::min(guess, air_pressure);
  for (int expand = 0; pore_content(low, air_pressure, reference) > content; ++expand) {
    if (expand > 200) return std::numeric_limits<double>::quiet_NaN();  // drier than Srmin
    high = low;
    low = air_pressure - 2.0 * (air_pressure - low) - 1.0;
  }
  double p = std::clamp(guess, low, high);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double residual = pore_content(p, air_pressure, reference) - content;
    if (residual == 0.0) return p;
    (residual > 0.0 ? high : low) = p;
    const double slope = pore_content_slope(p, air_pressure, reference);
    double next = slope > 0.0 ? p - residual / slope : 0.5 * (low + high);
    if (!(next > low && next < high)) next = 0.5 * (low + high);
    const double tolerance = 1e-13 * std::max(1.0, std::abs(p));
    if (std::abs(next - p) <= tolerance || high - low <= tolerance) return next;
    p = next;
  }
  return p;
}

double HydraulicMaterial::conductivity(double saturation, double porosity) const {
  const double void_ratio = porosity / (1.0 - porosity);
  const double effective =
      effective_saturation(saturation, retention.saturation_min(), retention.saturation_max());
  return permeability.liquid_at_state(saturation, effective, retention.van_genuchten.n, void_ratio);
}

double HydraulicMaterial::air_conductivity(double saturation, double porosity) const {
  const double void_ratio = porosity / (1.0 - porosity);
  const double effective =
      effective_saturation(saturation, retention.saturation_min(), retention.saturation_max());
  return permeability.air_at_state(saturation, effective, retention.van_genuchten.n, void_ratio);
}

SeepageParameters SeepageParameters::read(ConfigSection& hydraulics, ConfigSection& sph,
                                          const GravityParameters& gravity) {
  if (!(gravity.acceleration > 0.0)) {
    sph.fail("gravity_acceleration",
             "seepage needs gamma_w = rho_l g: expected a value above 0, found 0");
  }
  SeepageParameters parameters;
  parameters.air_pressure =
      hydraulics.number_or("air_pressure", parameters.air_pressure, Range::any());
  parameters.stability_factor = hydraulics.number_or(
      "stability_factor", parameters.stability_factor, Range{0.0, 1.0, false, true});
  parameters.air =
      hydraulics.choice_or("air", "atmospheric", {"atmospheric", "flowing"}) == "flowing"
          ? AirPhase::flowing
          : AirPhase::atmospheric;
  if (!parameters.flowing_air()) {
    for (const char* key : {"atmospheric_pressure", "air_tolerance"}) {
      if (hydraulics.has(key)) {
        hydraulics.fail(key,
                        "only a flowing air phase has it: expected it with air = "
                        "\"flowing\", found air = \"atmospheric\"");
      }
    }
  }
  parameters.atmospheric_pressure = hydraulics.number_or(
      "atmospheric_pressure", parameters.atmospheric_pressure, Range::positive());
  parameters.air_tolerance =
      hydraulics.number_or("air_tolerance", parameters.air_tolerance, Range::open(0.0, 1.0));
  if (parameters.flowing_air() &&
      !(parameters.air_pressure + parameters.atmospheric_pressure > 0.0)) {
    std::ostringstream message;
    message << std::setprecision(10) << "the ideal gas needs an absolute air pressure above 0: "
            << "expected a gauge pressure above -" << parameters.atmospheric_pressure
            << " Pa (atmospheric_pressure), found " << parameters.air_pressure;
    hydraulics.fail("air_pressure", message.str());
  }
  parameters.elevation_head = gravity.enabled;
  parameters.gravity = gravity.acceleration;
  return parameters;
}

std::string SeepageParameters::air_fingerprint(const HydraulicMaterial& material) const {
  if (!flowing_air()) return "";
  const Permeability& k = material.permeability;
  std::ostringstream text;
  text << std::setprecision(17) << " air=flowing p_atm=" << atmospheric_pressure
       << " air_tol=" << air_tolerance << " rho_a=" << material.air_density << " kappa_a=" << k.air
       << " b=" << k.air_exponent << " A_a=" << k.exponential.air_coefficient
       << " b_a=" << k.exponential.air_rate;
  return text.str();
}

// ---- the stage ----

template <int D>
Seepage<D>::Seepage(HydraulicMaterial material, SeepageParameters parameters,
                    std::vector<double> initial_pressure, std::vector<WallHydraulics> walls)
    : material_(std::move(material)),
      parameters_(parameters),
      walls_(std::move(walls)),
      pressure_(std::move(initial_pressure)) {
  held_.assign(pressure_.size(), std::numeric_limits<double>::quiet_NaN());
  air_pressure_.assign(pressure_.size(), parameters_.air_pressure);
  vented_.assign(pressure_.size(), 0);
}

template <int D>
void Seepage<D>::prescribe(std::size_t i, double pressure) {
  held_.at(i) = pressure;
  if (ready_) {
    pressure_[i] = pressure;
    update_state(i);
  }
}

template <int D>
double Seepage<D>::potential(double pressure, double elevation) const {
  return parameters_.elevation_head ? pressure + unit_weight() * elevation : pressure;
}

template <int D>
void Seepage<D>::update_state(std::size_t i) {
  const bool flowing = parameters_.flowing_air();
  if (flowing && air_held(i)) air_pressure_[i] = parameters_.air_pressure;
  const double air = air_pressure_[i];
  if (!std::isnan(held_[i])) pressure_[i] = held_[i];
  saturation_[i] = material_.retention.saturation(air - pressure_[i]);
  conductivity_[i] = material_.conductivity(saturation_[i], porosity_[i]);
  content_[i] = volume_[i] * porosity_[i] * material_.pore_content(pressure_[i], air, reference(i));
  if (flowing) set_air_state(i);
}

namespace {
// Soil particles by position, to find the mirror image of a wall particle.
template <int D>
class PositionIndex {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  PositionIndex(const std::vector<Vec>& position, std::size_t soil, double length)
      : position_(position), cell_(0.25 * length), tolerance_(1e-6 * length) {
    for (std::size_t i = 0; i < soil; ++i) cells_.emplace(key(cell_of(position[i])), int(i));
  }
  // The soil particle at `where` (within the tolerance), or -1.
  int find(const Vec& where) const {
    const Eigen::Matrix<long, D, 1> centre = cell_of(where);
    int found = -1;
    const int neighbours = D == 2 ? 9 : 27;
    for (int n = 0; n < neighbours && found < 0; ++n) {
      Eigen::Matrix<long, D, 1> cell = centre;
      int code = n;
      for (int k = 0; k < D; ++k, code /= 3) cell[k] += code % 3 - 1;
      const auto range = cells_.equal_range(key(cell));
      for (auto it = range.first; it != range.second; ++it) {
        if ((position_[it->second] - where).norm() <= tolerance_) found = it->second;
      }
    }
    return found;
  }

 private:
  Eigen::Matrix<long, D, 1> cell_of(const Vec& r) const {
    Eigen::Matrix<long, D, 1> cell;
    for (int k = 0; k < D; ++k) cell[k] = static_cast<long>(std::floor(r[k] / cell_));
    return cell;
  }
  static long long key(const Eigen::Matrix<long, D, 1>& cell) {
    long long value = 0;
    for (int k = 0; k < D; ++k) value = value * 2000003LL + cell[k];
    return value;
  }
  const std::vector<Vec>& position_;
  double cell_, tolerance_;
  std::unordered_multimap<long long, int> cells_;
};
}  // namespace

template <int D>
void Seepage<D>::setup(const Particles<D>& particles, const std::vector<Wall<D>>& walls,
                       const NeighbourSearch<D>& search, const Kernel& kernel) {
  const std::size_t soil = particles.soil_count;
  if (pressure_.size() != soil) {
    throw InputError("seepage: expected an initial pressure for each of the " +
                     std::to_string(soil) + " soil particles, found " +
                     std::to_string(pressure_.size()));
  }
  if (walls_.size() != walls.size()) {
    throw InputError("seepage: expected a hydraulic condition for each of the " +
                     std::to_string(walls.size()) + " walls, found " +
                     std::to_string(walls_.size()));
  }
  volume_.resize(soil);
  elevation_.resize(soil);
  porosity_.assign(soil, material_.porosity);
  saturation_.resize(soil);
  conductivity_.resize(soil);
  content_.resize(soil);
  if (parameters_.flowing_air()) {
    air_content_.resize(soil);
    air_conductivity_.resize(soil);
  }
  rate_.assign(soil, 0.0);
  inflow_rate_.assign(soil, 0.0);
  for (std::size_t i = 0; i < soil; ++i) {
    volume_[i] = particles.mass[i] / particles.density[i];
    elevation_[i] = particles.position[i][1];
    update_state(i);
  }
  link(particles, walls, search, kernel);
}

template <int D>
void Seepage<D>::relink(const Particles<D>& particles, const std::vector<Wall<D>>& walls,
                        const NeighbourSearch<D>& search, const Kernel& kernel) {
  const std::size_t soil = particles.soil_count;
  if (pressure_.size() != soil || content_.size() != soil || volume_.size() != soil) {
    throw InputError("seepage: relink needs the liquid state of each of the " +
                     std::to_string(soil) + " soil particles (set up or restored)");
  }
  elevation_.resize(soil);
  for (std::size_t i = 0; i < soil; ++i) elevation_[i] = particles.position[i][1];
  rate_.assign(soil, 0.0);
  inflow_rate_.assign(soil, 0.0);
  link(particles, walls, search, kernel);
}

template <int D>
void Seepage<D>::hold_only(const std::vector<std::size_t>& held, double pressure) {
  std::vector<double> next(held_.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i : held) next.at(i) = pressure;
  held_ = std::move(next);
  const bool flowing = parameters_.flowing_air();
  for (std::size_t i : held) {
    const double before = content_[i];  // unchanged for a particle held before at this pressure
    const double air_before = flowing ? air_content_[i] : 0.0;
    update_state(i);
    inflow_ += content_[i] - before;
    if (flowing) air_inflow_ += air_content_[i] - air_before;
  }
}

template <int D>
void Seepage<D>::restore_held(std::vector<double> held) {
  if (held.size() != held_.size()) {
    throw InputError("seepage: expected a held pressure for each of the " +
                     std::to_string(held_.size()) + " soil particles, found " +
                     std::to_string(held.size()));
  }
  held_ = std::move(held);
}

template <int D>
void Seepage<D>::link(const Particles<D>& particles, const std::vector<Wall<D>>& walls,
                      const NeighbourSearch<D>& search, const Kernel& kernel) {
  const std::size_t soil = particles.soil_count;
  // The image of every wall particle: its reflection in its wall's plane, or at a corner in a
  // second wall's plane too; the parity counts the permeable walls it was reflected in.
  const PositionIndex<D> index(particles.position, soil, kernel.h);
  std::vector<int> image(particles.size(), -1), image_parity(particles.size(), 0);
  std::vector<double> image_pressure(particles.size(), 0.0);
  for (std::size_t b = soil; b < particles.size(); ++b) {
    const int own = particles.wall[b];
    const Wall<D>& wall = walls[own];
    if (wall.interpolated || walls_[own].condition == HydraulicWall::drained) continue;
    Vec where = particles.position[b];
    where[wall.axis] = 2.0 * wall.plane - where[wall.axis];
    int parity = walls_[own].condition == HydraulicWall::prescribed;
    double pressure = walls_[own].pressure;
    int found = index.find(where);
    for (std::size_t w = 0; found < 0 && w < walls.size(); ++w) {
      const Wall<D>& other = walls[w];
      if (int(w) == own || other.interpolated || other.axis == wall.axis ||
          walls_[w].condition == HydraulicWall::drained) {
        continue;
      }
      if (other.side * (where[other.axis] - other.plane) >= 0.0) continue;  // not behind it
      Vec twice = where;
      twice[other.axis] = 2.0 * other.plane - twice[other.axis];
      found = index.find(twice);
      if (found >= 0 && walls_[w].condition == HydraulicWall::prescribed) {
        parity ^= 1;
        pressure = walls_[w].pressure;
      }
    }
    image[b] = found;
    image_parity[b] = parity;
    image_pressure[b] = pressure;
  }

  link_start_.assign(soil + 1, 0);
  links_.clear();
  const auto& soil_pairs = search.soil_pairs();
  const auto& wall_pairs = search.wall_pairs();
  const long offset = static_cast<long>(soil_pairs.size());
  const double support = kernel.support();
  surface_index_.assign(soil, 0.0);
  outward_.assign(soil, Vec::Zero());
  for (std::size_t i = 0; i < soil; ++i) {
    link_start_[i] = static_cast<int>(links_.size());
    for (const int* entry = search.pairs_begin(i); entry != search.pairs_end(i); ++entry) {
      const int e = *entry;
      int other;
      if (e >= offset) {
        other = wall_pairs[e - offset][1];
      } else {
        const int p = e >= 0 ? e : ~e;
        other = e >= 0 ? soil_pairs[p][1] : soil_pairs[p][0];
      }
      const Vec separation = particles.position[i] - particles.position[other];
      const double distance = separation.norm();
      if (distance >= support || distance == 0.0) continue;
      Link link{};
      link.factor = -kernel.derivative(distance) / distance;  // F_ij
      const double partner_volume = particles.mass[other] / particles.density[other];
      surface_index_[i] += partner_volume * kernel.value(distance);
      outward_[i] += partner_volume * link.factor * separation;
      link.elevation = particles.position[other][1];
      if (std::size_t(other) < soil) {
        link.kind = Partner::soil;
        link.other = other;
      } else if (image[other] >= 0) {
        link.kind = image_parity[other] ? Partner::odd_image : Partner::image;
        link.other = image[other];
        link.pressure = image_pressure[other];
      } else if (walls_[particles.wall[other]].condition != HydraulicWall::impermeable) {
        link.kind = walls_[particles.wall[other]].condition == HydraulicWall::drained
                        ? Partner::drain
                        : Partner::held;
        link.other = -1;
        link.pressure = walls_[particles.wall[other]].pressure;
        link.volume_partner = partner_volume;
        const double saturation =
            material_.retention.saturation(parameters_.air_pressure - link.pressure);
        link.conductivity = material_.conductivity(saturation, material_.porosity);
      } else {
        continue;  // impermeable: no flux through the wall
      }
      links_.push_back(link);
    }
  }
  link_start_[soil] = static_cast<int>(links_.size());
  if (parameters_.flowing_air()) link_air();
  ready_ = true;
}

template <int D>
double Seepage<D>::rates() {
  const long soil = static_cast<long>(pressure_.size());
  const double gamma = unit_weight();
  std::vector<double>& limit = limit_;
  limit.assign(soil, kInfinity);
  SHEARBAND_PARALLEL_FOR
  for (long i = 0; i < soil; ++i) {
    const double phi = potential(pressure_[i], elevation_[i]);
    const double kappa = conductivity_[i];
    double sum = 0.0, inflow = 0.0, coefficient = 0.0;
    for (int l = link_start_[i]; l < link_start_[i + 1]; ++l) {
      const Link& link = links_[l];
      double phi_other, kappa_other, volume_other, weight = 1.0;
      bool boundary = false;
      switch (link.kind) {
        case Partner::soil:
          phi_other = potential(pressure_[link.other], elevation_[link.other]);
          kappa_other = conductivity_[link.other];
          volume_other = volume_[link.other];
          break;
        case Partner::image:  // the head mirrored: zero flux through the plane
          phi_other = potential(pressure_[link.other], elevation_[link.other]);
          kappa_other = conductivity_[link.other];
          volume_other = volume_[link.other];
          if (link.other == i) weight = 0.0;
          break;
        case Partner::odd_image:  // p_w held on the plane
          phi_other = potential(2.0 * link.pressure - pressure_[link.other], link.elevation);
          kappa_other = conductivity_[link.other];
          volume_other = volume_[link.other];
          if (link.other == i) weight = 2.0;
          boundary = true;
          break;
        default:  // held, drain
          phi_other = potential(link.pressure, link.elevation);
          kappa_other = link.conductivity;
          volume_other = link.volume_partner;
          boundary = true;
      }
      // A drain takes water from a soil particle at least as wet as it, and gives none back.
      if (link.kind == Partner::drain && (pressure_[i] < link.pressure || phi_other >= phi)) {
        continue;
      }
      const double total = kappa + kappa_other;
      const double mean = total > 0.0 ? 4.0 * kappa * kappa_other / total : 0.0;  // Eq 6.65
      const double conductance = volume_other * mean * link.factor / gamma;
      const double flux = conductance * (phi_other - phi);
      sum += flux;
      if (boundary) inflow += flux;
      coefficient += weight * conductance;
    }
    rate_[i] = volume_[i] * sum;
    inflow_rate_[i] = volume_[i] * inflow;
    if (std::isnan(held_[i]) && coefficient > 0.0) {
      limit[i] = porosity_[i] *
                 material_.pore_content_slope(pressure_[i], air_pressure_[i], reference(i)) /
                 coefficient;
    }
  }
  double smallest = kInfinity;
  limiting_ = -1;
  for (long i = 0; i < soil; ++i) {
    if (limit[i] < smallest) {
      smallest = limit[i];
      limiting_ = i;
    }
  }
  return smallest;
}

template <int D>
double Seepage<D>::stable_time_step() {
  return parameters_.stability_factor * rates();
}

template <int D>
void Seepage<D>::advance(double dt) {
  const std::vector<double> pressure = pressure_, saturation = saturation_,
                            conductivity = conductivity_, content = content_;
  const double inflow = inflow_;
  const long substeps = substeps_;
  const bool flowing = parameters_.flowing_air();
  std::vector<double> air_pressure, air_content, air_conductivity;
  if (flowing) {
    air_pressure = air_pressure_;
    air_content = air_content_;
    air_conductivity = air_conductivity_;
  }
  const double air_inflow = air_inflow_;
  const long air_iterations = air_iterations_;
  auto fail = [&](const std::string& what) {
    pressure_ = pressure;
    saturation_ = saturation;
    conductivity_ = conductivity;
    content_ = content;
    inflow_ = inflow;
    substeps_ = substeps;
    if (flowing) {
      air_pressure_ = air_pressure;
      air_content_ = air_content;
      air_conductivity_ = air_conductivity;
      air_inflow_ = air_inflow;
      air_iterations_ = air_iterations;
    }
    throw NumericalError(what);
  };
  const long soil = static_cast<long>(pressure_.size());
  double remaining = dt;
  long count = 0;
  while (remaining > 0.0) {
    const double limit = parameters_.stability_factor * rates();
    double h = std::min(remaining, limit);
    if (remaining - h <= 1e-9 * dt) h = remaining;
    if (++count > kMaximumSubsteps || !(h > 0.0)) {
      std::ostringstream message;
      message << std::setprecision(6) << "seepage: the explicit step fell to " << limit
              << " s (a step of " << dt << " s would take more than " << kMaximumSubsteps
              << " of them), limited by soil particle " << limiting_;
      if (limiting_ >= 0) {
        message << " at p_l = " << pressure_[limiting_] << " Pa, S_r = " << saturation_[limiting_]
                << ", kappa_l = " << conductivity_[limiting_] << " m/s";
      }
      fail(message.str());
    }
    double gained = 0.0;
    for (long i = 0; i < soil; ++i) {
      gained += std::isnan(held_[i]) ? inflow_rate_[i] : -(rate_[i] - inflow_rate_[i]);
    }
    SHEARBAND_PARALLEL_FOR
    for (long i = 0; i < soil; ++i) {
      if (!std::isnan(held_[i])) continue;
      const double air = air_pressure_[i];
      content_[i] += h * rate_[i];
      pressure_[i] = material_.pressure_of(content_[i] / (volume_[i] * porosity_[i]), air,
                                           pressure_[i], reference(i));
      saturation_[i] = material_.retention.saturation(air - pressure_[i]);
      conductivity_[i] = material_.conductivity(saturation_[i], porosity_[i]);
    }
    long bad = -1;
    for (long i = 0; i < soil && bad < 0; ++i) {
      if (!std::isfinite(pressure_[i])) bad = i;
    }
    if (bad >= 0) {
      std::ostringstream message;
      message << std::setprecision(10) << "seepage: no liquid pressure for soil particle " << bad
              << " at content " << content_[bad] / (volume_[bad] * porosity_[bad])
              << " per pore volume (NaN, or drier than the retention curve's driest state)";
      if (flowing) {  // the step's limit does not see the stiffness of air that cannot leave
        message << "; with flowing air the explicit liquid step can overshoot against trapped "
                   "air: a smaller [hydraulics] stability_factor shortens it (docs/sph.md, "
                   "Flowing air)";
      }
      fail(message.str());
    }
    if (flowing) {
      try {
        air_step(h);
      } catch (const NumericalError& error) {
        fail(error.what());
      }
    }
    inflow_ += h * gained;
    remaining -= h;
    ++substeps_;
  }
}

template <int D>
void Seepage<D>::change_volume(std::size_t i, double volume) {
  const double solid = volume_[i] * (1.0 - porosity_[i]);  // Eq 6.29: the grains keep their volume
  volume_[i] = volume;
  porosity_[i] = 1.0 - solid / volume;
  const bool flowing = parameters_.flowing_air();
  if (std::isnan(held_[i])) {
    const double air = air_pressure_[i];
    pressure_[i] = material_.pressure_of(content_[i] / (volume_[i] * porosity_[i]), air,
                                         pressure_[i], reference(i));
    saturation_[i] = material_.retention.saturation(air - pressure_[i]);
    conductivity_[i] = material_.conductivity(saturation_[i], porosity_[i]);
    if (flowing) {  // the air keeps its mass too: Boyle in the new pore air volume
      air_conductivity_[i] = material_.air_conductivity(saturation_[i], porosity_[i]);
      if (vented_[i]) {
        const double before = air_content_[i];
        set_air_state(i);
        air_inflow_ += air_content_[i] - before;
      } else {
        shift_air_pressure(i, air_content_[i] / air_volume(i));
      }
    }
  } else {
    const double before = content_[i];
    const double air_before = flowing ? air_content_[i] : 0.0;
    update_state(i);
    inflow_ += content_[i] - before;
    if (flowing) air_inflow_ += air_content_[i] - air_before;
  }
}

template <int D>
void Seepage<D>::follow_skeleton() {
  if (!reference_.empty()) return;  // a restored stage that follows already
  reference_ = pressure_;
  // The contents at the pressures, the skeleton at its reference: a new start, not water that
  // came in.
  for (std::size_t i = 0; i < reference_.size(); ++i) update_state(i);
}

template <int D>
double Seepage<D>::pore_volume(std::size_t i) const {
  return volume_[i] * porosity_[i] * material_.skeleton_pore_factor(pressure_[i], reference(i));
}

template <int D>
void Seepage<D>::set_pore_volume(std::size_t i, double pore_volume) {
  if (reference_.empty()) {
    throw InputError("seepage: set_pore_volume needs a stage that follows its skeleton");
  }
  if (!(pore_volume > 0.0)) {
    throw NumericalError("seepage: soil particle " + std::to_string(i) +
                         ": the skeleton's volume change closes its pores (pore volume " +
                         std::to_string(pore_volume) + " m3)");
  }
  // The skeleton is at this pressure now: the storage's skeleton term starts again from it, so
  // the pore volume is V n itself and n the porosity of Eq 6.29.
  reference_[i] = pressure_[i];
  change_volume(i, volume_[i] * (1.0 - porosity_[i]) + pore_volume);
  if (!std::isfinite(pressure_[i])) {
    throw NumericalError("seepage: soil particle " + std::to_string(i) +
                         ": its pores grew beyond what its water can fill at the retention "
                         "curve's driest state");
  }
}

template <int D>
double Seepage<D>::water_volume() const {
  double total = 0.0;
  for (double value : content_) total += value;
  return total;
}

template <int D>
template <class Self, class Archive>
void Seepage<D>::fields(Self& self, Archive& archive) {
  const unsigned long long soil = self.pressure_.size();  // a reader's scene has this many
  archive(self.pressure_, soil);
  archive(self.saturation_, soil);
  archive(self.porosity_, soil);
  archive(self.conductivity_, soil);
  archive(self.content_, soil);
  archive(self.volume_, soil);
  archive(self.inflow_);
  archive(self.substeps_);
  if (self.parameters_.flowing_air()) {  // a reader's stage has the same [hydraulics] air
    archive(self.air_pressure_, soil);
    archive(self.air_content_, soil);
    archive(self.air_conductivity_, soil);
    archive(self.vented_, soil);
    archive(self.air_inflow_);
    archive(self.air_iterations_);
  }
}

template <int D>
void Seepage<D>::save(std::ostream& out) const {
  binary::save_fields(out, *this);
  binary::put_vector(out, reference_);  // empty unless the stage follows its skeleton
}

template <int D>
void Seepage<D>::restore(std::istream& in, bool with_reference) {
  binary::restore_fields(in, *this);
  reference_.clear();
  if (with_reference) binary::get_vector(in, reference_);
  if (!reference_.empty() && reference_.size() != pressure_.size()) {
    throw InputError("checkpoint: the seepage stage's skeleton reference has " +
                     std::to_string(reference_.size()) + " entries, expected " +
                     std::to_string(pressure_.size()));
  }
}

template class Seepage<2>;
template class Seepage<3>;

}  // namespace shearband::sph::terms
