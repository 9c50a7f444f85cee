// The compact SPH engine of thesis chapters 3 and 4, for dimension 2 (plane strain: the model sees
// the full 3D state with eps_zz = 0) and 3 from one template.
//
// The engine owns the particles, the walls, the neighbour search and the time integration:
// leap-frog (Eqs 3.30-3.33) with the Courant limit (Eq 3.34), or RK4 (Eqs 3.35-3.40); strain and
// spin rates (Eqs 3.64-3.65) and the Jaumann rotation of the stress (the spin terms of Eq 3.63).
// The physics of the rates is the term list a scene composes (sph/terms/, TermList): continuity,
// kernel correction, artificial viscosity and stress, damping, the confining boundary, gravity,
// each with its parameters; walls and the stress divergence are in sph/terms/ too.
//
// The stress update is the model's own update_many with each particle's MaterialState, the call
// the material-point driver makes; SPH only forms the strain increment and applies the rotation.
// Each particle has a model of the engine's MaterialTable (sph/materials.hpp), by index; one
// update_many call serves each run of consecutive particles with the same index.
// Particles are a structure of arrays; soil particles come first, wall particles after them.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <iosfwd>
#include <memory>
#include <vector>

#include "models/model.hpp"
#include "sph/kernels.hpp"
#include "sph/materials.hpp"
#include "sph/neighbours.hpp"
#include "sph/particles.hpp"
#include "sph/terms/nonlocal_strain.hpp"
#include "sph/terms/pore_pressure.hpp"
#include "sph/terms/rate_passes.hpp"
#include "sph/terms/seepage.hpp"
#include "sph/terms/term_list.hpp"

namespace shearband::sph {

enum class Integrator { leap_frog, rk4 };

// What an engine is built with: the numerics of the engine itself and the parameters of every
// term (each term's parameter struct holds its defaults and reads its keys). A term's parameters
// matter only when the scene composes the term.
struct PhysicsSettings {
  KernelType kernel = KernelType::cubic_spline;
  double spacing = 0.0;          // initial particle spacing dx (m)
  double smoothing_ratio = 1.2;  // h / dx
  double courant = 0.1;          // C of Eq 3.34
  double density = 0.0;          // reference density (kg/m3)
  Integrator integrator = Integrator::leap_frog;
  // Soil particles are put in the order of the neighbour search's cells at the first of every
  // `reorder_every` rebuilds of the pair lists (0: never), so that the pair passes read
  // neighbours close in memory (docs/sph.md, "Particle order, session 12").
  long reorder_every = 0;
  terms::StressDivergenceParameters stress_divergence;
  terms::KernelCorrectionParameters kernel_correction;
  terms::ArtificialViscosityParameters artificial_viscosity;
  terms::ArtificialStressParameters artificial_stress;
  terms::ViscousDampingParameters damping;
  terms::ConfiningBoundaryParameters confinement;
  terms::GravityParameters gravity;
  terms::WallParameters walls;
  // [regularisation] of the softening scenes (thesis §5.4, terms/nonlocal_strain.hpp).
  terms::RegularisationParameters regularisation;
};

template <int D>
class Engine {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  // An engine with the terms of `list` (every term when none is given). With one model, every
  // particle is of it (a one-entry table at the settings' density, the model borrowed); with a
  // table, Particles::material picks each soil particle's entry.
  template <template <int> class... Terms>
  Engine(const PhysicsSettings& settings, const Model& model, Particles<D> particles,
         std::vector<Wall<D>> walls, TermList<Terms...> list)
      : Engine(settings, MaterialTable(model, settings.density), std::move(particles),
               std::move(walls), std::make_unique<ComposedRates<D, Terms...>>(settings)) {
    (void)list;
  }
  template <template <int> class... Terms>
  Engine(const PhysicsSettings& settings, MaterialTable materials, Particles<D> particles,
         std::vector<Wall<D>> walls, TermList<Terms...> list)
      : Engine(settings, std::move(materials), std::move(particles), std::move(walls),
               std::make_unique<ComposedRates<D, Terms...>>(settings)) {
    (void)list;
  }
  Engine(const PhysicsSettings& settings, const Model& model, Particles<D> particles,
         std::vector<Wall<D>> walls);
  Engine(const PhysicsSettings& settings, MaterialTable materials, Particles<D> particles,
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
  const MaterialTable& materials() const { return materials_; }
  // The model of the first material (the only one of a one-model engine).
  const Model& model() const { return materials_.model(0); }
  // Velocity gradient and the surface index f_i of Eq 4.11 (the kernel sum over the neighbours,
  // soil and wall, without the particle itself) of every soil particle at the last rate
  // evaluation; f_i is computed only when the confinement is on.
  const std::vector<Mat>& velocity_gradient() const { return context_.gradient; }
  const std::vector<double>& shepard() const { return context_.surface_index; }
  // The factor l^0 / l^n (Eq 4.13) the confining term was applied with at the last rate
  // evaluation, per soil particle; 0 where the term was off (the free-surface detector).
  const std::vector<double>& confining_factor() const { return context_.confining_factor; }
  // Evaluates the rates at the current state without advancing (tests, diagnostics).
  void evaluate_rates();
  const std::vector<Vec>& acceleration() const { return context_.acceleration; }
  const std::vector<double>& density_rate() const { return context_.density_rate; }
  // Sets the velocity of every soil particle (tests, initial conditions).
  std::vector<Vec>& soil_velocity() {
    as_built_current_ = false;
    return particles_.velocity;
  }
  // Kinetic energy of the soil, and the work done on it by stresses since the start (J per unit
  // thickness in 2D).
  double kinetic_energy() const;
  double internal_work() const { return internal_work_; }
  double soil_volume() const;
  // Shepard-interpolated (Eq 3.21) stress and strain at a fixed point (Mandel).
  bool interpolate(const Vec& where, Vector6& stress, Vector6& strain) const;
  long neighbour_rebuilds() const { return search_.rebuilds(); }
  // The index each soil particle had in the particles the engine was built with, by its index
  // now (the identity until a reorder, PhysicsSettings::reorder_every); what is written per
  // particle is written in the built order through it.
  const std::vector<int>& original_index() const { return original_; }
  long reorders() const { return reorders_; }
  // The particles in the order the engine was built with, for what is written or kept per
  // particle (frames, CSVs, a stage's carried state, a control point): particles() itself until
  // the first reorder, then a copy formed at most once a step.
  const Particles<D>& particles_as_built() const;
  // The engine keeps its particles in the built order from now on: for a caller that keeps its
  // own per-particle state by index (the localisation monitor).
  void keep_order();
  // eps_hat of Eq 5.28 per soil particle at the last constitutive update, when the nonlocal
  // regularisation is on (else empty).
  const std::vector<double>& nonlocal_softening() const { return nonlocal_value_; }
  // Soil particles whose velocity is prescribed: it stays at the value they have when the run
  // starts (their acceleration is zeroed after every rate evaluation). The boundary area of the
  // thesis simple shear test moves this way (Eq 3.78).
  void hold_velocity(const std::vector<std::size_t>& particles) {
    keep_order();
    held_ = particles;
  }
  // Checkpoint of the whole dynamic state (particles, walls, integrator history, time, neighbour
  // lists), binary and bit for bit: an engine built from the same scene and restored continues
  // exactly as the saved one would have (sph/checkpoint.cpp).
  void save(std::ostream& out) const;
  void restore(std::istream& in);
  // Staggered seepage (terms/seepage.hpp, docs/sph.md): with a seepage stage attached, a step is
  // one hydraulic step of the stage at its own stability limit (the engine's time step becomes
  // that of the state at attachment) with the skeleton held, the seepage-only scheme of thesis
  // §6.4.1. The mechanical relaxation between hydraulic steps is not built yet.
  void attach_seepage(std::unique_ptr<terms::Seepage<D>> seepage);
  const terms::Seepage<D>* seepage() const { return seepage_.get(); }
  // The staggered hydro-mechanical scheme (sph/hydro_mechanics.cpp, docs/sph.md): the seepage
  // stage attached as above, and after a hydraulic step that moved some particle's suction by
  // `suction_change` since the last relaxation, each particle's Bishop pressure (Eq 6.11, for the
  // PorePressure term the scene composed) and suction (for the model's update) are taken from the
  // stage and the skeleton relaxed to equilibrium (relax). The first step always relaxes.
  void couple_seepage(std::unique_ptr<terms::Seepage<D>> seepage,
                      const terms::CouplingParameters& coupling);
  // The stage of a coupled engine, to change its held pressures (the rain starts after the
  // start's relaxation).
  terms::Seepage<D>* coupled_seepage() { return coupled_ ? seepage_.get() : nullptr; }
  // Relaxes now at the stage's suctions (what the first coupled step does when no relaxation
  // came before it): a scene relaxes the start this way before it changes the boundaries.
  void relax_to_stage();
  // Seepage during a dynamic run (the rain scenes' run-out, docs/sph.md "Seepage during the
  // run-out"): `stage` carries the liquid state on (set up or restored), every step is a
  // mechanical step at the step of Eq 3.34, and each time the mechanical time since the last
  // hydraulic step reaches the hydraulic step (the stage's stability limit, at most
  // `maximum_step` when it is above 0) the stage is linked again at the current positions and
  // neighbour lists, `boundary` sets its held particles (the rain on the current free surface),
  // it advances by that mechanical time, and each particle's Bishop pressure and suction are
  // taken from it for the following mechanical steps.
  using SeepageBoundary = std::function<void(terms::Seepage<D>&)>;
  // Of `coupling`, water_weight (each hydraulic step's liquid content weighed into the
  // particles' masses) and porosity_update (the skeleton's volume handed to the stage before each
  // hydraulic step) apply, as in the relaxations.
  void seep_during_dynamics(std::unique_ptr<terms::Seepage<D>> stage, double maximum_step,
                            SeepageBoundary boundary, const terms::CouplingParameters& coupling);
  // The hydraulic steps taken during the dynamic run, and the current one (s).
  long dynamic_hydraulic_steps() const { return dynamic_hydraulic_steps_; }
  double dynamic_hydraulic_step() const { return hydraulic_step_; }
  // Per soil particle: p^F of Eq 6.11 (the PorePressure term's; empty: dry) and the suction every
  // update of the particle's model sees (empty: each update sees 0).
  void set_pore_fluid_pressure(std::vector<double> pressure);
  void set_suction(std::vector<double> suction);
  const std::vector<double>& pore_fluid_pressure() const { return context_.pore_fluid_pressure; }
  const std::vector<double>& suction() const { return suction_; }
  // Damped leap-frog steps at the mechanical step (Eq 3.34), the engine's time held, until the
  // largest kinetic energy of a window of `minimum_steps` steps falls to `kinetic_energy_ratio`
  // of its peak in this relaxation, or `maximum_steps` were taken; true when it settled. The
  // damping is the ViscousDamping term's (the scene composes it and switches it on).
  bool relax(long minimum_steps, long maximum_steps, double kinetic_energy_ratio);
  struct RelaxationRecord {
    long relaxations = 0, steps = 0, unsettled = 0;
    double first_unsettled_time = -1.0;  // engine time of the first relaxation that did not settle
    bool last_settled = true;
    double last_kinetic_energy_ratio = 0.0;
  };
  const RelaxationRecord& relaxation() const { return relaxation_; }
  // The step of Eq 3.34 the mechanical steps take; time_step() unless a seepage stage is attached.
  double mechanical_time_step() const { return mechanical_step_; }

 private:
  Engine(const PhysicsSettings& settings, MaterialTable materials, Particles<D> particles,
         std::vector<Wall<D>> walls, std::unique_ptr<RateEvaluator<D>> rates);
  void check_materials() const;
  // Rates of the stage with these fields (terms/rate_passes.hpp).
  void rates(const Vec* position, const Vec* velocity, const double* density,
             const MaterialState* state);
  // The stress and internal variables after an increment dt of the current velocity gradient,
  // from `before`.
  void advance_state(const MaterialState* before, double dt, MaterialState* after);
  // The states the model updates from under the nonlocal regularisation.
  const MaterialState* nonlocal_start(const MaterialState* before);
  void leap_frog_step();
  // Whether this engine may reorder at all: leap-frog, no seepage stage, no nonlocal average and
  // no per-particle arrays handed in by a scene (held particles, pressures, suctions).
  bool can_reorder() const;
  // Puts the soil particles in the order of the search's last build and rebuilds its lists
  // from the reordered reference positions (what a restore from a checkpoint builds).
  void reorder_by_cell();
  void rk4_step();
  void move_walls(double dt);

  PhysicsSettings settings_;
  MaterialTable materials_;
  Kernel kernel_;
  Particles<D> particles_;
  std::vector<Wall<D>> walls_;
  NeighbourSearch<D> search_;
  std::unique_ptr<RateEvaluator<D>> evaluator_;
  RateContext<D> context_;
  double time_step_ = 0.0;
  double time_ = 0.0;
  long steps_ = 0;
  double internal_work_ = 0.0;
  bool any_interpolated_ = false;

  // Integrator storage.
  std::vector<MaterialState> state_scratch_;
  std::vector<long> failed_block_;  // per block of advance_state: a particle that did not converge
  // Each soil particle's region in its last update: the model tries that return first (an edge
  // particle skips the plane return it would reject). A hint only, never a change of result, so
  // it is neither checkpointed nor restored.
  std::vector<Region> previous_region_;
  std::vector<double> work_scratch_;  // each particle's stress work of the step, summed in order
  std::vector<Vec> last_acceleration_;
  std::vector<double> last_density_rate_;
  std::vector<Vector6> last_stress_increment_;
  std::vector<Vec> predicted_velocity_;
  std::vector<double> predicted_density_;
  std::vector<MaterialState> predicted_state_;
  std::vector<Vec> rk_position_, rk_sum_velocity_, rk_sum_acceleration_;
  std::vector<double> rk_sum_density_, rk_sum_internal_;
  std::vector<Vector6> rk_sum_stress_, rk_sum_strain_;
  bool first_step_ = true;
  std::vector<std::size_t> held_;
  std::vector<int> original_;  // per soil particle (original_index)
  long reorders_ = 0;
  bool order_kept_ = false;
  mutable Particles<D> as_built_;
  mutable bool as_built_current_ = false;
  bool rebuilt_ = false;  // the last rate evaluation rebuilt the pair lists
  std::unique_ptr<terms::Seepage<D>> seepage_;
  // The staggered coupling (hydro_mechanics.cpp).
  void hydro_mechanical_step();
  // The stage's Bishop pressure and suction handed to the mechanics, and with the water's
  // weight on, its liquid content to the particles' masses.
  void take_pressures_from_stage();
  // The water's weight: each soil particle's solid mass (its mass less rho_l times the stage's
  // liquid content when the stage is attached), and the masses of the stage's contents now, at
  // constant particle volume (mass and density scaled together).
  void weigh_solids();
  void weigh_liquid();
  std::vector<double> solid_mass_;  // empty: the particles keep their masses
  // The skeleton's volume handed to the stage (CouplingParameters::porosity_update): each soil
  // particle's volume m / rho and the stage's pore volume at the last handover, set from the
  // current state at attachment; hand_volumes_to_stage adds the skeleton's volume change since.
  void start_volume_handover();
  void hand_volumes_to_stage();
  std::vector<double> handed_volume_, handed_pore_volume_;
  // One mechanical step, and the hydraulic step when its time has come (seep_during_dynamics).
  void dynamic_seepage_step();
  double next_hydraulic_step();
  bool coupled_ = false;
  bool seeping_dynamics_ = false;
  double hydraulic_clock_ = 0.0;  // mechanical time since the last hydraulic step
  double hydraulic_step_ = 0.0;   // the next hydraulic step of a dynamic run
  double hydraulic_maximum_ = 0.0;
  long dynamic_hydraulic_steps_ = 0;
  SeepageBoundary seepage_boundary_;
  terms::CouplingParameters coupling_;
  std::vector<double> suction_;          // per soil particle, for the model updates
  std::vector<double> relaxed_suction_;  // the stage's suction at the last relaxation
  double mechanical_step_ = 0.0;
  double relaxation_clock_ = 0.0;  // hydraulic time of a relaxation beyond time_ (in a step)
  RelaxationRecord relaxation_;

  // The nonlocal softening variable (terms/nonlocal_strain.hpp), when it is on.
  std::unique_ptr<terms::NonlocalAverage<D>> nonlocal_;
  std::vector<Vec> nonlocal_position_;
  std::vector<double> nonlocal_volume_, nonlocal_local_, nonlocal_value_;
  std::vector<MaterialState> nonlocal_state_;
};

extern template class Engine<2>;
extern template class Engine<3>;

}  // namespace shearband::sph
