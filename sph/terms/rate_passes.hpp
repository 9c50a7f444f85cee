// The rate evaluation of a composed term list: two pair passes over the neighbour lists (the
// kinematic pass: velocity gradient and every term's kinematic sums; the momentum pass: the pair
// bracket of Eq 3.14 with every term's share, turned into forces by the stress divergence's form)
// and the per-particle phases between and after them (term_base.hpp). Each hook of each term is
// called through a fold over the list, so the passes hold exactly the terms the scene composed.
//
// Both passes run in parallel without two threads ever writing to one particle: what belongs to
// a pair (kernel gradient, the momentum bracket and force) is computed once per pair into the
// pair cache, and each soil particle then gathers over its own pairs in pair order. That is the
// order in which a serial pass over the pair list adds to the particle, and a pair seen from its
// second particle has r and grad W negated, which changes no bit of the products: the sums are
// the same bits for any thread count and the same as the serial scatter over pairs.
#pragma once

#include <cmath>
#include <istream>
#include <memory>
#include <ostream>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sph/terms/stress_divergence.hpp"
#include "sph/terms/term_base.hpp"
#include "sph/terms/walls.hpp"

namespace shearband::sph {

// The interface the engine holds: one call per rate evaluation, not per pair.
template <int D>
class RateEvaluator {
 public:
  virtual ~RateEvaluator() = default;
  virtual void setup(RateContext<D>& context) = 0;
  virtual void evaluate(RateContext<D>& context) = 0;
  virtual void save(std::ostream& out) const = 0;
  virtual void restore(std::istream& in, std::size_t soil) = 0;
  // The soil particles were reordered: new index k holds old index order[k].
  virtual void permute(const std::vector<int>& order) = 0;
};

// The kernel W and its slope W'(r) / r (grad_i W_ij = slope (r_i - r_j)) in one inline
// evaluation, the pair loops' hot spot. The slope is formed from q directly (q / r = 1 / h):
// no division inside q < 1 (the cubic) or anywhere (Wendland), one outside it.
struct PairKernel {
  explicit PairKernel(const Kernel& kernel)
      : cubic(kernel.type == KernelType::cubic_spline),
        inverse_h(1.0 / kernel.h),
        alpha(cubic ? kernel.value(0.0) * 1.5 : kernel.value(0.0)),
        alpha_sixth(alpha / 6.0),
        slope_inner(alpha * inverse_h * inverse_h) {}
  void operator()(double r, double& value, double& slope) const {
    const double q = r * inverse_h;
    if (cubic) {
      if (q < 1.0) {
        value = alpha * (2.0 / 3.0 - q * q + 0.5 * q * q * q);
        slope = slope_inner * (1.5 * q - 2.0);
      } else {
        const double t = 2.0 - q;
        value = alpha_sixth * t * t * t;
        slope = outer_slope * t * t / r;
      }
    } else {
      const double t = 1.0 - 0.5 * q, t3 = t * t * t;
      value = alpha * t3 * t * (2.0 * q + 1.0);
      slope = -5.0 * slope_inner * t3;
    }
  }
#if defined(__SSE2__)
  // The kernels of two pairs at once, distance in each lane: on each lane the operations of
  // operator() in its order (so the same bits), with one square root and one division for both
  // pairs, the pair loop's costliest instructions. Both branches are formed; each lane keeps
  // its own.
  void operator()(__m128d distance, __m128d& value, __m128d& slope) const {
    const __m128d q = _mm_mul_pd(distance, _mm_set1_pd(inverse_h));
    auto select = [](__m128d mask, __m128d yes, __m128d no) {
      return _mm_or_pd(_mm_and_pd(mask, yes), _mm_andnot_pd(mask, no));
    };
    if (cubic) {
      const __m128d cube_half = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_set1_pd(0.5), q), q), q);
      const __m128d inner_value =
          _mm_mul_pd(_mm_set1_pd(alpha),
                     _mm_add_pd(_mm_sub_pd(_mm_set1_pd(2.0 / 3.0), _mm_mul_pd(q, q)), cube_half));
      const __m128d inner_slope = _mm_mul_pd(
          _mm_set1_pd(slope_inner), _mm_sub_pd(_mm_mul_pd(_mm_set1_pd(1.5), q), _mm_set1_pd(2.0)));
      const __m128d t = _mm_sub_pd(_mm_set1_pd(2.0), q);
      const __m128d outer_value =
          _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_set1_pd(alpha_sixth), t), t), t);
      const __m128d outer =
          _mm_div_pd(_mm_mul_pd(_mm_mul_pd(_mm_set1_pd(outer_slope), t), t), distance);
      const __m128d inside = _mm_cmplt_pd(q, _mm_set1_pd(1.0));
      value = select(inside, inner_value, outer_value);
      slope = select(inside, inner_slope, outer);
    } else {
      const __m128d t = _mm_sub_pd(_mm_set1_pd(1.0), _mm_mul_pd(_mm_set1_pd(0.5), q));
      const __m128d t3 = _mm_mul_pd(_mm_mul_pd(t, t), t);
      value = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(_mm_set1_pd(alpha), t3), t),
                         _mm_add_pd(_mm_mul_pd(_mm_set1_pd(2.0), q), _mm_set1_pd(1.0)));
      slope = _mm_mul_pd(_mm_set1_pd(-5.0 * slope_inner), t3);
    }
  }
#endif
  bool cubic;
  double inverse_h, alpha, alpha_sixth, slope_inner;
  double outer_slope = -0.5 * alpha * inverse_h;  // the cubic's slope outside q < 1, times r / t^2
};

template <int D, template <int> class... Terms>
class ComposedRates final : public RateEvaluator<D> {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  template <class Settings>
  explicit ComposedRates(const Settings& settings) : terms_(Terms<D>(settings)...) {}

  void setup(RateContext<D>& context) override {
    each([&](auto& term) { term.setup(context); });
  }

  void evaluate(RateContext<D>& context) override {
    context.volumes.resize(context.particles->size());  // formed in the kinematic pass
    context.stress_blocks.resize(context.soil);         // also
    each_active([&](auto& term) { term.begin(context); });
    kinematic_pass(context);
    each_active([&](auto& term) { term.after_kinematics(context); });
    each_active([&](auto& term) { term.before_momentum(context); });
    switch (context.form) {
      case DivergenceForm::particle:
        momentum_pass<DivergenceForm::particle>(context);
        break;
      case DivergenceForm::conservative:
        momentum_pass<DivergenceForm::conservative>(context);
        break;
      default:
        momentum_pass<DivergenceForm::plain>(context);
    }
    each_active([&](auto& term) { term.body_forces(context); });
  }

  void save(std::ostream& out) const override {
    std::apply([&](const auto&... term) { (term.save(out), ...); }, terms_);
  }
  void restore(std::istream& in, std::size_t soil) override {
    std::apply([&](auto&... term) { (term.restore(in, soil), ...); }, terms_);
  }
  void permute(const std::vector<int>& order) override {
    std::apply([&](auto&... term) { (term.permute(order), ...); }, terms_);
  }

 private:
  template <class F>
  void each(F&& f) {
    std::apply([&](auto&... term) { (f(term), ...); }, terms_);
  }
  template <class F>
  void each_active(F&& f) {
    std::apply([&](auto&... term) { ((term.active ? f(term) : void()), ...); }, terms_);
  }
  template <class F>
  void each_active(F&& f) const {
    std::apply([&](const auto&... term) { ((term.active ? f(term) : void()), ...); }, terms_);
  }
  // f(term, sums of the term) for every active term, with one particle's sums of a pass.
  template <class Sums, class F>
  void each_active_with(Sums& sums, F&& f) {
    each_active_with(sums, f, std::make_index_sequence<sizeof...(Terms)>{});
  }
  template <class Sums, class F, std::size_t... I>
  void each_active_with(Sums& sums, F& f, std::index_sequence<I...>) {
    ((std::get<I>(terms_).active ? f(std::get<I>(terms_), std::get<I>(sums)) : void()), ...);
  }
  using KinematicSums = std::tuple<typename Terms<D>::KinematicSums...>;
  using CorrectedSums = std::tuple<typename Terms<D>::CorrectedSums...>;

  void kinematic_pass(RateContext<D>& context);
  template <DivergenceForm Form>
  void momentum_pass(RateContext<D>& context);

  // The sums of the terms' corrected-pair hooks (conservative form), before the momentum pass's
  // pair loop, in its parallel region.
  void corrected_pass(RateContext<D>& context);
  // Whether a listed term has corrected sums, and whether one of them is on.
  static constexpr bool kCorrectedSums =
      (!std::is_empty_v<typename Terms<D>::CorrectedSums> || ...);
  bool wanted_corrected(const RateContext<D>& context, int self) const {
    return std::apply(
        [&](const auto&... term) {
          return ((term.active &&
                   !std::is_empty_v<typename std::decay_t<decltype(term)>::CorrectedSums> &&
                   term.wants_corrected(context, self)) ||
                  ...);
        },
        terms_);
  }
  bool any_active_corrected() const {
    return std::apply(
        [](const auto&... term) {
          return ((term.active &&
                   !std::is_empty_v<typename std::decay_t<decltype(term)>::CorrectedSums>) ||
                  ...);
        },
        terms_);
  }

  std::tuple<Terms<D>...> terms_;
  // The force of the momentum pass on the soil particle of each wall pair (the whole force),
  // and with the particle form, which corrects each side with its own L, the force on the
  // second particle of each soil pair. The force on the first (per unit mass of the second)
  // takes the pair's place in the context's pair cache.
  std::vector<Vec> wall_force_, second_force_;
};

template <int D, template <int> class... Terms>
void ComposedRates<D, Terms...>::kinematic_pass(RateContext<D>& context) {
  const auto& search = *context.search;
  const auto& soil_pairs = search.soil_pairs();
  const auto& wall_pairs = search.wall_pairs();
  const double support2 = context.kernel.support() * context.kernel.support();
  const PairKernel kernel(context.kernel);
  const Vec* position = context.position;
  const Vec* velocity = context.velocity;
  const double* volumes = context.volumes.data();
  const std::size_t offset = soil_pairs.size();
  context.pair_cache.resize(offset + wall_pairs.size());
  context.pair_beta.resize(wall_pairs.size());
  const long pair_count = static_cast<long>(context.pair_cache.size());
  const long count = static_cast<long>(context.particles->size());
  const double* mass = context.particles->mass.data();
  const double beta_max = context.beta_max;
  const long soil = static_cast<long>(context.soil);
  // One parallel region for the pass's loops; the pair kernels read neither the volumes nor the
  // stress blocks.
  SHEARBAND_PARALLEL {
    SHEARBAND_FOR_NOWAIT
    for (long i = 0; i < count; ++i) context.volumes[i] = mass[i] / context.density[i];
    SHEARBAND_FOR_NOWAIT
    for (long i = 0; i < soil; ++i) context.stress_blocks[i] = context.form_stress_block(i);
    // The kernel of every pair; W = 0 marks a pair outside the support (W > 0 inside it).
    auto distance2_of = [&](long p) {
      const auto& pair = p < long(offset) ? soil_pairs[p] : wall_pairs[p - offset];
      const Vec r = position[pair[0]] - position[pair[1]];
      return r.squaredNorm();
    };
#if defined(__SSE2__)
    // Two pairs an iteration (PairKernel's two-lane form); a lane outside the support is
    // cleared as the scalar loop clears it (the comparisons are false on NaN in the same way).
    const long twos = pair_count / 2;
    SHEARBAND_FOR_NOWAIT
    for (long k = 0; k < twos; ++k) {
      const long p = 2 * k;
      const __m128d distance2 = _mm_set_pd(distance2_of(p + 1), distance2_of(p));
      const __m128d kept = _mm_and_pd(_mm_cmpnge_pd(distance2, _mm_set1_pd(support2)),
                                      _mm_cmpneq_pd(distance2, _mm_setzero_pd()));
      __m128d value, slope;
      kernel(_mm_sqrt_pd(distance2), value, slope);
      alignas(16) double values[2], slopes[2];
      _mm_store_pd(values, _mm_and_pd(kept, value));
      _mm_store_pd(slopes, _mm_and_pd(kept, slope));
      context.set_pair_kernel(p, slopes[0], values[0]);
      context.set_pair_kernel(p + 1, slopes[1], values[1]);
    }
    const long first_single = 2 * twos;
#else
    const long first_single = 0;
#endif
    SHEARBAND_FOR
    for (long p = first_single; p < pair_count; ++p) {
      const double distance2 = distance2_of(p);
      if (distance2 >= support2 || distance2 == 0.0) {
        context.set_pair_kernel(p, 0.0, 0.0);
        continue;
      }
      double value, slope;
      kernel(std::sqrt(distance2), value, slope);
      context.set_pair_kernel(p, slope, value);
    }
    SHEARBAND_FOR
    for (long self = 0; self < soil; ++self) {
      Mat gradient = Mat::Zero();
      KinematicSums sums;
      const double volume_self = volumes[self];
      const int* others = search.others_begin(self);
      for (const int* entry = search.pairs_begin(self); entry != search.pairs_end(self);
           ++entry, ++others) {
        const int e = *entry;
        if (e < long(offset)) {
          const int p = e >= 0 ? e : ~e;
          if (context.pair_value(p) == 0.0) continue;
          const int other = *others;
          // Seen from the second particle r is negated exactly, and so is grad = slope r.
          const Vec r = position[self] - position[other];
          const Vec grad = context.pair_slope(p) * r;
          const double volume_other = volumes[other];
          const Mat outer = (velocity[other] - velocity[self]) * grad.transpose();
          gradient += volume_other * outer;
          const KinematicPair<D> pair{int(self),   int(other),   std::size_t(p),
                                      r,           grad,         context.pair_value(p),
                                      volume_self, volume_other, outer};
          each_active_with(sums,
                           [&](auto& term, auto& own) { term.kinematic_pair(context, pair, own); });
          continue;
        }
        const std::size_t p = e - offset;
        if (context.pair_value(e) == 0.0) {
          context.pair_beta[p] = 1.0;
          continue;
        }
        const int a = int(self), b = *others;
        const Wall<D>& wall = context.wall_of(b);
        const Vec r = position[a] - position[b];
        const Vec grad = context.pair_slope(e) * r;
        const double volume_b = volumes[b];
        Vec velocity_b;
        if (wall.interpolated) {
          context.pair_beta[p] = 1.0;
          velocity_b = context.boundary_velocity[b - soil];
        } else {
          const double beta = terms::wall_beta(wall, position[a], position[b], beta_max);
          context.pair_beta[p] = beta;
          const int image = context.particles->mirror[b];
          velocity_b = image >= 0 ? terms::ghost_velocity(wall, velocity[image])
                                  : terms::virtual_velocity(wall, velocity[a], beta);
        }
        const Mat outer = (velocity_b - velocity[a]) * grad.transpose();
        gradient += volume_b * outer;
        const KinematicWallPair<D> pair{a, b, p, r, grad, context.pair_value(e), volume_b, outer};
        each_active_with(
            sums, [&](auto& term, auto& own) { term.kinematic_wall_pair(context, pair, own); });
      }
      context.gradient[self] = gradient;
      // The hooks see a copy: were the sums' address to reach a hook the compiler does not
      // inline, they would be kept in memory through the pair loop above (a stalled load
      // and store at every pair).
      KinematicSums totals = sums;
      each_active_with(
          totals, [&](auto& term, auto& own) { term.store_kinematic(context, int(self), own); });
      each_active_with(
          totals, [&](auto& term, auto& own) { term.finish_kinematic(context, int(self), own); });
    }
  }
}

template <int D, template <int> class... Terms>
void ComposedRates<D, Terms...>::corrected_pass(RateContext<D>& context) {
  const auto& search = *context.search;
  const auto& soil_pairs = search.soil_pairs();
  const long offset = static_cast<long>(soil_pairs.size());
  const long soil = static_cast<long>(context.soil);
  SHEARBAND_FOR
  for (long self = 0; self < soil; ++self) {
    if (!wanted_corrected(context, int(self))) continue;
    CorrectedSums sums;
    const int* others = search.others_begin(self);
    for (const int* entry = search.pairs_begin(self); entry != search.pairs_end(self);
         ++entry, ++others) {
      const int e = *entry;
      if (e >= offset) {
        const int b = *others;
        const Vec corrected = context.correction[self] * context.pair_gradient(e, self, b);
        each_active_with(sums, [&](auto& term, auto& own) {
          term.corrected_wall_pair(context, self, b, corrected, own);
        });
        continue;
      }
      const int p = e >= 0 ? e : ~e;
      const int other = *others;
      const Vec corrected_other = context.correction[other] * context.pair_gradient(p, self, other);
      each_active_with(sums, [&](auto& term, auto& own) {
        term.corrected_pair(context, self, other, corrected_other, own);
      });
    }
    each_active_with(sums,
                     [&](auto& term, auto& own) { term.store_corrected(context, int(self), own); });
  }
}

template <int D, template <int> class... Terms>
template <DivergenceForm Form>
void ComposedRates<D, Terms...>::momentum_pass(RateContext<D>& context) {
  using Divergence = terms::StressDivergence<D, Form>;
  const auto& search = *context.search;
  const auto& soil_pairs = search.soil_pairs();
  const auto& wall_pairs = search.wall_pairs();
  const double* mass = context.particles->mass.data();
  const double* density = context.density;
  const long offset = static_cast<long>(soil_pairs.size());
  const long pair_count = offset + static_cast<long>(wall_pairs.size());
  wall_force_.resize(wall_pairs.size());
  if constexpr (Form == DivergenceForm::particle) second_force_.resize(offset);
  const long soil = static_cast<long>(context.soil);
  bool corrected = false;
  if constexpr (Form == DivergenceForm::conservative && kCorrectedSums) {
    corrected = any_active_corrected();
  }
  // One parallel region for the corrected sums, the pair forces and their gather; the wall pairs'
  // forces do not read the soil pairs'.
  SHEARBAND_PARALLEL {
    // The corrected sums read the soil pairs' kernels, which the pair loop below overwrites.
    if (corrected) corrected_pass(context);
    SHEARBAND_FOR_NOWAIT
    for (long p = 0; p < offset; ++p) {
      const int i = soil_pairs[p][0], j = soil_pairs[p][1];
      const Vec grad = context.pair_gradient(p, i, j);
      const MomentumPair<D> pair{i, j, std::size_t(p), grad};
      Mat bracket = Divergence::bracket(context, i, j);
      each_active([&](const auto& term) { term.bracket(context, pair, bracket); });
      Vec force;
      if constexpr (Form == DivergenceForm::particle) {
        force = bracket * (context.correction[i] * grad);
        second_force_[p] = bracket * (context.correction[j] * grad);
      } else if constexpr (Form == DivergenceForm::conservative) {
        const Vec corrected_i = context.correction[i] * grad,
                  corrected_j = context.correction[j] * grad;
        force = bracket * (0.5 * (corrected_i + corrected_j)) +
                (context.stress_block(i) * corrected_i + context.stress_block(j) * corrected_j) /
                    (density[i] * density[j]);
      } else {
        force = bracket * grad;
      }
      context.pair_cache[p] = force;  // the pair's kernel is not read after this
    }
    SHEARBAND_FOR
    for (long p = offset; p < pair_count; ++p) {
      const int a = wall_pairs[p - offset][0], b = wall_pairs[p - offset][1];
      const Vec grad = context.pair_gradient(p, a, b);
      const MomentumPair<D> pair{a, b, std::size_t(p), grad};
      Mat bracket = Divergence::wall_bracket(context, a, b);
      each_active([&](const auto& term) { term.wall_bracket(context, pair, bracket); });
      if constexpr (Form != DivergenceForm::plain) {
        const Vec corrected = context.correction[a] * grad;
        wall_force_[p - offset] = mass[b] * (bracket * corrected);
      } else {
        wall_force_[p - offset] = mass[b] * (bracket * grad);
      }
    }
    SHEARBAND_FOR
    for (long self = 0; self < soil; ++self) {
      Vec acceleration = Vec::Zero();
      const int* others = search.others_begin(self);
      for (const int* entry = search.pairs_begin(self); entry != search.pairs_end(self);
           ++entry, ++others) {
        const int e = *entry;
        if (e >= offset) {
          acceleration += wall_force_[e - offset];
          continue;
        }
        const bool first = e >= 0;
        const int p = first ? e : ~e;
        const int other = *others;
        if (first) {
          acceleration += mass[other] * context.pair_cache[p];
        } else if constexpr (Form == DivergenceForm::particle) {
          acceleration -= mass[other] * second_force_[p];
        } else {
          acceleration -= mass[other] * context.pair_cache[p];
        }
      }
      context.acceleration[self] = acceleration;
    }
  }
  // A wall's reaction sums over its pairs in pair order.
  for (auto& wall : *context.walls) wall.reaction.setZero();
  for (long p = offset; p < pair_count; ++p) {
    const int a = wall_pairs[p - offset][0], b = wall_pairs[p - offset][1];
    (*context.walls)[context.particles->wall[b]].reaction -= mass[a] * wall_force_[p - offset];
  }
}

}  // namespace shearband::sph
