// The confining-stress boundary (Eq 4.8): a compression-positive pressure sigma_c acts on the
// specimen through the term (2 sigma_c / rho_i) L_i sum_j V_j grad W_ij added to the momentum
// equation, which is the unbalanced part of the stress sum at a truncated kernel. With the
// free-surface detector (Eqs 4.10-4.11) the term acts on the surface particles and within their
// kernel support only; the magnitude correction (Eqs 4.13-4.14) scales it back to its initial
// magnitude. The wall-pair share of the term is a force between the soil and the wall, so a
// platen's reaction holds it (the platen then reads the stress in excess of the confinement).
#pragma once

#include <algorithm>

#include "config/config.hpp"
#include "sph/binary_io.hpp"
#include "sph/terms/term_base.hpp"

namespace shearband::sph::terms {

struct ConfiningBoundaryParameters {
  bool enabled = false;
  double pressure = 0.0;             // sigma_c (Pa, compression positive)
  bool surface_detector = true;      // Eqs 4.10-4.11
  double surface_threshold = 0.0;    // 0: the thesis value of the dimension (thesis_threshold)
  bool magnitude_correction = true;  // Eq 4.13

  static double thesis_threshold(int dimension) { return dimension == 2 ? 0.55 : 0.70; }
  double threshold(int dimension) const {
    return surface_threshold > 0.0 ? surface_threshold : thesis_threshold(dimension);
  }
  // The pressure and the switch come from the scene's loading, the rest from [sph].
  static ConfiningBoundaryParameters read(ConfigSection& sph, int dimension) {
    ConfiningBoundaryParameters parameters;
    parameters.surface_detector = sph.boolean_or("surface_detector", parameters.surface_detector);
    parameters.surface_threshold =
        sph.number_or("surface_threshold", thesis_threshold(dimension), Range::open(0.0, 1.0));
    parameters.magnitude_correction =
        sph.boolean_or("magnitude_correction", parameters.magnitude_correction);
    return parameters;
  }
};

template <int D>
struct ConfiningBoundary : TermBase<D> {
  using Vec = typename TermBase<D>::Vec;
  using Mat = typename TermBase<D>::Mat;
  // The largest factor l^0 / l^n of Eq 4.13 applied with the free-surface detector.
  static constexpr double kMaximumMagnitudeFactor = 2.0;

  template <class Settings>
  explicit ConfiningBoundary(const Settings& settings) : parameters_(settings.confinement) {
    this->active = parameters_.enabled;
  }

  void setup(RateContext<D>& context) {
    if (!this->active) return;
    const std::size_t soil = context.soil;
    truncation_.assign(soil, Vec::Zero());
    context.surface_index.assign(soil, 0.0);
    reference_.assign(soil, -1.0);
  }
  // sum V_j grad W_ij, and the surface index f_i of Eq 4.11. Eq 4.11 sums over the neighbours
  // j of i, not i itself: on a lattice with h = 1.2 dx the sum is then 0.68 (2D) and 0.82 (3D)
  // inside and 0.47 / 0.61 on a flat surface, which the thresholds of Eq 4.10 (0.55 / 0.70)
  // separate; with the self term (0.32 / 0.18) every particle would exceed them.
  struct KinematicSums {
    Vec truncation = Vec::Zero();
    double surface_index = 0.0;
  };
  // sum V_j L_j grad W_ij (conservative form).
  struct CorrectedSums {
    Vec partner = Vec::Zero();
  };

  void begin(RateContext<D>& context) {
    if (context.form == DivergenceForm::conservative) partner_.resize(context.soil);
  }
  void kinematic_pair(const RateContext<D>&, const KinematicPair<D>& pair,
                      KinematicSums& sums) const {
    sums.truncation += pair.volume_other * pair.grad;
    sums.surface_index += pair.volume_other * pair.value;
  }
  void kinematic_wall_pair(const RateContext<D>&, const KinematicWallPair<D>& pair,
                           KinematicSums& sums) const {
    sums.truncation += pair.volume_b * pair.grad;
    sums.surface_index += pair.volume_b * pair.value;
  }
  void store_kinematic(RateContext<D>& context, int self, const KinematicSums& sums) {
    truncation_[self] = sums.truncation;
    context.surface_index[self] = sums.surface_index;
  }
  // corrected_other = L_other grad_self W.
  void corrected_pair(const RateContext<D>& context, int, int other, const Vec& corrected_other,
                      CorrectedSums& sums) const {
    sums.partner += context.volumes[other] * corrected_other;
  }
  void corrected_wall_pair(const RateContext<D>& context, int, int b, const Vec& corrected_a,
                           CorrectedSums& sums) const {
    sums.partner += context.volumes[b] * corrected_a;
  }
  void store_corrected(RateContext<D>&, int self, const CorrectedSums& sums) {
    partner_[self] = sums.partner;
  }
  // Whether the particle's sum V_j L_j grad W_ij is read this evaluation: off the detector's
  // zone only for its l^0 of Eq 4.14 (the first evaluation) and a wall's reading (a particle
  // with wall pairs, which come last in its list).
  bool wants_corrected(const RateContext<D>& context, int self) const {
    if (!parameters_.surface_detector || reference_[self] < 0.0 || zone_[self] != 0) return true;
    const auto& search = *context.search;
    const int* end = search.pairs_end(self);
    return end != search.pairs_begin(self) &&
           end[-1] >= static_cast<int>(search.soil_pairs().size());
  }
  // The zone reads the pair kernels, which the momentum pass overwrites.
  void before_momentum(RateContext<D>& context) {
    if (parameters_.surface_detector) mark_surface_zone(context, parameters_.threshold(D));
  }
  void body_forces(RateContext<D>& context);

  void save(std::ostream& out) const { binary::put_vector(out, reference_); }
  // An inactive term saved no |l^0|.
  void restore(std::istream& in, std::size_t soil) {
    binary::get_vector(in, reference_, this->active ? soil : 0);
  }
  void permute(const std::vector<int>& order) {
    if (reference_.size() < order.size()) return;
    const std::vector<double> old = reference_;
    for (std::size_t k = 0; k < order.size(); ++k) reference_[k] = old[order[k]];
  }

 private:
  void mark_surface_zone(const RateContext<D>& context, double threshold);

  ConfiningBoundaryParameters parameters_;
  std::vector<Vec> truncation_;    // sum V_j grad W_ij (the term before scaling)
  std::vector<Vec> partner_;       // sum V_j L_j grad W_ij (conservative form)
  std::vector<double> reference_;  // |l^0| of Eq 4.14
  std::vector<double> reading_;    // l^0 / l^n of Eq 4.13 everywhere (wall readings)
  // With the free-surface detector: 2 on a surface particle (Eq 4.10), 1 within the kernel
  // support of one, 0 elsewhere (no confining term).
  std::vector<unsigned char> zone_;
};

template <int D>
void ConfiningBoundary<D>::body_forces(RateContext<D>& context) {
  const std::size_t soil = context.soil;
  const DivergenceForm form = context.form;
  const double pressure = parameters_.pressure;
  const double scale = 2.0 * pressure / (context.reference_density * context.kernel.h);
  const bool detector = parameters_.surface_detector;
  const bool magnitude = parameters_.magnitude_correction;
  context.confining_factor.assign(soil, 0.0);
  reading_.assign(soil, 1.0);
  SHEARBAND_PARALLEL_FOR
  for (std::size_t i = 0; i < soil; ++i) {
    if (form == DivergenceForm::conservative && !wants_corrected(context, int(i))) continue;
    // The same gradient as the momentum equation, so that the confining term and the isotropic
    // part -sigma_c I of the stress cancel exactly inside the specimen.
    const Vec sum = form == DivergenceForm::particle ? Vec(context.correction[i] * truncation_[i])
                    : form == DivergenceForm::conservative
                        ? Vec(0.5 * (context.correction[i] * truncation_[i] + partner_[i]))
                        : truncation_[i];
    Vec term = (2.0 * pressure / context.density[i]) * sum;
    const double length = term.norm();
    if (reference_[i] < 0.0) reference_[i] = length;
    double factor = 1.0;
    if (magnitude && reference_[i] > 0.05 * scale && length > 0.0) {
      factor = reference_[i] / length;
      // With the detector, Eq 4.13 restores the term of a particle on the free surface (Eq
      // 4.10) that particle separation has weakened: it acts on surface particles only and
      // neither weakens a term nor more than doubles it. Measured in the free-cap biaxial test
      // (dx = 2 mm, docs/validation.md): a particle that was on the surface at the start and is
      // later covered by the soil had its small term scaled up 8.8 times to a full surface
      // force, and surface particles at the concave step where a band leaves the side had
      // theirs scaled down to 0.4-0.6 of what equilibrium needs; both shot particles out.
      if (detector) {
        factor = zone_[i] == 2 ? std::clamp(factor, 1.0, kMaximumMagnitudeFactor) : 1.0;
      }
    }
    reading_[i] = factor;
    if (detector && zone_[i] == 0) continue;
    context.confining_factor[i] = factor;
    context.acceleration[i] += factor * term;
  }
  // The share of the term that comes from wall neighbours is a force between the soil particle
  // and the wall. It cancels the isotropic part -sigma_c I of the stress pair force exactly, and
  // the wall then measures the stress in excess of the confinement: on a platen, the deviator q
  // times the area, as the ram of a triaxial cell does, whatever the platen's overhang. Where
  // the detector left the term off (a particle on the platen face, whose support the platen
  // completes, so that its term is zero), the wall-pair share is still subtracted from the
  // reading: the reaction is then the total force less the confining pressure on the contact,
  // the cell-pressure correction of a ram reading.
  const auto& wall_pairs = context.search->wall_pairs();
  const std::size_t offset = context.search->soil_pairs().size();
  for (std::size_t p = 0; p < wall_pairs.size(); ++p) {
    const int a = wall_pairs[p][0], b = wall_pairs[p][1];
    const Vec grad = context.pair_gradient(offset + p, a, b);
    const Vec direction = form == DivergenceForm::plain ? grad : Vec(context.correction[a] * grad);
    const Vec force =
        reading_[a] * 2.0 * pressure / context.density[a] * context.volumes[b] * direction;
    (*context.walls)[context.particles->wall[b]].reaction -= context.mass(a) * force;
  }
}

template <int D>
void ConfiningBoundary<D>::mark_surface_zone(const RateContext<D>& context, double threshold) {
  // Eq 4.10 finds the particles on the free surface; the term of Eq 4.8 is kept on them and on
  // every particle within their kernel support ("on or close to the boundary", thesis §4.3.4).
  // A uniform stress -sigma_c I is in equilibrium only if each particle receives the share of
  // the confining force that its truncated stress sum leaves unbalanced, and that share is
  // spread over the kernel-thick layer under the surface: on a square lattice with h = 1.2 dx
  // and the conservative gradient it is +1.44, -0.38, -0.056, -0.002 (times sigma_c dx^(D-1))
  // on the first four layers, summing to the traction. Keeping only the first layer gives it
  // 1.44 times the traction (the disc's mean stress 40 % high); with the support band every
  // share but the fourth layer's (0.2 %) is kept.
  const long soil = static_cast<long>(context.soil);
  zone_.resize(soil);
  // A particle joins the zone when a soil neighbour within the support is on the surface: each
  // particle looks at its own pairs and the neighbours' surface index, so one parallel loop
  // marks both.
  const auto& search = *context.search;
  const auto& pairs = search.soil_pairs();
  const long offset = static_cast<long>(pairs.size());
  SHEARBAND_PARALLEL_FOR
  for (long i = 0; i < soil; ++i) {
    zone_[i] = context.surface_index[i] <= threshold ? 2 : 0;
    if (zone_[i] != 0) continue;
    for (const int* entry = search.pairs_begin(i); entry != search.pairs_end(i); ++entry) {
      const int e = *entry;
      if (e >= offset) continue;  // wall pairs
      const int p = e >= 0 ? e : ~e;
      if (context.pair_value(p) <= 0.0) continue;
      const int other = e >= 0 ? pairs[p][1] : pairs[p][0];
      if (context.surface_index[other] <= threshold) {
        zone_[i] = 1;
        break;
      }
    }
  }
}

}  // namespace shearband::sph::terms
