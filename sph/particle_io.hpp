// The particle arrays a restart needs (positions, velocities, displacements, masses, densities,
// material states, strains, material indices), written and read in one order: the engine's
// checkpoint (checkpoint.cpp), a scene that carries particles from one case to the next, and
// the engine's reorder by cell and built numbering (engine.cpp), which move them all.
#pragma once

#include "sph/binary_io.hpp"
#include "sph/particles.hpp"

namespace shearband::sph::binary {

// `count` (when given) is the number of particles the reader's scene has: another is refused.
template <class ParticleArrays, class Archive>
void particle_fields(ParticleArrays& particles, Archive& archive,
                     unsigned long long count = ~0ULL) {
  archive(particles.position, count);
  archive(particles.velocity, count);
  archive(particles.displacement, count);
  archive(particles.mass, count);
  archive(particles.density, count);
  archive(particles.state, count);
  archive(particles.strain, count);
  archive(particles.material, count);
}

}  // namespace shearband::sph::binary
