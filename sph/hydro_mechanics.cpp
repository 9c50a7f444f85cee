// The staggered hydro-mechanical scheme of the engine (engine.hpp, couple_seepage; docs/sph.md
// "The staggered scheme"): hydraulic steps at their own stability limit with the skeleton held,
// and a damped mechanical relaxation to equilibrium whenever the suction has moved enough for the
// Bishop stress (Eqs 6.11-6.12) and the suction-dependent strength (Eqs 6.69-6.72) to matter.
#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "models/effective_stress.hpp"
#include "sph/engine.hpp"

namespace shearband::sph {

template <int D>
void Engine<D>::set_pore_fluid_pressure(std::vector<double> pressure) {
  keep_order();
  if (!pressure.empty() && pressure.size() != particles_.soil_count) {
    throw InputError("sph: expected a pore-fluid pressure for each of the " +
                     std::to_string(particles_.soil_count) + " soil particles, found " +
                     std::to_string(pressure.size()));
  }
  context_.pore_fluid_pressure = std::move(pressure);
}

template <int D>
void Engine<D>::set_suction(std::vector<double> suction) {
  keep_order();
  if (!suction.empty() && suction.size() != particles_.soil_count) {
    throw InputError("sph: expected a suction for each of the " +
                     std::to_string(particles_.soil_count) + " soil particles, found " +
                     std::to_string(suction.size()));
  }
  suction_ = std::move(suction);
}

template <int D>
bool Engine<D>::relax(long minimum_steps, long maximum_steps, double kinetic_energy_ratio) {
  // Judged on windows of `minimum_steps`: the kinetic energy of a ringing skeleton passes through
  // zero twice a period, so a single step's value could call an oscillation settled.
  double peak = 0.0, window = 0.0;
  long taken = 0;
  bool settled = false;
  while (taken < maximum_steps) {
    leap_frog_step();
    ++taken;
    const double energy = kinetic_energy();
    peak = std::max(peak, energy);
    window = std::max(window, energy);
    if (taken % minimum_steps == 0) {
      relaxation_.last_kinetic_energy_ratio = peak > 0.0 ? window / peak : 0.0;
      if (window <= kinetic_energy_ratio * peak) {
        settled = true;
        break;
      }
      window = 0.0;
    }
  }
  relaxation_.relaxations += 1;
  relaxation_.steps += taken;
  relaxation_.last_settled = settled;
  if (!settled) {
    relaxation_.unsettled += 1;
    if (relaxation_.first_unsettled_time < 0.0) {
      relaxation_.first_unsettled_time = time_ + relaxation_clock_;
    }
  }
  return settled;
}

template <int D>
void Engine<D>::couple_seepage(std::unique_ptr<terms::Seepage<D>> seepage,
                               const terms::CouplingParameters& coupling) {
  keep_order();
  if (settings_.integrator != Integrator::leap_frog) {
    throw InputError(
        "sph: the staggered hydro-mechanical scheme relaxes with leap-frog steps: "
        "expected [sph] integrator = \"leap-frog\", found \"rk4\"");
  }
  attach_seepage(std::move(seepage));
  if (coupling.time_step > 0.0) time_step_ = std::min(time_step_, coupling.time_step);
  coupling_ = coupling;
  coupled_ = true;
  // The handover first: a stage that starts to follow its skeleton takes its contents again.
  if (coupling.porosity_update) start_volume_handover();
  if (coupling.water_weight) weigh_solids();
}

template <int D>
void Engine<D>::start_volume_handover() {
  if (!(seepage_->material().skeleton_compressibility > 0.0)) {
    throw InputError(
        "sph: [hydraulics] porosity_update needs the fixed-stress storage (a skeleton "
        "compressibility above 0, fixed_stress_storage = true): without it the handover is the "
        "drained split, which a saturated particle makes unstable");
  }
  seepage_->follow_skeleton();
  const std::size_t soil = particles_.soil_count;
  handed_volume_.resize(soil);
  handed_pore_volume_.resize(soil);
  for (std::size_t i = 0; i < soil; ++i) {
    handed_volume_[i] = particles_.mass[i] / particles_.density[i];
    handed_pore_volume_[i] = seepage_->pore_volume(i);
  }
}

template <int D>
void Engine<D>::hand_volumes_to_stage() {
  // Between handovers the stage's storage has moved each pore volume with the pressure (the
  // fixed-stress term, skeleton_pore_factor); the skeleton did what equilibrium asked. The pore
  // volume handed over is the one handed last plus the skeleton's own change since (the grains
  // are incompressible, so every change of V is a change of the pores): it replaces the
  // storage's estimate instead of adding to it. The record is that volume, not the stage's
  // afterwards, whose pressure (and so its estimate) has moved with the change; the next
  // handover replaces that estimate too.
  terms::Seepage<D>& stage = *seepage_;
  for (std::size_t i = 0; i < handed_volume_.size(); ++i) {
    const double volume = particles_.mass[i] / particles_.density[i];
    const double pore_volume = handed_pore_volume_[i] + (volume - handed_volume_[i]);
    stage.set_pore_volume(i, pore_volume);
    handed_volume_[i] = volume;
    handed_pore_volume_[i] = pore_volume;
  }
}

template <int D>
void Engine<D>::take_pressures_from_stage() {
  const terms::Seepage<D>& stage = *seepage_;
  const std::size_t soil = particles_.soil_count;
  context_.pore_fluid_pressure.resize(soil);
  suction_.resize(soil);
  for (std::size_t i = 0; i < soil; ++i) {  // the particle's own p_a (flowing air)
    context_.pore_fluid_pressure[i] = shearband::pore_fluid_pressure(
        stage.saturation()[i], stage.pressure()[i], stage.air_pressure()[i]);
    suction_[i] = stage.suction(i);
  }
  if (!solid_mass_.empty()) weigh_liquid();
}

template <int D>
void Engine<D>::weigh_solids() {
  const terms::Seepage<D>& stage = *seepage_;
  const double liquid_density = stage.material().liquid_density;
  solid_mass_.resize(particles_.soil_count);
  for (std::size_t i = 0; i < solid_mass_.size(); ++i) {
    solid_mass_[i] = particles_.mass[i] - liquid_density * stage.content()[i];
    if (!(solid_mass_[i] > 0.0)) {
      throw InputError("sph: [hydraulics] water_weight: soil particle " + std::to_string(i) +
                       " holds more water (" + std::to_string(liquid_density * stage.content()[i]) +
                       " kg) than its mass of the file's density (" +
                       std::to_string(particles_.mass[i]) +
                       " kg): expected [material] density to be the mixture's at the start, "
                       "above porosity * S_r * liquid_density");
    }
  }
}

template <int D>
void Engine<D>::weigh_liquid() {
  const terms::Seepage<D>& stage = *seepage_;
  const double liquid_density = stage.material().liquid_density;
  for (std::size_t i = 0; i < solid_mass_.size(); ++i) {
    const double mass = solid_mass_[i] + liquid_density * stage.content()[i];
    particles_.density[i] *= mass / particles_.mass[i];
    particles_.mass[i] = mass;
  }
}

template <int D>
void Engine<D>::relax_to_stage() {
  if (!coupled_) throw InputError("sph: relax_to_stage needs a coupled seepage stage");
  take_pressures_from_stage();
  relaxed_suction_ = suction_;
  relax(coupling_.minimum_steps, coupling_.maximum_steps, coupling_.kinetic_energy_ratio);
  if (coupling_.porosity_update) {
    hand_volumes_to_stage();
    // The pressures the handover moved, for the outputs and a run-out that starts here; the
    // suction of the relaxation stays the trigger's reference, so the handover's change counts
    // towards the next relaxation.
    take_pressures_from_stage();
  }
}

template <int D>
void Engine<D>::seep_during_dynamics(std::unique_ptr<terms::Seepage<D>> stage, double maximum_step,
                                     SeepageBoundary boundary,
                                     const terms::CouplingParameters& coupling) {
  keep_order();
  if (settings_.integrator != Integrator::leap_frog || coupled_) {
    throw InputError("sph: seepage during a dynamic run needs an uncoupled leap-frog engine");
  }
  search_.update(particles_.position, particles_.soil_count);
  stage->relink(particles_, walls_, search_, kernel_);
  if (boundary) boundary(*stage);
  seepage_ = std::move(stage);
  coupling_ = coupling;
  if (coupling.porosity_update) start_volume_handover();
  if (coupling.water_weight) weigh_solids();
  seepage_boundary_ = std::move(boundary);
  hydraulic_maximum_ = maximum_step;
  hydraulic_step_ = next_hydraulic_step();
  hydraulic_clock_ = 0.0;
  seeping_dynamics_ = true;
}

template <int D>
double Engine<D>::next_hydraulic_step() {
  const double limit = seepage_->stable_time_step();
  if (!std::isfinite(limit)) {
    throw NumericalError(
        "sph: seepage: no free soil particle has a neighbour to exchange water with");
  }
  return hydraulic_maximum_ > 0.0 ? std::min(limit, hydraulic_maximum_) : limit;
}

template <int D>
void Engine<D>::dynamic_seepage_step() {
  leap_frog_step();
  hydraulic_clock_ += mechanical_step_;
  if (hydraulic_clock_ < hydraulic_step_) return;
  // The flow over the mechanical time just taken, on the skeleton where it is now (the lists are
  // those of the last mechanical step, brought up to date if a particle has left their skin).
  search_.update(particles_.position, particles_.soil_count);
  seepage_->relink(particles_, walls_, search_, kernel_);
  if (coupling_.porosity_update) hand_volumes_to_stage();
  if (seepage_boundary_) seepage_boundary_(*seepage_);
  seepage_->advance(hydraulic_clock_);
  hydraulic_clock_ = 0.0;
  ++dynamic_hydraulic_steps_;
  hydraulic_step_ = next_hydraulic_step();
  take_pressures_from_stage();
}

template <int D>
void Engine<D>::hydro_mechanical_step() {
  // A relaxation that did not settle is the failure: the rain stops there, and the run-out is a
  // dynamic run of its own (docs/sph.md), so the remaining steps leave the state as it is.
  if (relaxation_.unsettled > 0) return;
  // The first step starts with the skeleton in equilibrium under the initial suction.
  if (relaxed_suction_.empty()) relax_to_stage();
  seepage_->advance(time_step_);
  relaxation_clock_ = time_step_;  // a relaxation now belongs to the end of this hydraulic step
  double change = 0.0;
  for (std::size_t i = 0; i < relaxed_suction_.size(); ++i) {
    change = std::max(change, std::abs(seepage_->suction(i) - relaxed_suction_[i]));
  }
  if (change >= coupling_.suction_change) relax_to_stage();
  relaxation_clock_ = 0.0;
}

template void Engine<2>::set_pore_fluid_pressure(std::vector<double>);
template void Engine<3>::set_pore_fluid_pressure(std::vector<double>);
template void Engine<2>::set_suction(std::vector<double>);
template void Engine<3>::set_suction(std::vector<double>);
template bool Engine<2>::relax(long, long, double);
template bool Engine<3>::relax(long, long, double);
template void Engine<2>::couple_seepage(std::unique_ptr<terms::Seepage<2>>,
                                        const terms::CouplingParameters&);
template void Engine<3>::couple_seepage(std::unique_ptr<terms::Seepage<3>>,
                                        const terms::CouplingParameters&);
template void Engine<2>::relax_to_stage();
template void Engine<3>::relax_to_stage();
template void Engine<2>::seep_during_dynamics(std::unique_ptr<terms::Seepage<2>>, double,
                                              SeepageBoundary, const terms::CouplingParameters&);
template void Engine<3>::seep_during_dynamics(std::unique_ptr<terms::Seepage<3>>, double,
                                              SeepageBoundary, const terms::CouplingParameters&);
template void Engine<2>::start_volume_handover();
template void Engine<3>::start_volume_handover();
template void Engine<2>::hand_volumes_to_stage();
template void Engine<3>::hand_volumes_to_stage();
template void Engine<2>::weigh_solids();
template void Engine<3>::weigh_solids();
template void Engine<2>::weigh_liquid();
template void Engine<3>::weigh_liquid();
template void Engine<2>::take_pressures_from_stage();
template void Engine<3>::take_pressures_from_stage();
template double Engine<2>::next_hydraulic_step();
template double Engine<3>::next_hydraulic_step();
template void Engine<2>::dynamic_seepage_step();
template void Engine<3>::dynamic_seepage_step();
template void Engine<2>::hydro_mechanical_step();
template void Engine<3>::hydro_mechanical_step();

}  // namespace shearband::sph
