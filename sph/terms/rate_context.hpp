// What the physics terms of one rate evaluation read and write: the fields of the stage being
// evaluated, the particle arrays, the neighbour pairs with their cached kernel values, and the
// per-particle results every term shares (velocity gradient, acceleration, density rate). A term
// keeps the arrays only it needs (the correction moment, the confining term's sums) to itself.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "models/model.hpp"
#include "sph/kernels.hpp"
#include "sph/neighbours.hpp"
#include "sph/particles.hpp"

namespace shearband::sph {

// How the momentum equation uses the kernel gradient (terms/stress_divergence.hpp).
enum class DivergenceForm { plain = 0, particle = 1, conservative = 2 };

template <int D>
struct RateContext {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  // The stage being evaluated (leap-frog predictor or RK4 stage).
  const Vec* position = nullptr;
  const Vec* velocity = nullptr;
  const double* density = nullptr;
  const MaterialState* state = nullptr;

  // Fixed for the run.
  const Particles<D>* particles = nullptr;
  std::vector<Wall<D>>* walls = nullptr;
  const NeighbourSearch<D>* search = nullptr;
  Kernel kernel;
  double spacing = 0.0;
  double reference_density = 0.0;
  double sound_speed = 0.0;
  double young = 0.0;
  double beta_max = 0.0;   // Eq 3.25, from WallParameters
  double time_step = 0.0;  // Eq 3.34, the engine's
  std::size_t soil = 0;

  // The gradient form of this evaluation: the stress divergence's form when the kernel
  // correction is on, plain otherwise.
  DivergenceForm form = DivergenceForm::plain;
  bool corrected = false;  // `correction` holds L_i of Eq 3.23 (identity otherwise)

  // Per pair, in the order of the search's lists (soil pairs, then wall pairs).
  // The pair cache, the largest array of a run: (W'(r_ij) / r_ij, W_ij) of every pair from the
  // kinematic pass on (grad_i W_ij = W'/r (r_i - r_j) is rebuilt where it is used, with r of
  // this stage: the same bits as storing it). The momentum pass's pair loop replaces a soil
  // pair's entry by the pair's force once it has read the kernel; wall pairs keep theirs.
  std::vector<Vec> pair_cache;
  std::vector<double> pair_beta;  // Eq 3.25 of each wall pair

  // Per particle, soil and wall: m_i / rho_i of the stage, computed once per evaluation (the
  // pair loops would otherwise divide once per pair and side).
  std::vector<double> volumes;

  // Per soil particle.
  std::vector<Vec> acceleration;
  std::vector<double> density_rate;
  std::vector<Mat> gradient;    // velocity gradient dv_a/dr_b (Eq 3.64)
  std::vector<Mat> correction;  // L_i of Eq 3.23
  // Diagnostics the engine shows: the surface index f_i of Eq 4.11 and the factor l^0 / l^n of
  // Eq 4.13 the confining term was applied with (0 where it was off); empty without the term.
  std::vector<double> surface_index;
  std::vector<double> confining_factor;
  // Pore-fluid pressure p^F of Eq 6.11 per soil particle (terms/pore_pressure.hpp); empty: dry.
  // The stress the terms read is the total stress sigma' - p^F I (Eq 6.12) only when the
  // PorePressure term is composed.
  std::vector<double> pore_fluid_pressure;
  bool total_stress = false;

  // Per wall particle (index minus soil): interpolation particles' stress and velocity (Eq 3.29).
  std::vector<Mat> boundary_stress;
  std::vector<Vec> boundary_velocity;

  // Per soil particle: the in-plane (2D) or full (3D) stress block that the momentum equation
  // and the terms read, formed once an evaluation (form_stress_blocks, at the start of the
  // kinematic pass) from the stage's state. Formed at each pair instead it cost two divisions
  // by sqrt 2 and a read of the particle's whole state (80 B) on each side of every pair.
  std::vector<Mat> stress_blocks;

  Mat stress_block(std::size_t i) const { return stress_blocks[i]; }
  Mat form_stress_block(std::size_t i) const {
    Mat block = tensor_from_mandel(state[i].stress).template topLeftCorner<D, D>();
    if (total_stress && !pore_fluid_pressure.empty()) {
      block.diagonal().array() -= pore_fluid_pressure[i];  // Eq 6.12: sigma = sigma' - p^F
    }
    return block;
  }
  double mass(std::size_t i) const { return particles->mass[i]; }
  double volume(std::size_t i) const { return particles->mass[i] / density[i]; }
  const Wall<D>& wall_of(std::size_t b) const { return (*walls)[particles->wall[b]]; }
  // grad_first W of pair p (in the combined list) whose particles are first and second.
  Vec pair_gradient(std::size_t p, int first, int second) const {
    return pair_slope(p) * (position[first] - position[second]);
  }
  double pair_slope(std::size_t p) const { return pair_cache[p](0); }
  double pair_value(std::size_t p) const { return pair_cache[p](1); }
  void set_pair_kernel(std::size_t p, double slope, double value) {
    pair_cache[p].setZero();
    pair_cache[p](0) = slope;
    pair_cache[p](1) = value;
  }
};

// One soil-soil pair of the kinematic pass, seen from one of its particles: the pass gathers
// over each particle's own pairs (so threads never write to the same particle), and a term adds
// the pair's share to `self` only. r = r_self - r_other, grad = grad_self W, and the outer
// product (v_other - v_self) (x) grad that the velocity gradient and the continuity equation
// share. Seen from the other particle, r and grad change sign and the products are the same bits.
template <int D>
struct KinematicPair {
  int self, other;
  std::size_t index;  // in the soil-pair list
  const Eigen::Matrix<double, D, 1>& r;
  const Eigen::Matrix<double, D, 1>& grad;
  double value;
  double volume_self, volume_other;
  const Eigen::Matrix<double, D, D>& outer;
};

// One soil-wall pair of the kinematic pass (a soil, b wall); `outer` uses the wall particle's
// velocity of Eqs 3.24-3.29.
template <int D>
struct KinematicWallPair {
  int a, b;
  std::size_t index;  // in the wall-pair list
  const Eigen::Matrix<double, D, 1>& r;
  const Eigen::Matrix<double, D, 1>& grad;
  double value;
  double volume_b;
  const Eigen::Matrix<double, D, D>& outer;
};

// One pair of the momentum pass; `index` is in the combined pair cache (soil pairs, then walls).
template <int D>
struct MomentumPair {
  int i, j;
  std::size_t index;
  const Eigen::Matrix<double, D, 1>& grad;
};

}  // namespace shearband::sph
