// Monaghan's artificial viscosity (Eq 3.15): Pi_ij = (-alpha c phi_ij + beta phi_ij^2) / rho_ij
// for approaching pairs, phi_ij = h v_ij . r_ij / (r_ij^2 + 0.01 h^2), rho_ij the mean density;
// it enters the pair bracket of Eq 3.14 as -Pi_ij I.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "config/config.hpp"
#include "sph/terms/term_base.hpp"
#include "sph/terms/walls.hpp"

namespace shearband::sph::terms {

struct ArtificialViscosityParameters {
  bool enabled = true;
  double alpha = 0.1;  // alpha_Pi of Eq 3.15
  double beta = 0.1;   // beta_Pi of Eq 3.15
  static ArtificialViscosityParameters read(ConfigSection& sph) {
    ArtificialViscosityParameters parameters;
    parameters.enabled = sph.boolean_or("artificial_viscosity", parameters.enabled);
    parameters.alpha = sph.number_or("alpha", parameters.alpha, Range::non_negative());
    parameters.beta = sph.number_or("beta", parameters.beta, Range::non_negative());
    return parameters;
  }
};

template <int D>
struct ArtificialViscosity : TermBase<D> {
  using Vec = typename TermBase<D>::Vec;
  using Mat = typename TermBase<D>::Mat;

  template <class Settings>
  explicit ArtificialViscosity(const Settings& settings)
      : parameters_(settings.artificial_viscosity) {
    this->active = parameters_.enabled;
  }

  void bracket(const RateContext<D>& context, const MomentumPair<D>& pair, Mat& bracket) const {
    const int i = pair.i, j = pair.j;
    const Vec r = context.position[i] - context.position[j];
    // As a whole-matrix update the bracket stays in registers; subtracting from its diagonal
    // entries one by one stored it and read it back as a vector (a stalled store forwarding,
    // 40 % of the momentum pass). The off-diagonal entries lose 0 exactly: the same bits.
    bracket -= viscous(context, context.velocity[i] - context.velocity[j], r,
                       0.5 * (context.density[i] + context.density[j])) *
               Mat::Identity();
  }
  void wall_bracket(const RateContext<D>& context, const MomentumPair<D>& pair,
                    Mat& bracket) const {
    const int a = pair.i, b = pair.j;
    const Vec r = context.position[a] - context.position[b];
    const std::size_t wall_pair = pair.index - context.search->soil_pairs().size();
    const Vec dv = context.velocity[a] - partner_velocity(context, a, b, wall_pair);
    bracket -=
        viscous(context, dv, r, 0.5 * (context.density[a] + context.density[b])) * Mat::Identity();
  }

 private:
  // Formed for every pair and then kept or cleared by a mask: whether a pair approaches is a
  // coin toss in a flowing soil, and a branch on it was mispredicted at about half the pairs
  // (the compiler turns a conditional expression back into that branch). The value is the same
  // bits; a receding pair, or a NaN, gets what it got before (+0 and the value).
  double viscous(const RateContext<D>& context, const Vec& dv, const Vec& r,
                 double rho_mean) const {
    const double approach = dv.dot(r);
    const double h = context.kernel.h;
    const double phi = h * approach / (r.squaredNorm() + 0.01 * h * h);
    const double value =
        (-parameters_.alpha * context.sound_speed * phi + parameters_.beta * phi * phi) / rho_mean;
#if defined(__SSE2__)
    // The same mask in an SSE register: through an integer register it put two moves between
    // register files on the pair's chain from the divisions to the force.
    const __m128d receding = _mm_cmpnge_sd(_mm_set_sd(approach), _mm_setzero_pd());
    return _mm_cvtsd_f64(_mm_and_pd(receding, _mm_set_sd(value)));
#else
    std::uint64_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    bits &= std::uint64_t{0} - std::uint64_t(!(approach >= 0.0));
    double kept;
    std::memcpy(&kept, &bits, sizeof kept);
    return kept;
#endif
  }

  ArtificialViscosityParameters parameters_;
};

}  // namespace shearband::sph::terms
