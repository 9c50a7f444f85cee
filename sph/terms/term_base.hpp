// The hooks of a physics term. A term derives from TermBase and hides the hooks it needs; the
// composed rate evaluation (rate_passes.hpp) calls every hook of every term of its list, so a
// hook a term does not define compiles to nothing and a term that is not in the list is not
// there at all. `active` is the term's own switch from the scene file: a composed term that is
// switched off is skipped by one predicted branch per pair.
//
// The phases of one rate evaluation, in order:
//   begin                  clear the term's sums
//   kinematic_pair         soil-soil pair of the kinematic pass, once from each of its
//                          particles; add to the particle's KinematicSums (loops over
//                          particles run in parallel, each over its own pairs in pair order)
//   kinematic_wall_pair    soil-wall pair of the kinematic pass
//   store_kinematic        the particle's pairs are done: keep its sums (the velocity gradient
//                          of the particle is in context.gradient by then)
//   finish_kinematic       after every term's store_kinematic of the particle (its L_i is in
//                          context.correction by then): per-particle results of the sums
//   after_kinematics       per particle, after the kinematic pass
//   before_momentum        per particle, from the stress (artificial stress R_i)
//   bracket                add to the pair bracket of Eq 3.14 (soil-soil)
//   wall_bracket           add to the pair bracket of a soil-wall pair
//   corrected_pair         with the conservative form: L_other grad_self W, once from each
//                          particle of a pair; add to the particle's CorrectedSums
//   corrected_wall_pair    the same for a soil-wall pair
//   store_corrected        the particle's pairs are done: keep its sums (the pass skips a
//                          particle whose sums no term wants_corrected)
// A pass keeps each particle's sums in a local (a term's KinematicSums and CorrectedSums, empty
// by default) while it gathers, so that they stay in registers rather than going through the
// term's arrays at every pair; the additions and their order are those of a sum in an array.
//   body_forces            per particle, after the pair forces (confinement, damping, gravity)
#pragma once

#include <istream>
#include <ostream>

#include "sph/parallel.hpp"
#include "sph/terms/rate_context.hpp"

namespace shearband::sph::terms {

template <int D>
struct TermBase {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  bool active = true;

  // A term's sums; the sum hooks below take the deriving term's own.
  struct KinematicSums {};
  struct CorrectedSums {};

  void setup(RateContext<D>&) {}
  void begin(RateContext<D>&) {}
  template <class Sums>
  void kinematic_pair(const RateContext<D>&, const KinematicPair<D>&, Sums&) const {}
  template <class Sums>
  void kinematic_wall_pair(const RateContext<D>&, const KinematicWallPair<D>&, Sums&) const {}
  template <class Sums>
  void store_kinematic(RateContext<D>&, int, const Sums&) {}
  template <class Sums>
  void finish_kinematic(RateContext<D>&, int, const Sums&) {}
  void after_kinematics(RateContext<D>&) {}
  void before_momentum(RateContext<D>&) {}
  void bracket(const RateContext<D>&, const MomentumPair<D>&, Mat&) const {}
  void wall_bracket(const RateContext<D>&, const MomentumPair<D>&, Mat&) const {}
  template <class Sums>
  void corrected_pair(const RateContext<D>&, int, int, const Vec&, Sums&) const {}
  template <class Sums>
  void corrected_wall_pair(const RateContext<D>&, int, int, const Vec&, Sums&) const {}
  template <class Sums>
  void store_corrected(RateContext<D>&, int, const Sums&) {}
  // Whether the term reads this particle's corrected sums this evaluation.
  bool wants_corrected(const RateContext<D>&, int) const { return true; }
  void body_forces(RateContext<D>&) {}
  // State that a restored run needs (checkpoints).
  void save(std::ostream&) const {}
  void restore(std::istream&, std::size_t) {}
  // The soil particles were reordered (new index k holds old index order[k]): the state above
  // that is kept per particle follows them.
  void permute(const std::vector<int>&) {}
};

}  // namespace shearband::sph::terms
