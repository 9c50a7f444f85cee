// What the scenes under gravity share (issue 17): the term list they compose, the engine built
// from a soil domain, and the energy budget whose growth the tests and the watchdog check.
#pragma once

#include <memory>
#include <vector>

#include "sph/engine.hpp"
#include "sph/scenes/soil_domain.hpp"
#include "sph/terms/wall_friction.hpp"

namespace shearband::sph::scenes {

// Gravity, damping for the quasi-static stages and the friction of frictional walls; Coulomb
// friction comes last so that its stick test sees every other body force.
using GravityTerms = TermList<terms::KernelCorrection, terms::Continuity, terms::ArtificialStress,
                              terms::ArtificialViscosity, terms::ViscousDamping, terms::Gravity,
                              terms::WallFriction>;

// Unsaturated soil (thesis chapter 6): the same terms with the pore fluid's share of the total
// stress (terms/pore_pressure.hpp) before every term that reads the stress.
using UnsaturatedGravityTerms =
    TermList<terms::KernelCorrection, terms::Continuity, terms::PorePressure,
             terms::ArtificialStress, terms::ArtificialViscosity, terms::ViscousDamping,
             terms::Gravity, terms::WallFriction>;

std::unique_ptr<Engine<2>> make_gravity_engine(const PhysicsSettings& settings, const Model& model,
                                               DomainParticles domain);
std::unique_ptr<Engine<2>> make_unsaturated_engine(const PhysicsSettings& settings,
                                                   MaterialTable materials, DomainParticles domain);
// With a material per index of Particles::material (the regions of a general scene).
std::unique_ptr<Engine<2>> make_gravity_engine(const PhysicsSettings& settings,
                                               MaterialTable materials, DomainParticles domain);

// Kinetic, gravitational potential (from y = 0) and the stress work done on the soil since the
// start (stored elastic energy plus plastic dissipation, Engine::internal_work). Without
// damping, their sum can only fall (artificial viscosity and friction dissipate).
struct EnergyBudget {
  double kinetic = 0.0, potential = 0.0, internal_work = 0.0;
  double total() const { return kinetic + potential + internal_work; }
};
EnergyBudget energy_budget(const Engine<2>& engine);

// The positions of the soil particles (the first soil_count).
std::vector<geometry::Point> soil_positions(const Particles<2>& particles);

}  // namespace shearband::sph::scenes
