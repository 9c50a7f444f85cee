// The flowing air phase of the seepage stage ([hydraulics] air = "flowing"; seepage.hpp): the air
// balance of Eqs 6.42 and 6.50 in mass form, one implicit step per explicit liquid step.
//
// What is solved. Each soil particle carries its air content a_i = V_i n_i (1 - S_r) P_i, P the
// absolute pressure p_a + [hydraulics] atmospheric_pressure: by the isothermal ideal gas of Eq
// 6.41 the air mass is a_i rho_a / p_atm, so a conserved content is a conserved mass. Darcy's
// air flux of Eq 6.36 carries the mass rho_a(P) w_a; with the Eq 6.65 pair Laplacian and
// k_ij = 4 kappa_a,i kappa_a,j / (kappa_a,i + kappa_a,j),
//   da_i/dt = sum_j g_ij (P_j - P_i),   g_ij = V_i V_j k_ij F_ij (P_i + P_j) / (2 rho_a g),
// symmetric in i and j, so the pair fluxes are antisymmetric and a closed domain keeps its air.
// rho_a is the density at the atmospheric pressure (HydraulicMaterial::air_density): kappa_a /
// (rho_a g) is the mobility k / mu_a, the density's rise with P enters through the mean pressure
// of the pair. Gravity on the air is left out: rho_a g = 12 Pa/m against air pressure
// differences of kPa, and the skeleton's acceleration rho_a u_s'' is dropped as for the liquid.
//
// Why implicit. The air's explicit limit is the liquid's times the ratio of their diffusivities,
// (kappa_l / (gamma_w n C)) / (kappa_a P / (rho_a g n (1 - S_r))): 1e-5 to 1e-7 with Table 6.3's
// and Eq 6.85's values, so an explicit air step would cost 1e5 liquid steps per liquid step. The
// air is taken by backward Euler with S_r and the mean pressures of g_ij frozen over the step:
//   c_i P_i' - dt sum_j g_ij (P_j' - P_i') = a_i,   c_i = V_i n_i (1 - S_r),
// a symmetric, diagonally dominant system (SPD: c_i > 0), solved by conjugate gradients with a
// Jacobi preconditioner over the pair links, started from the pressures before the squeeze
// (below). The new contents are c_i P_i' with the solver's residual, summed over the domain,
// shared in proportion to c_i (settle_air): their sum is the old one plus the boundary fluxes of
// the solution exactly, so the air mass is conserved to round-off whatever the tolerance, which
// bounds the pressures' error only.
//
// The staggering. Each liquid step (seepage.cpp, explicit, p_a held) is followed by the air:
// first the liquid's change of S_r squeezes or frees the air at constant air content (the
// -n dS_r/dt of Eq 6.42: Boyle in the new pore air volume), then the implicit air step with that
// S_r. A change of p_a moves p_l with it at constant suction, so the liquid content, a function
// of the suction alone, is untouched, and the next liquid step sees the new p_a. The splitting
// error is first order in the step: the liquid moves against the air pressure of the step
// before. Where the air cannot leave, the liquid's inflow over one step raises p_a by about
// P dS_r / (1 - S_r) spread over the trapped air volume, so the explicit liquid limit also bounds
// this lag as long as the trapped air is many particles' worth (docs/sph.md, Flowing air).
//
// Boundaries. A soil particle held by prescribe (rain) or vent holds p_a at [hydraulics]
// air_pressure (the atmosphere); so do the wall particles of prescribed and drained walls (a
// drainage layer is open to the air), by the odd image on the wall plane where the liquid has
// one and at the wall particle otherwise; impermeable walls and open surfaces without vents are
// closed to the air. A mirror image enters both its particle's and its image's rows with half
// its factor, which keeps the system symmetric where the images are not reciprocal.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/errors.hpp"
#include "sph/parallel.hpp"
#include "sph/terms/seepage.hpp"

namespace shearband::sph::terms {

namespace {
// The smallest share of the pores left to the air: a particle the liquid step filled keeps a
// finite pressure, and its air leaves at the next air step or holds the liquid back.
constexpr double kAirShareFloor = 1e-9;

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;  // in a fixed order: the same bits with any thread count
  for (std::size_t i = 0; i < a.size(); ++i) sum += a[i] * b[i];
  return sum;
}

double harmonic(double a, double b) {
  const double total = a + b;
  return total > 0.0 ? 4.0 * a * b / total : 0.0;  // Eq 6.65
}
}  // namespace

template <int D>
void Seepage<D>::set_initial_air_pressure(std::vector<double> pressure) {
  if (!parameters_.flowing_air()) {
    throw InputError("seepage: an initial air pressure needs [hydraulics] air = \"flowing\"");
  }
  if (pressure.size() != pressure_.size()) {
    throw InputError("seepage: expected an initial air pressure for each of the " +
                     std::to_string(pressure_.size()) + " soil particles, found " +
                     std::to_string(pressure.size()));
  }
  air_pressure_ = std::move(pressure);
  if (ready_) {
    for (std::size_t i = 0; i < pressure_.size(); ++i) update_state(i);
  }
}

template <int D>
void Seepage<D>::vent(std::size_t i) {
  if (!parameters_.flowing_air()) {
    throw InputError("seepage: a vent needs [hydraulics] air = \"flowing\"");
  }
  vented_.at(i) = 1;
  if (ready_) update_state(i);
}

template <int D>
double Seepage<D>::air_content() const {
  double total = 0.0;
  for (double value : air_content_) total += value;
  return total;
}

template <int D>
double Seepage<D>::air_volume(std::size_t i) const {
  return volume_[i] * porosity_[i] * std::max(1.0 - saturation_[i], kAirShareFloor);
}

template <int D>
void Seepage<D>::set_air_state(std::size_t i) {
  air_content_[i] = air_volume(i) * (air_pressure_[i] + parameters_.atmospheric_pressure);
  air_conductivity_[i] = material_.air_conductivity(saturation_[i], porosity_[i]);
}

template <int D>
void Seepage<D>::shift_air_pressure(std::size_t i, double absolute) {
  const double gauge = absolute - parameters_.atmospheric_pressure;
  pressure_[i] += gauge - air_pressure_[i];  // at constant suction: the liquid content stays
  air_pressure_[i] = gauge;
}

template <int D>
void Seepage<D>::link_air() {
  const std::size_t soil = pressure_.size();
  // Each entry once per owner, images in both rows, then in rows (a stable counting sort).
  std::vector<std::pair<int, AirLink>> entries;
  entries.reserve(links_.size() + 8);
  for (std::size_t i = 0; i < soil; ++i) {
    for (int l = link_start_[i]; l < link_start_[i + 1]; ++l) {
      const Link& link = links_[l];
      const int owner = static_cast<int>(i);
      switch (link.kind) {
        case Partner::soil:
          entries.push_back({owner, {link.other, AirPartner::soil, link.factor, 0.0, 0.0}});
          break;
        case Partner::image:  // the mirror of a closed wall; a particle's own image: no flux
          if (link.other == owner) break;
          entries.push_back({owner, {link.other, AirPartner::soil, 0.5 * link.factor, 0.0, 0.0}});
          entries.push_back({link.other, {owner, AirPartner::soil, 0.5 * link.factor, 0.0, 0.0}});
          break;
        case Partner::odd_image:
          entries.push_back(
              {owner, {link.other, AirPartner::odd_image, 0.5 * link.factor, 0.0, 0.0}});
          entries.push_back(
              {link.other, {owner, AirPartner::odd_image, 0.5 * link.factor, 0.0, 0.0}});
          break;
        case Partner::held:
        case Partner::drain: {
          const double saturation =
              material_.retention.saturation(parameters_.air_pressure - link.pressure);
          const double kappa = material_.air_conductivity(saturation, material_.porosity);
          entries.push_back(
              {owner, {-1, AirPartner::boundary, link.factor, link.volume_partner, kappa}});
          break;
        }
      }
    }
  }
  air_start_.assign(soil + 1, 0);
  for (const auto& entry : entries) ++air_start_[entry.first + 1];
  for (std::size_t i = 0; i < soil; ++i) air_start_[i + 1] += air_start_[i];
  air_links_.resize(entries.size());
  std::vector<int> next(air_start_.begin(), air_start_.end() - 1);
  for (const auto& entry : entries) air_links_[next[entry.first]++] = entry.second;
  air_coefficient_.assign(air_links_.size(), 0.0);
  for (auto* array : {&air_storage_, &air_diagonal_, &air_absolute_, &air_residual_, &air_search_,
                      &air_preconditioned_, &air_image_, &air_flux_, &air_boundary_}) {
    array->assign(soil, 0.0);
  }
}

template <int D>
void Seepage<D>::compress_air() {
  const long soil = static_cast<long>(pressure_.size());
  const double atmosphere = parameters_.air_pressure + parameters_.atmospheric_pressure;
  for (long i = 0; i < soil; ++i) {
    air_conductivity_[i] = material_.air_conductivity(saturation_[i], porosity_[i]);
    if (air_held(i)) {
      const double before = air_content_[i];
      air_content_[i] = air_volume(i) * atmosphere;
      air_inflow_ += air_content_[i] - before;
    } else {
      shift_air_pressure(i, air_content_[i] / air_volume(i));
    }
  }
}

template <int D>
void Seepage<D>::air_coefficients(double dt) {
  const long soil = static_cast<long>(pressure_.size());
  const double atmosphere = parameters_.air_pressure + parameters_.atmospheric_pressure;
  const double weight = dt / (material_.air_density * parameters_.gravity);
  SHEARBAND_PARALLEL_FOR
  for (long i = 0; i < soil; ++i) {
    const double own = air_pressure_[i] + parameters_.atmospheric_pressure;
    air_storage_[i] = air_volume(i);
    double diagonal = air_storage_[i];
    for (int l = air_start_[i]; l < air_start_[i + 1]; ++l) {
      const AirLink& link = air_links_[l];
      double partner, kappa, volume;
      if (link.kind == AirPartner::boundary) {
        partner = atmosphere;
        kappa = link.conductivity;
        volume = link.volume;
      } else {
        partner = air_pressure_[link.other] + parameters_.atmospheric_pressure;
        kappa = air_conductivity_[link.other];
        volume = volume_[link.other];
      }
      const double g = weight * volume_[i] * volume * harmonic(air_conductivity_[i], kappa) *
                       link.factor * 0.5 * (own + partner);
      air_coefficient_[l] = g;
      diagonal += link.kind == AirPartner::odd_image && link.other == i ? 2.0 * g : g;
    }
    air_diagonal_[i] = diagonal;
  }
}

template <int D>
void Seepage<D>::air_fluxes(const std::vector<double>& absolute, std::vector<double>& flux,
                            std::vector<double>& inflow) const {
  const long soil = static_cast<long>(pressure_.size());
  const double atmosphere = parameters_.air_pressure + parameters_.atmospheric_pressure;
  SHEARBAND_PARALLEL_FOR
  for (long i = 0; i < soil; ++i) {
    double sum = 0.0, boundary = 0.0;
    if (!air_held(i)) {
      for (int l = air_start_[i]; l < air_start_[i + 1]; ++l) {
        const AirLink& link = air_links_[l];
        const double g = air_coefficient_[l];
        double value;
        switch (link.kind) {
          case AirPartner::soil:
            value = g * (absolute[link.other] - absolute[i]);
            if (air_held(link.other)) boundary += value;
            break;
          case AirPartner::odd_image:  // the atmosphere on the wall plane
            value = g * (2.0 * atmosphere - absolute[link.other] - absolute[i]);
            boundary += value;
            break;
          default:
            value = g * (atmosphere - absolute[i]);
            boundary += value;
        }
        sum += value;
      }
    }
    flux[i] = sum;
    inflow[i] = boundary;
  }
}

template <int D>
void Seepage<D>::air_product(const std::vector<double>& direction,
                             std::vector<double>& product) const {
  const long soil = static_cast<long>(pressure_.size());
  SHEARBAND_PARALLEL_FOR
  for (long i = 0; i < soil; ++i) {
    if (air_held(i)) {  // held pressures are not unknowns: the identity on their rows
      product[i] = direction[i];
      continue;
    }
    double sum = air_storage_[i] * direction[i];
    for (int l = air_start_[i]; l < air_start_[i + 1]; ++l) {
      const AirLink& link = air_links_[l];
      const double g = air_coefficient_[l];
      const double other =
          link.kind == AirPartner::boundary || air_held(link.other) ? 0.0 : direction[link.other];
      if (link.kind == AirPartner::odd_image) {
        sum += g * (direction[i] + other);
      } else {
        sum += g * (direction[i] - other);
      }
    }
    product[i] = sum;
  }
}

template <int D>
void Seepage<D>::air_step(double dt) {
  // The solver starts from the pressures before the squeeze: the air of a quick phase is back
  // near them by the end of the step, where the squeezed ones are off by the whole squeeze.
  const std::size_t count = pressure_.size();
  for (std::size_t i = 0; i < count; ++i) {
    air_absolute_[i] = air_pressure_[i] + parameters_.atmospheric_pressure;
  }
  compress_air();
  air_coefficients(dt);
  const std::size_t soil = pressure_.size();
  std::vector<double>& x = air_absolute_;
  std::vector<double>& r = air_residual_;
  std::vector<double>& z = air_preconditioned_;
  std::vector<double>& p = air_search_;
  std::vector<double>& q = air_image_;
  air_fluxes(x, air_flux_, air_boundary_);
  double scale = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    const bool free = !air_held(i);
    r[i] = free ? air_content_[i] + air_flux_[i] - air_storage_[i] * x[i] : 0.0;
    if (free) scale += air_content_[i] * air_content_[i];
    z[i] = r[i] / air_diagonal_[i];
    p[i] = z[i];
  }
  const double tolerance = parameters_.air_tolerance * std::sqrt(scale);
  const long maximum = 10 * static_cast<long>(soil) + 100;
  double rz = dot(r, z);
  long iterations = 0;
  while (std::sqrt(dot(r, r)) > tolerance) {
    if (++iterations > maximum) {
      std::ostringstream message;
      message << std::setprecision(6) << "seepage: the air step did not converge in " << maximum
              << " conjugate-gradient iterations (residual "
              << std::sqrt(dot(r, r)) / std::sqrt(scale) << " of the air content, tolerance "
              << parameters_.air_tolerance << ")";
      throw NumericalError(message.str());
    }
    air_product(p, q);
    const double alpha = rz / dot(p, q);
    for (std::size_t i = 0; i < soil; ++i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
      z[i] = r[i] / air_diagonal_[i];
    }
    const double next = dot(r, z);
    const double beta = next / rz;
    rz = next;
    for (std::size_t i = 0; i < soil; ++i) p[i] = z[i] + beta * p[i];
  }
  air_iterations_ += iterations;
  settle_air(x);
}

template <int D>
void Seepage<D>::settle_air(const std::vector<double>& solution) {
  // The contents of the solution plus the solver's whole residual, shared by storage: the sum of
  // the contents then moves by the boundary fluxes alone (the pair fluxes cancel), and every
  // pressure by the same R / C, within the tolerance. A particle's own residual in its own
  // content would be divided by a storage that vanishes as the liquid fills its pores.
  const std::size_t soil = pressure_.size();
  air_fluxes(solution, air_flux_, air_boundary_);
  double residual = 0.0, storage = 0.0, inflow = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    if (air_held(i)) continue;
    residual += air_content_[i] + air_flux_[i] - air_storage_[i] * solution[i];
    storage += air_storage_[i];
    inflow += air_boundary_[i];
  }
  const double shift = storage > 0.0 ? residual / storage : 0.0;
  air_inflow_ += inflow;
  for (std::size_t i = 0; i < soil; ++i) {
    if (air_held(i)) continue;
    const double absolute = solution[i] + shift;
    air_content_[i] = air_storage_[i] * absolute;
    shift_air_pressure(i, absolute);
    if (!std::isfinite(air_pressure_[i])) {
      std::ostringstream message;
      message << std::setprecision(10) << "seepage: no air pressure for soil particle " << i
              << " (air content " << air_content_[i] << " m3 Pa, S_r = " << saturation_[i] << ")";
      throw NumericalError(message.str());
    }
  }
}

// The members of this file (seepage.cpp instantiates the class with the others).
#define SHEARBAND_SEEPAGE_AIR(D)                                                                 \
  template void Seepage<D>::set_initial_air_pressure(std::vector<double>);                       \
  template void Seepage<D>::vent(std::size_t);                                                   \
  template double Seepage<D>::air_content() const;                                               \
  template double Seepage<D>::air_volume(std::size_t) const;                                     \
  template void Seepage<D>::set_air_state(std::size_t);                                          \
  template void Seepage<D>::shift_air_pressure(std::size_t, double);                             \
  template void Seepage<D>::link_air();                                                          \
  template void Seepage<D>::compress_air();                                                      \
  template void Seepage<D>::air_coefficients(double);                                            \
  template void Seepage<D>::air_fluxes(const std::vector<double>&, std::vector<double>&,         \
                                       std::vector<double>&) const;                              \
  template void Seepage<D>::air_product(const std::vector<double>&, std::vector<double>&) const; \
  template void Seepage<D>::air_step(double);                                                    \
  template void Seepage<D>::settle_air(const std::vector<double>&);
SHEARBAND_SEEPAGE_AIR(2)
SHEARBAND_SEEPAGE_AIR(3)
#undef SHEARBAND_SEEPAGE_AIR

}  // namespace shearband::sph::terms
