// Engine checkpoints (engine.hpp, save/restore): every array the next step reads, written as raw
// doubles so that a restored run continues bit for bit. Rates that a step recomputes before use
// (pair caches, gradients) are not saved; the leap-frog history (the last accelerations, density
// rates and stress increments) and the neighbour lists' reference positions are.
#include <istream>
#include <ostream>

#include "sph/engine.hpp"
#include "sph/particle_io.hpp"

namespace shearband::sph {

namespace {
// "SHBNDSP4": the fourth layout, whose seepage stage ends with its skeleton reference (empty
// unless it follows its skeleton, terms/seepage.hpp).
constexpr unsigned long long kEngineMagic = 0x5348424e44535034ULL;
// "SHBNDSP3", with the particles' original indices after the material indices (a reordered
// engine saves its particles in their current order), and its stage without the reference.
constexpr unsigned long long kEngineMagicThree = 0x5348424e44535033ULL;
// "SHBNDSP2", the layout before: read as a run that never reordered.
constexpr unsigned long long kEngineMagicBefore = 0x5348424e44535032ULL;

template <class WallState, class Archive>
void wall_fields(WallState& wall, Archive& archive) {
  archive(wall.velocity);
  archive(wall.plane);
  archive(wall.mass);
  archive(wall.reaction);
}

template <class RelaxationState, class Archive>
void relaxation_fields(RelaxationState& relaxation, Archive& archive) {
  archive(relaxation.relaxations);
  archive(relaxation.steps);
  archive(relaxation.unsettled);
  archive(relaxation.first_unsettled_time);
  archive(relaxation.last_settled);
  archive(relaxation.last_kinetic_energy_ratio);
}
}  // namespace

template <int D>
void Engine<D>::save(std::ostream& out) const {
  using namespace binary;
  Writer writer(out);
  put(out, kEngineMagic);
  put(out, D);
  put(out, time_);
  put(out, time_step_);
  put(out, steps_);
  put(out, internal_work_);
  put(out, first_step_);
  particle_fields(particles_, writer);
  put_vector(out, original_);
  put(out, reorders_);
  put(out, static_cast<unsigned long long>(walls_.size()));
  for (const Wall<D>& wall : walls_) wall_fields(wall, writer);
  put_vector(out, last_acceleration_);
  put_vector(out, last_density_rate_);
  put_vector(out, last_stress_increment_);
  evaluator_->save(out);  // the terms' own state (the confining term's |l^0|)
  put_vector(out, held_);
  put_vector(out, search_.reference());
  put(out, search_.rebuilds());
  if (seepage_) seepage_->save(out);  // the scene attaches it again before a restore
  if (coupled_) {                     // the staggered scheme's state (hydro_mechanics.cpp)
    put_vector(out, context_.pore_fluid_pressure);
    put_vector(out, suction_);
    put_vector(out, relaxed_suction_);
    relaxation_fields(relaxation_, writer);
  }
  // The volume handover's records, only with it on (a reader's scene has the same
  // [hydraulics] porosity_update), so that a run without it keeps the layout before the key.
  if ((coupled_ || seeping_dynamics_) && coupling_.porosity_update) {
    put_vector(out, handed_volume_);
    put_vector(out, handed_pore_volume_);
  }
  if (seeping_dynamics_) {  // seepage during a dynamic run (hydro_mechanics.cpp)
    put_vector(out, seepage_->held());
    put_vector(out, context_.pore_fluid_pressure);
    put_vector(out, suction_);
    put(out, hydraulic_clock_);
    put(out, hydraulic_step_);
    put(out, dynamic_hydraulic_steps_);
  }

  if (nonlocal_) {  // the nonlocal average's own pairs (the scene's fingerprint has the mode)
    put_vector(out, nonlocal_->search().reference());
    put(out, nonlocal_->search().rebuilds());
  }
}

template <int D>
void Engine<D>::restore(std::istream& in) {
  using namespace binary;
  Reader reader(in);
  unsigned long long magic = 0;
  get(in, magic);
  int dimension = 0;
  get(in, dimension);
  const bool before = magic == kEngineMagicBefore;
  const bool without_reference = before || magic == kEngineMagicThree;
  if ((magic != kEngineMagic && !without_reference) || dimension != D) {
    throw InputError("checkpoint: not an SPH engine checkpoint of dimension " + std::to_string(D));
  }
  get(in, time_);
  get(in, time_step_);
  get(in, steps_);
  get(in, internal_work_);
  get(in, first_step_);
  const unsigned long long count = particles_.size(), soil = particles_.soil_count;
  particle_fields(particles_, reader, count);
  check_materials();  // a checkpoint of another material table is refused
  for (std::size_t b = soil; b < count; ++b) {
    int& image = particles_.mirror[b];
    if (image >= 0) image = original_[image];  // to the built numbering
  }
  if (before) {
    for (std::size_t k = 0; k < soil; ++k) original_[k] = static_cast<int>(k);
    reorders_ = 0;
  } else {
    get_vector(in, original_, soil);
    get(in, reorders_);
  }
  as_built_current_ = false;
  // The ghosts' mirror indices, in the built numbering now, to the saved order (a reordered
  // run's).
  std::vector<int> slot(soil);
  for (std::size_t k = 0; k < soil; ++k) {
    if (original_[k] < 0 || original_[k] >= static_cast<int>(soil)) {
      throw InputError("checkpoint: a particle's original index is out of range");
    }
    slot[original_[k]] = static_cast<int>(k);
  }
  for (std::size_t b = soil; b < count; ++b) {
    int& image = particles_.mirror[b];
    if (image >= 0) image = slot[image];
  }
  unsigned long long walls = 0;
  get(in, walls);
  if (walls != walls_.size()) throw InputError("checkpoint: the scene has another set of walls");
  for (Wall<D>& wall : walls_) wall_fields(wall, reader);
  get_vector(in, last_acceleration_, soil);
  get_vector(in, last_density_rate_, soil);
  get_vector(in, last_stress_increment_, soil);
  evaluator_->restore(in, soil);
  get_vector(in, held_);
  std::vector<Vec> reference;
  get_vector(in, reference);
  long rebuilds = 0;
  get(in, rebuilds);
  search_.restore(reference, particles_.soil_count, rebuilds);
  if (seepage_) seepage_->restore(in, !without_reference);
  if (coupled_) {
    get_vector(in, context_.pore_fluid_pressure);
    get_vector(in, suction_);
    get_vector(in, relaxed_suction_);
    relaxation_fields(relaxation_, reader);
  }
  if ((coupled_ || seeping_dynamics_) && coupling_.porosity_update) {
    get_vector(in, handed_volume_, soil);
    get_vector(in, handed_pore_volume_, soil);
  }
  if (seeping_dynamics_) {
    std::vector<double> held;
    get_vector(in, held, soil);
    seepage_->restore_held(std::move(held));
    get_vector(in, context_.pore_fluid_pressure, soil);
    get_vector(in, suction_, soil);
    get(in, hydraulic_clock_);
    get(in, hydraulic_step_);
    get(in, dynamic_hydraulic_steps_);
  }

  if (nonlocal_) {
    std::vector<Vec> nonlocal_reference;
    get_vector(in, nonlocal_reference);
    get(in, rebuilds);
    nonlocal_->restore(nonlocal_reference, rebuilds);
  }
}

template void Engine<2>::save(std::ostream&) const;
template void Engine<3>::save(std::ostream&) const;
template void Engine<2>::restore(std::istream&);
template void Engine<3>::restore(std::istream&);

}  // namespace shearband::sph
