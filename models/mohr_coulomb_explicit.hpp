// The two explicit Mohr-Coulomb schemes beside the implicit return mapping:
//  * thesis_explicit_update: the thesis scheme as written - forward Euler on the rate form
//    (Eqs 3.57-3.63, 3.89), the Chen-Mizuno Drucker-Prager substitution near the meridians
//    (Eqs 3.66-3.72), the tension-crack correction (Eqs 3.73-3.74) and scaling back to the
//    surface (Eqs 3.75-3.77);
//  * substepping_update: modified-Euler substepping with local error control and drift
//    correction (Sloan, Abbo & Sheng 2001).
#pragma once

#include "models/model.hpp"
#include "models/mohr_coulomb_surface.hpp"

namespace shearband {

// How thesis_explicit_update treats the edges and the apex of Mohr-Coulomb.
enum class CornerRule {
  chen_mizuno,  // the thesis: Drucker-Prager substitution within corner_tolerance (Eqs 3.66-3.72)
  koiter,       // Koiter's rule on the planes that meet there, from the rate form
};

struct ExplicitSchemeOptions {
  double corner_tolerance =
      1e-3;                 // |sin 3 theta| below which the Drucker-Prager substitution applies
  double tolerance = 1e-8;  // substepping local relative error tolerance
  CornerRule corner_rule = CornerRule::chen_mizuno;
};

UpdateReport thesis_explicit_update(const MohrCoulombParameters& parameters,
                                    const ExplicitSchemeOptions& options,
                                    const MaterialState& before, const Vector6& strain_increment,
                                    MaterialState& after);

UpdateReport substepping_update(const MohrCoulombParameters& parameters,
                                const ExplicitSchemeOptions& options, const MaterialState& before,
                                const Vector6& strain_increment, MaterialState& after);

}  // namespace shearband
