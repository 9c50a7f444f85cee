#include "sph/scenes/gravity_scene_support.hpp"

namespace shearband::sph::scenes {

std::unique_ptr<Engine<2>> make_gravity_engine(const PhysicsSettings& settings, const Model& model,
                                               DomainParticles domain) {
  return std::make_unique<Engine<2>>(settings, model, std::move(domain.particles),
                                     std::move(domain.walls), GravityTerms{});
}

std::unique_ptr<Engine<2>> make_gravity_engine(const PhysicsSettings& settings,
                                               MaterialTable materials, DomainParticles domain) {
  return std::make_unique<Engine<2>>(settings, std::move(materials), std::move(domain.particles),
                                     std::move(domain.walls), GravityTerms{});
}

std::unique_ptr<Engine<2>> make_unsaturated_engine(const PhysicsSettings& settings,
                                                   MaterialTable materials,
                                                   DomainParticles domain) {
  return std::make_unique<Engine<2>>(settings, std::move(materials), std::move(domain.particles),
                                     std::move(domain.walls), UnsaturatedGravityTerms{});
}

EnergyBudget energy_budget(const Engine<2>& engine) {
  const PhysicsSettings& settings = engine.settings();
  const double gravity = settings.gravity.enabled ? settings.gravity.acceleration : 0.0;
  EnergyBudget budget;
  budget.kinetic = engine.kinetic_energy();
  budget.potential = potential_energy(engine.particles(), gravity);
  budget.internal_work = engine.internal_work();
  return budget;
}

std::vector<geometry::Point> soil_positions(const Particles<2>& particles) {
  return {particles.position.begin(), particles.position.begin() + particles.soil_count};
}

}  // namespace shearband::sph::scenes
