// Rate form of the Mohr-Coulomb family (Koiter's rule over the principal planes): continuum
// elastoplastic tangent (Eqs 5.38-5.39; at an edge or the apex the multi-surface form with every
// active plane), the stress and internal-variable rates for a given active set, and the choice
// of the loading set. Used by MohrCoulomb::continuum_tangent and the rate interface of the
// reference integrator, and by the substepping scheme.
#pragma once

#include "models/model.hpp"
#include "models/mohr_coulomb_surface.hpp"

namespace shearband {

// The surfaces of the rate form, in this order (bit i of an active set is surface i). Their
// values are in principal_plane units (the 1.5 factor of Eq 3.54 left out).
constexpr int kMohrCoulombSurfaces = 3;
// 0: main plane F(sigma_1, sigma_3); 1: F(sigma_1, sigma_2); 2: F(sigma_2, sigma_3).

void mohr_coulomb_surface_values(const MohrCoulombParameters& parameters,
                                 const MaterialState& state, double* values);
unsigned mohr_coulomb_loading_set(const MohrCoulombParameters& parameters,
                                  const MaterialState& state, const Vector6& strain_rate);
void mohr_coulomb_rates(const MohrCoulombParameters& parameters, const MaterialState& state,
                        const Vector6& strain_rate, unsigned active, Vector6& stress_rate,
                        double* internal_rate);
Matrix6 mohr_coulomb_continuum_tangent(const MohrCoulombParameters& parameters,
                                       const MaterialState& state);

// A surface counts as reached when F >= -kMohrCoulombActiveTolerance * (stress scale), the
// scale being max |sigma_a| + c cos(phi).
constexpr double kMohrCoulombActiveTolerance = 1e-8;
// The derivative of mohr_coulomb_rates with respect to the strain rate, at that strain rate and
// for that active set. With softening at an edge or the apex the rate form is positively
// homogeneous of degree one but not linear in the strain rate (the equivalent plastic strain
// rate is the norm of the combined flow), so this tangent depends on the direction; it always
// satisfies tangent * strain_rate = stress rate (Euler's theorem).
// As mohr_coulomb_loading_set for a state taken to be on the surface up to drift (substepping):
// the main plane counts as reached whatever its value, a side plane when within `tolerance`
// (relative to the stress scale, at least kMohrCoulombActiveTolerance) of it.
unsigned mohr_coulomb_loading_set_on_surface(const MohrCoulombParameters& parameters,
                                             const MaterialState& state, const Vector6& strain_rate,
                                             double tolerance);
// Moves a drifted state back to the surface (|F_0| <= tolerance * stress scale) by consistent
// corrections along the flow of the planes within tolerance of the main plane (Sloan, Abbo & Sheng
// 2001), or a normal projection when those do not reduce the drift. Returns false if 10 corrections
// did not do it. Side planes within max(tolerance, edge_tolerance) of the main plane are corrected
// with it, to zero within tolerance: a state integrated on an edge is put back on the edge.
bool mohr_coulomb_correct_drift(const MohrCoulombParameters& parameters, MaterialState& state,
                                double tolerance, double edge_tolerance = 0.0);
Matrix6 mohr_coulomb_rate_tangent(const MohrCoulombParameters& parameters,
                                  const MaterialState& state, const Vector6& strain_rate,
                                  unsigned active);

}  // namespace shearband

namespace shearband {
// The Koiter margins of an active set (Model::loading_margins): on a plane or an edge the plastic
// multipliers divided by |strain rate|; at the apex (0b111) the two inequalities of the apex's
// cone of flows on the plastic strain rate, divided by its largest principal value, in entries 0
// and 1, and 1 in entry 2. False when the set has no multipliers there.
bool mohr_coulomb_loading_margins(const MohrCoulombParameters& parameters,
                                  const MaterialState& state, const Vector6& strain_rate,
                                  unsigned active, double* margins);
}  // namespace shearband
