// Seepage of the liquid through the soil skeleton (thesis §6.3, issue 19): the liquid mass
// balance of Eqs 6.39 and 6.46-6.51, the SPH Laplacian of Eq 6.65 with the harmonic-mean
// permeability, the retention curve and permeability of models/hydraulic_laws.hpp, and the
// hydraulic boundaries (a pressure held on chosen soil particles or on a wall, impermeable walls).
//
// Simplifications, and why:
// - The air: [hydraulics] air = "atmospheric" (the default) holds p_a at [hydraulics]
//   air_pressure (gauge, default 0), so Eq 6.51 reads dp_l/dt = A / (C n - n S_r / K_l) and the
//   air balance Eq 6.50 is not solved. Thesis §6.4.1 (the analytical case) and §6.4.2 take the
//   air pressure as zero themselves, and the air's mobility kappa_a / (rho_a g) of Eq 6.36 is
//   about 1e5 times the liquid's kappa_l / gamma_w with Table 6.3's values, so an air phase open
//   to the atmosphere drains long before the liquid moves. Air that cannot leave (trapped under
//   a wetting front, behind closed walls) is air = "flowing" (seepage_air.cpp): each soil
//   particle carries its own p_a and air content, the air balance of Eqs 6.42 and 6.50 in mass
//   form, taken implicitly because its explicit limit is that 1e5 shorter.
// - Mass form: each soil particle carries its liquid content Theta_i = V_i n_i S_r exp((p_l -
//   p_a) / K_l) (its liquid mass over the reference density; Eq 6.26 integrated), whose rate is
//   V_i times the storage terms of Eq 6.49, i.e. Eq 6.51 by the chain rule. Stepping Theta
//   explicitly and recovering p_l through the inverse retention curve keeps the liquid mass to
//   round-off (the pair fluxes are antisymmetric), where stepping p_l itself loses mass through
//   the curvature of the retention curve (the mass-balance error of Celia et al. 1990).
// - A of Eq 6.46 keeps the divergence of Darcy's flux, div[kappa / gamma_w (grad p_l - rho_l b)],
//   as one Eq 6.65 sum over (p_l + rho_l g y): the harmonic-mean sum of Cleary & Monaghan (1999)
//   approximates div(kappa grad p) as a whole, so it holds the grad(kappa).grad(p) of Eq 6.43
//   already (Eq 6.66 adds it a second time through Eqs 6.61-6.62; we do not), and the gravity
//   term rho_l b.grad(kappa) of Eq 6.43 is its elevation head, taken when [sph] gravity is on.
//   The skeleton's acceleration rho_l u_s'' is left out (the staggered scheme relaxes the skeleton
//   to equilibrium between hydraulic steps); its volume change S_r div(u_s') enters through
//   change_volume, with the porosity of Eq 6.29.
//
// The pairs: F_ij = -(x_ij . grad_i W_ij) / |x_ij|^2 >= 0, k_ij = 4 kappa_i kappa_j / (kappa_i +
// kappa_j) (Eq 6.65), and
//   dTheta_i/dt = V_i sum_j V_j k_ij F_ij (phi_j - phi_i) / gamma_w,   phi = p_l (+ gamma_w y).
// Wall particles stand in for the soil beyond a wall: a wall particle whose mirror image in the
// wall plane (or in two planes, at a corner) is a soil particle carries the image's potential
// (impermeable: zero normal flux) or its odd reflection 2 p_w - p_image (pressure p_w held on
// the plane); a wall particle with no image is left out of an impermeable wall and holds p_w on
// a permeable one. An open surface without walls is impermeable too (the sum has no pair there).
// A drained wall (a drainage layer, a seepage face) lets water out and never in: its wall
// particles hold p_w (images are not used, so it works on inclined walls as on the axes), and a
// pair carries flux only while the soil particle's pressure is at least p_w and the flux leaves
// the soil: an unsaturated soil does not drain into a coarse layer (the capillary break), and a
// drain does not feed the soil above it, as a held pressure would. A flowing air phase uses the
// same links (seepage_air.cpp): prescribed and drained walls and held or vented particles are at
// the atmosphere for the air, impermeable walls and open surfaces are closed to it.
//
// Explicit step: forward Euler on Theta at the positivity limit of the linearised update (each
// new pressure a convex combination of the old ones, so no new extremes), times
// [hydraulics] stability_factor. The engine's step is one such step at the initial state; when
// the storage of the current state needs a shorter one, the step is split.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "models/hydraulic_laws.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbours.hpp"
#include "sph/particles.hpp"
#include "sph/terms/gravity.hpp"

namespace shearband::sph::terms {

// The soil's hydraulic laws and the liquid, from [material] (keys of models/hydraulic_laws.hpp
// plus porosity, liquid_bulk_modulus, liquid_density).
struct HydraulicMaterial {
  RetentionCurve retention;
  Permeability permeability;
  double porosity = 0.3;                // initial n
  double liquid_bulk_modulus = 2.15e9;  // K_l (Tables 6.2-6.4)
  double liquid_density = 1000.0;       // rho_l (kg/m3)
  // The skeleton's drained compressibility 1/K_dr (1/Pa) in the storage: the fixed-stress
  // split's storage term (Kim, Tchelepi & Juanes 2011; Biot coefficient 1, the grains being
  // incompressible, thesis §6.3) for a flow step taken with the skeleton held. 0: a rigid
  // skeleton, the seepage-only scheme of §6.4.1. docs/sph.md, The staggered scheme, says why.
  double skeleton_compressibility = 0.0;
  // rho_a at the atmospheric pressure (kg/m3; air at 20 C), which turns kappa_a in m/s into the
  // mobility kappa_a / (rho_a g) of Eq 6.36; read with a flowing air phase only.
  double air_density = 1.204;

  // With `flowing_air` the air keys of the permeability law too, and air_density.
  static HydraulicMaterial read(ConfigSection& material, bool flowing_air = false);
  // The modulus of the content's pressure dependence: 1 / (1/K_l + 1/(n K_dr)), which makes the
  // saturated storage n S_r / K_l + S_r / K_dr.
  double storage_modulus() const;
  // The pore volume the fixed-stress storage gives the skeleton at p, over its pore volume at
  // the reference pressure the skeleton was at: exp((p - reference) / (n K_dr)), the skeleton's
  // part of storage_modulus() (1 when rigid).
  double skeleton_pore_factor(double pressure, double reference) const;
  // S_r exp((p - p_a) / K_l) times skeleton_pore_factor(p, reference): the liquid content per
  // pore volume (of the pores at the reference), and its slope in p. The reference is p_a unless
  // the stage follows its skeleton (Seepage::follow_skeleton).
  double pore_content(double pressure, double air_pressure, double reference) const;
  double pore_content(double pressure, double air_pressure) const {
    return pore_content(pressure, air_pressure, air_pressure);
  }
  double pore_content_slope(double pressure, double air_pressure, double reference) const;
  double pore_content_slope(double pressure, double air_pressure) const {
    return pore_content_slope(pressure, air_pressure, air_pressure);
  }
  // The pressure of a content per pore volume (inverse of pore_content; `guess` starts Newton);
  // NaN for a content below the driest state of the curve.
  double pressure_of(double content, double air_pressure, double guess, double reference) const;
  double pressure_of(double content, double air_pressure, double guess) const {
    return pressure_of(content, air_pressure, guess, air_pressure);
  }
  // kappa_l of a saturation and porosity: permeability.law's (Eq 6.56 with the van Genuchten n'
  // of the curve, a constant, or Eq 6.84), with Eq 6.59's void-ratio factor.
  double conductivity(double saturation, double porosity) const;
  // kappa_a of a saturation and porosity (Eq 6.57, a constant, or Eq 6.85, with Eq 6.60).
  double air_conductivity(double saturation, double porosity) const;
};

// [hydraulics] air: p_a held at air_pressure, or an air phase of its own (seepage_air.cpp).
enum class AirPhase { atmospheric, flowing };

// [hydraulics]: the seepage stage's own keys, and gravity from [sph].
struct SeepageParameters {
  // p_a (Pa, gauge): everywhere (atmospheric), or at the start and on the boundaries open to the
  // air (flowing).
  double air_pressure = 0.0;
  AirPhase air = AirPhase::atmospheric;
  double atmospheric_pressure = 101325.0;  // Pa: absolute = gauge + this (Eq 6.41's ideal gas)
  // Of the air's implicit step: the conjugate-gradient residual over the air contents (2-norms).
  double air_tolerance = 1e-10;
  double stability_factor = 0.5;  // of the positivity limit of the explicit step, in (0, 1]
  bool elevation_head = false;    // [sph] gravity
  double gravity = 9.81;          // [sph] gravity_acceleration: gamma_w = rho_l g
  // [hydraulics] and the gravity of [sph]; `sph` is refused when its gravity_acceleration is 0
  // (gamma_w = rho_l g turns a permeability in m/s into a mobility).
  static SeepageParameters read(ConfigSection& hydraulics, ConfigSection& sph,
                                const GravityParameters& gravity);
  bool flowing_air() const { return air == AirPhase::flowing; }
  // The air keys for a scene's fingerprint: empty with atmospheric air, so that those runs keep
  // their checkpoints.
  std::string air_fingerprint(const HydraulicMaterial& material) const;
};

enum class HydraulicWall { impermeable, prescribed, drained };

// "impermeable", "prescribed" or "drained" (the scenes' condition keys), or nullptr.
const char* hydraulic_wall_name(HydraulicWall condition);

struct WallHydraulics {
  HydraulicWall condition = HydraulicWall::impermeable;
  double pressure = 0.0;  // p_w on the wall plane (prescribed), of the drain (drained) (Pa)
};

template <int D>
class Seepage {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;

  // Pressures of the soil particles at t = 0; one condition per engine wall.
  Seepage(HydraulicMaterial material, SeepageParameters parameters,
          std::vector<double> initial_pressure, std::vector<WallHydraulics> walls);
  // Holds soil particle i at `pressure` (rainfall on an open surface, a drained face); with a
  // flowing air phase its air is held at the atmosphere ([hydraulics] air_pressure) too.
  void prescribe(std::size_t i, double pressure);
  // Flowing air: the gauge air pressures at t = 0 (default air_pressure everywhere), before setup.
  void set_initial_air_pressure(std::vector<double> pressure);
  // Flowing air: holds the air of soil particle i at the atmosphere, its liquid left free (a free
  // surface open to the air).
  void vent(std::size_t i);

  // Volumes, contents, the images of wall particles and the pair factors at the particles'
  // positions and the search's lists (built for them).
  void setup(const Particles<D>& particles, const std::vector<Wall<D>>& walls,
             const NeighbourSearch<D>& search, const Kernel& kernel);
  // The pair links, the wall images, the elevations and the free-surface index again at the
  // particles' current positions and the search's lists, the liquid state kept (the seepage of a
  // moving skeleton: the rain scenes' run-out, docs/sph.md). Also readies a stage whose state was
  // restored rather than set up.
  void relink(const Particles<D>& particles, const std::vector<Wall<D>>& walls,
              const NeighbourSearch<D>& search, const Kernel& kernel);
  // Holds exactly the soil particles `held` at `pressure` and frees the others (a rain boundary
  // that follows a moving free surface); the water a newly held particle takes or gives up to
  // reach the pressure is counted in boundary_inflow.
  void hold_only(const std::vector<std::size_t>& held, double pressure);
  // The held pressure of each soil particle (NaN: free), for a checkpoint of a moving boundary.
  const std::vector<double>& held() const { return held_; }
  void restore_held(std::vector<double> held);
  // At the last setup or relink, per soil particle: the kernel sum over its neighbours, soil and
  // wall, without itself (f_i of Eq 4.11) and its outward direction sum_j V_j F_ij x_ij (not
  // normalised), which the scenes use to find the free surface.
  const std::vector<double>& surface_index() const { return surface_index_; }
  const std::vector<Vec>& outward() const { return outward_; }
  // The explicit step at the current state (s).
  double stable_time_step();
  // Advances by dt in as many explicit steps as the stability limit asks; after
  // kMaximumSubsteps of them a NumericalError names the particle that limits the step, and
  // nothing of the failed step is kept.
  void advance(double dt);
  // The skeleton around soil particle i changed its volume to `volume` at constant liquid mass:
  // the solid volume V (1 - n) is kept (Eq 6.29 integrated) and the pressure follows from the
  // content (the S_r div(u_s') term of Eq 6.39).
  void change_volume(std::size_t i, double volume);
  // The skeleton's volume handed to the flow (the fixed-stress split's other half, the engine's
  // CouplingParameters::porosity_update). follow_skeleton: from now on each particle's storage
  // measures the skeleton's part from the pressure its skeleton was last in equilibrium with
  // (its reference; before, from p_a), starting at the pressures now, and the contents are taken
  // again at them (a stage restored as following is left as it is). pore_volume: V n times
  // skeleton_pore_factor at its pressure, the pores as the flow counts them. set_pore_volume: the
  // skeleton's pores are `pore_volume` at the pressure the particle has now, which becomes its
  // reference; V changes at constant liquid mass, the grains' volume kept, so n is Eq 6.29's. A
  // NumericalError names a particle whose pores would close or hold less water than the curve's
  // driest state.
  void follow_skeleton();
  bool follows_skeleton() const { return !reference_.empty(); }
  double pore_volume(std::size_t i) const;
  void set_pore_volume(std::size_t i, double pore_volume);

  const std::vector<double>& pressure() const { return pressure_; }
  const std::vector<double>& saturation() const { return saturation_; }
  const std::vector<double>& porosity() const { return porosity_; }
  const std::vector<double>& conductivity() const { return conductivity_; }
  const std::vector<double>& content() const { return content_; }
  // p_a per soil particle (gauge; air_pressure everywhere with atmospheric air).
  const std::vector<double>& air_pressure() const { return air_pressure_; }
  double suction(std::size_t i) const { return air_pressure_[i] - pressure_[i]; }
  const HydraulicMaterial& material() const { return material_; }
  const SeepageParameters& parameters() const { return parameters_; }
  double unit_weight() const { return material_.liquid_density * parameters_.gravity; }
  // Liquid volume in the soil (sum of Theta_i; m3, per unit thickness in 2D) and what has come
  // in through held pressures since the start: with closed boundaries the first is constant.
  double water_volume() const;
  double boundary_inflow() const { return inflow_; }
  long substeps() const { return substeps_; }
  // Flowing air: the air content sum_i V_i n_i (1 - S_r) p_a_abs (m3 Pa; the air mass times
  // p_atm / rho_a(p_atm)), what came in through the open boundaries, and the conjugate-gradient
  // iterations of all air steps so far.
  double air_content() const;
  double air_inflow() const { return air_inflow_; }
  long air_iterations() const { return air_iterations_; }

  void save(std::ostream& out) const;
  // `with_reference` false reads a checkpoint of the layout before the skeleton reference.
  void restore(std::istream& in, bool with_reference = true);
  // The checkpoint's fields, one list for both directions (binary_io.hpp).
  template <class Self, class Archive>
  static void fields(Self& self, Archive& archive);

  static constexpr long kMaximumSubsteps = 10000;

 private:
  enum class Partner : unsigned char { soil, image, odd_image, held, drain };
  struct Link {
    int other;  // soil particle (soil), the image (image, odd_image), or -1 (held, drain)
    Partner kind;
    double factor;          // F_ij
    double volume_partner;  // volume of a held or drain wall particle (others: V of `other`)
    double pressure;        // p_w (odd_image, held, drain)
    double elevation;       // y of the wall particle (potential of odd images and held ones)
    double conductivity;    // kappa of a held or drain wall particle
  };

  // Content rates of every soil particle; returns the positivity limit of the step.
  double rates();
  void update_state(std::size_t i);
  bool air_held(std::size_t i) const { return !std::isnan(held_[i]) || vented_[i]; }

  // The air phase (seepage_air.cpp).
  enum class AirPartner : unsigned char { soil, odd_image, boundary };
  struct AirLink {
    int other;  // soil particle, or -1 (boundary: a wall particle open to the air)
    AirPartner kind;
    double factor;        // F_ij, or half of it for an image's share (see seepage_air.cpp)
    double volume;        // V of the partner
    double conductivity;  // kappa_a of a boundary partner
  };
  void link_air();
  void set_air_state(std::size_t i);
  void compress_air();
  void air_step(double dt);
  void settle_air(const std::vector<double>& solution);
  void air_coefficients(double dt);
  void air_fluxes(const std::vector<double>& absolute, std::vector<double>& flux,
                  std::vector<double>& inflow) const;
  void air_product(const std::vector<double>& direction, std::vector<double>& product) const;
  double air_volume(std::size_t i) const;
  void shift_air_pressure(std::size_t i, double absolute);
  double potential(double pressure, double elevation) const;
  void link(const Particles<D>& particles, const std::vector<Wall<D>>& walls,
            const NeighbourSearch<D>& search, const Kernel& kernel);

  HydraulicMaterial material_;
  SeepageParameters parameters_;
  std::vector<WallHydraulics> walls_;
  std::vector<double> pressure_, saturation_, porosity_, conductivity_, content_, volume_;
  std::vector<double> reference_;  // per soil particle when following the skeleton, else empty
  double reference(std::size_t i) const {
    return reference_.empty() ? air_pressure_[i] : reference_[i];
  }
  std::vector<double> elevation_;
  std::vector<double> held_;          // NaN: free
  std::vector<double> air_pressure_;  // gauge
  // Flowing air: content V n (1 - S_r) p_a_abs, kappa_a, vents, the links, and the solver's
  // arrays (sized when linked: no allocation in its iterations).
  std::vector<double> air_content_, air_conductivity_;
  std::vector<unsigned char> vented_;
  std::vector<int> air_start_;
  std::vector<AirLink> air_links_;
  std::vector<double> air_coefficient_, air_storage_, air_diagonal_, air_absolute_;
  std::vector<double> air_residual_, air_search_, air_preconditioned_, air_image_, air_flux_,
      air_boundary_;
  double air_inflow_ = 0.0;
  long air_iterations_ = 0;
  std::vector<int> link_start_;
  std::vector<Link> links_;
  std::vector<double> rate_, inflow_rate_;
  std::vector<double> limit_;  // per particle: the positivity limit of the step
  std::vector<double> surface_index_;
  std::vector<Vec> outward_;
  long limiting_ = -1;  // the particle with the smallest
  double inflow_ = 0.0;
  long substeps_ = 0;
  bool ready_ = false;
};

extern template class Seepage<2>;
extern template class Seepage<3>;

}  // namespace shearband::sph::terms
