// The compact SPH engine of thesis chapters 3 and 4, for dimension 2 (plane strain: the model sees
// the full 3D state with eps_zz = 0) and 3 from one template.
//
// Physics: continuity (Eq 3.9), momentum with artificial viscosity (Eqs 3.14-3.15), artificial
// stress (Eqs 3.19-3.20), viscous damping on velocity (Eq 4.9 with c_d of Eq 3.17), gravity,
// kernel-gradient correction (Eqs 3.22-3.23), strain and spin rates (Eqs 3.64-3.65), Jaumann
// rotation of the stress (the spin terms of Eq 3.63), the confining-stress boundary (Eq 4.8) with
// the free-surface detector (Eqs 4.10-4.11) and the magnitude correction (Eqs 4.13-4.14).
// Boundaries: layers of virtual particles that move with a prescribed wall velocity and take
// velocity by Eqs 3.24-3.26 and stress by Eq 3.27 (no slip) or the mirrored stress of Eq 3.28
// (free slip, ghost-particle style). Time integration: leap-frog (Eqs 3.30-3.33) with the Courant
// limit (Eq 3.34), or RK4 (Eqs 3.35-3.40).
//
// The stress update is the model's own update_many with each particle's MaterialState, the call
// the material-point driver makes; SPH only forms the strain increment and applies the rotation.
// Particles are a structure of arrays; soil particles come first, wall particles after them.
// Optional pair terms are template parameters of the pair passes, so a term that is off is not
// tested per pair.
#pragma once

#include <Eigen/Dense>
#include <iosfwd>
#include <vector>

#include "models/model.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbours.hpp"

namespace shearband::sph {

enum class Integrator { leap_frog, rk4 };

// Which kernel gradient the momentum equation and the confining term use when the kernel
// correction of Eqs 3.22-3.23 is on (the velocity gradient always uses L_i grad W_ij):
// `particle` is Eq 4.8 as written, the pair bracket (sigma_i + sigma_j) times L_i grad W_ij for
// particle i and times L_j grad W_ji for j: the pair forces do not cancel once L_i != L_j, so
// linear momentum is not conserved in disordered regions (shear bands). `conservative` uses
// sigma_i L_i grad W_ij + sigma_j L_j grad W_ij, the negative adjoint of the corrected velocity
// gradient: pair forces cancel and the stress power equals the work of the pair forces; the
// confining term then uses (L_i + L_j)/2 grad W_ij, so that it still cancels the isotropic part
// -sigma_c I of the stress exactly. `none` is the plain grad W_ij in both.
enum class MomentumCorrection { particle, conservative, none };

struct PhysicsSettings {
  KernelType kernel = KernelType::cubic_spline;
  double spacing = 0.0;          // initial particle spacing dx (m)
  double smoothing_ratio = 1.2;  // h / dx
  double courant = 0.1;          // C of Eq 3.34
  double density = 0.0;          // reference density (kg/m3)
  bool artificial_viscosity = false;
  double viscosity_alpha = 0.1;  // alpha_Pi of Eq 3.15
  double viscosity_beta = 0.1;   // beta_Pi of Eq 3.15
  bool artificial_stress = false;
  double artificial_stress_factor = 0.3;     // epsilon of the Gray-Monaghan artificial stress
  double artificial_stress_exponent = 2.55;  // n of Eq 3.19
  bool damping = false;
  double damping_coefficient = 0.1;  // xi of Eq 4.9
  bool kernel_correction = false;
  MomentumCorrection momentum_correction = MomentumCorrection::conservative;
  double gravity = 0.0;  // m/s2 along -y; 0 is off
  Integrator integrator = Integrator::leap_frog;
  double beta_max = 1.5;  // Eq 3.25
  // Confining-stress boundary (Eq 4.8): a compression-positive pressure on every particle.
  bool confinement = false;
  double confining_pressure = 0.0;
  bool surface_detector = false;     // Eqs 4.10-4.11: the term on the surface layer only
  double surface_threshold = 0.0;    // 0: the thesis value, 0.55 in 2D and 0.70 in 3D
  // Eq 4.13; with the detector on surface particles only, factor limited to [1, 2] (engine.cpp).
  bool magnitude_correction = true;
};

// A layer of virtual particles with a prescribed velocity (platen, cap, base, side wall). The
// interface with the soil is the plane r[axis] = plane; `side` is +1 when the soil is on the
// positive side.
template <int D>
struct Wall {
  using Vec = Eigen::Matrix<double, D, 1>;
  Vec velocity = Vec::Zero();
  int axis = 1;
  double side = 1.0;
  double plane = 0.0;
  bool free_slip = false;  // mirrored stress and tangential velocity of the soil (Eq 3.28)
  // A rigid cap free to translate along the other axes: its tangential velocity follows from
  // the reaction of the soil on it and its mass.
  bool free_tangential = false;
  double mass = 0.0;
  // Force of the soil on the wall at the last rate evaluation (N), including the confining
  // term's pair forces with the wall: with confinement it is the force in excess of the
  // confining pressure (on a platen, the deviator times the area).
  Vec reaction = Vec::Zero();
  // Interpolation particles (§3.3.3) for a wall at an angle to the axes: `normal` (unit, into
  // the soil) replaces `axis`/`plane`; each particle of the wall takes the Shepard-interpolated
  // stress (Eq 3.29) and velocity of the soil around it, the velocity relative to the wall then
  // mirrored: normal component reversed (no penetration) and the tangential one reversed (no
  // slip) or kept (free slip).
  bool interpolated = false;
  Vec normal = Vec::Zero();
};

template <int D>
struct Particles {
  using Vec = Eigen::Matrix<double, D, 1>;
  std::vector<Vec> position, velocity, displacement;
  std::vector<double> mass, density;
  std::vector<MaterialState> state;
  std::vector<Vector6> strain;  // accumulated total strain (Mandel)
  std::vector<int> wall;        // -1 for soil, else the index of the particle's wall
  // For a particle of a free-slip wall: the soil particle it is the mirror image of (the ghost
  // particle method of §3.3.2, Eq 3.28), or -1 for a virtual particle of Eqs 3.24-3.27.
  std::vector<int> mirror;
  std::size_t soil_count = 0;

  std::size_t size() const { return position.size(); }
  // Appends a particle; soil particles must all come before wall particles.
  void add(const Vec& where, double particle_mass, double particle_density, const Vector6& stress,
           int wall_index, int mirror_of = -1);
};

template <int D>
class Engine {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  Engine(const PhysicsSettings& settings, const Model& model, Particles<D> particles,
         std::vector<Wall<D>> walls);

  void step();
  double time() const { return time_; }
  double time_step() const { return time_step_; }
  long steps() const { return steps_; }
  const PhysicsSettings& settings() const { return settings_; }
  const Kernel& kernel() const { return kernel_; }
  const Particles<D>& particles() const { return particles_; }
  const std::vector<Wall<D>>& walls() const { return walls_; }
  std::vector<Wall<D>>& walls() { return walls_; }
  const Model& model() const { return model_; }
  // Velocity gradient and the surface index f_i of Eq 4.11 (the kernel sum over the neighbours,
  // soil and wall, without the particle itself) of every soil particle at the last rate
  // evaluation; f_i is computed only when the confinement is on.
  const std::vector<Mat>& velocity_gradient() const { return gradient_; }
  const std::vector<double>& shepard() const { return shepard_; }
  // The factor l^0 / l^n (Eq 4.13) the confining term was applied with at the last rate
  // evaluation, per soil particle; 0 where the term was off (the free-surface detector).
  const std::vector<double>& confining_factor() const { return confining_factor_; }
  // Evaluates the rates at the current state without advancing (tests, diagnostics).
  void evaluate_rates();
  const std::vector<Vec>& acceleration() const { return acceleration_; }
  // Sets the velocity of every soil particle (tests, initial conditions).
  std::vector<Vec>& soil_velocity() { return particles_.velocity; }
  // Kinetic energy of the soil, and the work done on it by stresses since the start (J per unit
  // thickness in 2D).
  double kinetic_energy() const;
  double internal_work() const { return internal_work_; }
  double soil_volume() const;
  // Shepard-interpolated (Eq 3.21) stress and strain at a fixed point (Mandel).
  bool interpolate(const Vec& where, Vector6& stress, Vector6& strain) const;
  long neighbour_rebuilds() const { return search_.rebuilds(); }
  // Soil particles whose velocity is prescribed: it stays at the value they have when the run
  // starts (their acceleration is zeroed after every rate evaluation). The boundary area of the
  // thesis simple shear test moves this way (Eq 3.78).
  void hold_velocity(const std::vector<std::size_t>& particles) { held_ = particles; }
  // Checkpoint of the whole dynamic state (particles, walls, integrator history, time, neighbour
  // lists), binary and bit for bit: an engine built from the same scene and restored continues
  // exactly as the saved one would have (sph/checkpoint.cpp).
  void save(std::ostream& out) const;
  void restore(std::istream& in);

 private:
  struct Fields {
    const Vec* position;
    const Vec* velocity;
    const double* density;
    const MaterialState* state;
  };
  void rates(const Fields& fields);
  template <bool Correction, bool Confinement>
  void kinematic_pass(const Fields& fields);
  // Correction: 0 plain gradient, 1 L_i grad W_ij per particle, 2 conservative.
  template <bool Viscosity, bool ArtificialStress, int Correction>
  void momentum_pass(const Fields& fields);
  void particle_terms(const Fields& fields);
  int momentum_mode() const;
  // The stress and internal variables after an increment dt of the current velocity gradient,
  // from `before`; accumulates the strain and the internal work when `commit`.
  void advance_state(const MaterialState* before, double dt, MaterialState* after);
  void leap_frog_step();
  void rk4_step();
  void move_walls(double dt);
  // Puts every ghost particle at the mirror image of its soil particle.
  void place_ghosts(Vec* position) const;
  Vec wall_velocity(const Wall<D>& wall, const Vec& soil_velocity, double beta) const;

  PhysicsSettings settings_;
  const Model& model_;
  Kernel kernel_;
  Particles<D> particles_;
  std::vector<Wall<D>> walls_;
  NeighbourSearch<D> search_;
  double time_step_ = 0.0;
  double time_ = 0.0;
  long steps_ = 0;
  double sound_speed_ = 0.0;
  double damping_rate_ = 0.0;
  double reference_kernel_ = 0.0;  // W(dx, h) of Eq 3.20
  double internal_work_ = 0.0;

  // Per-pair cache of the current evaluation (same order as the pair lists).
  std::vector<Vec> pair_gradient_;
  std::vector<double> pair_value_;
  std::vector<double> pair_beta_;
  // Per-soil-particle rate results and helpers.
  std::vector<Vec> acceleration_;
  std::vector<double> density_rate_;
  std::vector<Mat> gradient_;            // velocity gradient dv_a/dr_b
  std::vector<Mat> correction_;          // L_i of Eq 3.23 (identity when off)
  std::vector<Mat> moment_;              // sum V_j (r_j - r_i) (x) grad W_ij
  std::vector<Mat> stress_plane_;        // in-plane stress block / rho^2
  std::vector<Mat> artificial_;          // R_i of Eq 3.19
  std::vector<Vec> truncation_;          // sum V_j grad W_ij (the confining term before scaling)
  std::vector<Vec> partner_truncation_;  // sum V_j L_j grad W_ij (conservative correction)
  std::vector<double> shepard_;
  std::vector<double> confining_reference_;  // |l^0| of Eq 4.14
  std::vector<double> confining_factor_;     // l^0 / l^n of Eq 4.13, 0 where the term is off
  std::vector<double> reading_factor_;       // l^0 / l^n of Eq 4.13 everywhere (wall readings)
  // With the free-surface detector: 2 on a surface particle (Eq 4.10), 1 within the kernel
  // support of one, 0 elsewhere (no confining term).
  std::vector<unsigned char> surface_zone_;
  void mark_surface_zone(double threshold);
  // Integrator storage.
  std::vector<MaterialState> state_scratch_;
  std::vector<Vector6> increment_scratch_;
  std::vector<UpdateReport> report_scratch_;
  std::vector<Vec> last_acceleration_;
  std::vector<double> last_density_rate_;
  std::vector<Vector6> last_stress_increment_;
  std::vector<Vec> predicted_velocity_;
  std::vector<double> predicted_density_;
  std::vector<MaterialState> predicted_state_;
  // Interpolation particles: Eq 3.29 stress and the mirrored velocity, per wall particle.
  std::vector<Mat> boundary_stress_;
  std::vector<Vec> boundary_velocity_;
  bool any_interpolated_ = false;
  void interpolate_boundary(const Fields& fields);
  std::vector<Mat> density_moment_;  // sum m_j (v_j - v_i) (x) grad W_ij (Eq 3.9)
  std::vector<Vec> rk_position_, rk_sum_velocity_, rk_sum_acceleration_;
  std::vector<double> rk_sum_density_, rk_sum_internal_;
  std::vector<Vector6> rk_sum_stress_, rk_sum_strain_;
  bool first_step_ = true;
  std::vector<std::size_t> held_;
};

extern template class Engine<2>;
extern template class Engine<3>;

}  // namespace shearband::sph
