// The pore fluid in the mixture's momentum balance (thesis Eqs 6.38 and 6.68) with Bishop's
// effective stress (Eqs 6.11-6.12, models/effective_stress.hpp): each soil particle's model
// integrates the skeleton's effective stress sigma', and the momentum equation sees the total
// stress sigma = sigma' - p^F I, p^F = S_r p_l + (1 - S_r) p_a, tension positive as every stress
// here (a suction, p_l < p_a, makes p^F negative and the skeleton's stress more compressive than
// the total one).
//
// The term turns the stress block of every particle into the total stress before the momentum
// pass, so the stress divergence (every form of stress_divergence.hpp), the walls' mirrored
// stresses and the artificial stress of the terms after it all act on sigma. Eq 6.68 as printed
// writes the fluid part as S_r^i sum m_j (p_l^j - p_l^i) / (rho_i rho_j) grad W_ij, a gradient of
// p_l weighted by the particle's own S_r: it drops the p_l grad S_r part of grad p^F (the
// "small gradients of S_r" of §6.3.3) and, being a difference, leaves a free surface under a
// pore pressure without the traction -p^F n the total stress must balance there. The total-stress
// form keeps both (an open slope face carries zero total traction, so a suction compresses its
// skeleton by S_r s, which is what holds an unsaturated face up) and reduces to Eq 6.68 inside a
// uniform saturation.
//
// The pressures come from RateContext::pore_fluid_pressure (one per soil particle, set by the
// engine's staggered coupling or by a scene); empty means dry (p^F = 0), which leaves every
// stress bit as it was. Composed only by the scenes of unsaturated soil.
#pragma once

#include <limits>

#include "config/config.hpp"
#include "sph/terms/term_base.hpp"

namespace shearband::sph::terms {

// The staggered scheme's keys ([hydraulics], docs/sph.md "The staggered scheme").
struct CouplingParameters {
  // A mechanical relaxation follows a hydraulic step once some particle's suction has moved this
  // far (Pa) since the last relaxation.
  double suction_change = 1.0e3;
  // A relaxation runs damped mechanical steps in windows of `minimum_steps` and stops when the
  // largest kinetic energy of a window has fallen to `kinetic_energy_ratio` of its peak in that
  // relaxation (settled), or after `maximum_steps` (not settled: the slope is moving).
  long minimum_steps = 500;
  long maximum_steps = 20000;
  double kinetic_energy_ratio = 1.0e-3;
  // The longest hydraulic step (s; 0: the stability limit of the start). The limit of a dry start
  // can be long (low permeability), and the suction is checked once per step.
  double time_step = 0.0;
  // The skeleton's compressibility in the flow's storage (HydraulicMaterial::
  // skeleton_compressibility): without it a saturated particle's storage is n / K_l and the
  // hydraulic step falls to milliseconds where water ponds (docs/validation.md, Rainfall slope).
  bool fixed_stress_storage = true;
  // The liquid's weight in the mixture: each soil particle's mass is its solid mass plus
  // rho_l times its liquid content, so the mixture density (1 - n) rho_s + n S_r rho_l of Eq 6.38
  // follows the wetting (the file's density is the mixture's at the initial state). false: the
  // particles keep the file's density whatever water they take in.
  bool water_weight = true;
  // The skeleton's volume handed to the flow (Eq 6.29 and the S_r div v_s of Eq 6.46): after
  // each relaxation, and before each hydraulic step of a dynamic run, every particle's pore
  // volume becomes the one its skeleton now has, less the change the fixed-stress storage has
  // already counted since the last handover (the split's second half, docs/sph.md). false: the
  // flow keeps the porosity of the start, as before 2026-12-22.
  bool porosity_update = true;
  static CouplingParameters read(ConfigSection& hydraulics) {
    CouplingParameters parameters;
    parameters.porosity_update =
        hydraulics.boolean_or("porosity_update", parameters.porosity_update);
    parameters.water_weight = hydraulics.boolean_or("water_weight", parameters.water_weight);
    parameters.fixed_stress_storage =
        hydraulics.boolean_or("fixed_stress_storage", parameters.fixed_stress_storage);
    parameters.time_step =
        hydraulics.number_or("time_step", parameters.time_step, Range::non_negative());
    parameters.suction_change = hydraulics.number_or("relaxation_suction_change",
                                                     parameters.suction_change, Range::positive());
    parameters.minimum_steps =
        hydraulics.integer_or("relaxation_minimum_steps", parameters.minimum_steps, 1, 100000000);
    parameters.maximum_steps =
        hydraulics.integer_or("relaxation_maximum_steps", parameters.maximum_steps, 1, 100000000);
    if (parameters.maximum_steps < parameters.minimum_steps) {
      hydraulics.fail("relaxation_maximum_steps", "expected at least relaxation_minimum_steps = " +
                                                      std::to_string(parameters.minimum_steps) +
                                                      ", found " +
                                                      std::to_string(parameters.maximum_steps));
    }
    parameters.kinetic_energy_ratio =
        hydraulics.number_or("relaxation_kinetic_energy_ratio", parameters.kinetic_energy_ratio,
                             Range{0.0, 1.0, false, false});
    return parameters;
  }
};

template <int D>
struct PorePressure : TermBase<D> {
  template <class Settings>
  explicit PorePressure(const Settings&) {}

  // The terms then read the total stress (RateContext::stress_block).
  void setup(RateContext<D>& context) { context.total_stress = true; }
};

}  // namespace shearband::sph::terms
