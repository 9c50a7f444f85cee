// The SPH engine (engine.hpp): time integration, the constitutive update of every particle once
// per stage, wall motion; the rates come from the composed terms (terms/rate_passes.hpp).
#include "sph/engine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.hpp"
#include "sph/parallel.hpp"
#include "sph/particle_io.hpp"

namespace shearband::sph {

namespace {
// Strain increment of a velocity gradient over dt as a Mandel vector; in 2D the out-of-plane
// components are zero (plane strain).
template <int D>
Vector6 strain_increment(const Eigen::Matrix<double, D, D>& gradient, double dt) {
  const Eigen::Matrix<double, D, D> rate = 0.5 * (gradient + gradient.transpose());  // Eq 3.64
  // The Mandel weights applied entry by entry (mandel_from_components' products: a weight of 1
  // changes no bit); through Eigen's comma initialiser of the weights this was 3 % of a step.
  constexpr double kSqrt2 = 1.41421356237309504880;
  Vector6 increment = Vector6::Zero();
  increment(0) = rate(0, 0) * dt;
  increment(1) = rate(1, 1) * dt;
  increment(5) = rate(0, 1) * dt * kSqrt2;
  if constexpr (D == 3) {
    increment(2) = rate(2, 2) * dt;
    increment(3) = rate(1, 2) * dt * kSqrt2;
    increment(4) = rate(0, 2) * dt * kSqrt2;
  }
  return increment;
}

// Jaumann terms of Eq 3.63 over dt: (omega sigma - sigma omega) dt with the spin of Eq 3.65.
template <int D>
Vector6 jaumann_increment(const Eigen::Matrix<double, D, D>& gradient, const Vector6& stress,
                          double dt) {
  Matrix3 spin = Matrix3::Zero();
  spin.topLeftCorner<D, D>() = 0.5 * (gradient - gradient.transpose());
  const Matrix3 sigma = tensor_from_mandel(stress);
  return mandel_from_tensor((spin * sigma - sigma * spin) * dt);
}

}  // namespace

template <int D>
void Particles<D>::add(const Vec& where, double particle_mass, double particle_density,
                       const Vector6& stress, int wall_index, int mirror_of) {
  if (wall_index < 0 && soil_count != position.size()) {
    throw InputError("sph: soil particles must be added before wall particles");
  }
  position.push_back(where);
  velocity.push_back(Vec::Zero());
  displacement.push_back(Vec::Zero());
  mass.push_back(particle_mass);
  density.push_back(particle_density);
  MaterialState initial;
  initial.stress = stress;
  state.push_back(initial);
  strain.push_back(Vector6::Zero());
  wall.push_back(wall_index);
  mirror.push_back(wall_index < 0 ? -1 : mirror_of);
  material.push_back(0);
  if (wall_index < 0) ++soil_count;
}

template <int D>
void Particles<D>::shrink() {
  position.shrink_to_fit();
  velocity.shrink_to_fit();
  displacement.shrink_to_fit();
  mass.shrink_to_fit();
  density.shrink_to_fit();
  state.shrink_to_fit();
  strain.shrink_to_fit();
  wall.shrink_to_fit();
  mirror.shrink_to_fit();
  material.shrink_to_fit();
}

template <int D>
Engine<D>::Engine(const PhysicsSettings& settings, const Model& model, Particles<D> particles,
                  std::vector<Wall<D>> walls)
    : Engine(settings, MaterialTable(model, settings.density), std::move(particles),
             std::move(walls), terms::EveryTerm{}) {}

template <int D>
Engine<D>::Engine(const PhysicsSettings& settings, MaterialTable materials, Particles<D> particles,
                  std::vector<Wall<D>> walls)
    : Engine(settings, std::move(materials), std::move(particles), std::move(walls),
             terms::EveryTerm{}) {}

template <int D>
void Engine<D>::check_materials() const {
  if (materials_.empty()) throw InputError("sph: an engine needs at least one material");
  if (particles_.material.size() != particles_.size()) {
    throw InputError("sph: expected a material index for each of the " +
                     std::to_string(particles_.size()) + " particles, found " +
                     std::to_string(particles_.material.size()));
  }
  for (std::size_t i = 0; i < particles_.soil_count; ++i) {
    const int index = particles_.material[i];
    if (index < 0 || index >= materials_.size()) {
      throw InputError("sph: particle " + std::to_string(i) +
                       ": expected a material index in [0, " +
                       std::to_string(materials_.size() - 1) + "], found " + std::to_string(index));
    }
  }
}

template <int D>
Engine<D>::Engine(const PhysicsSettings& settings, MaterialTable materials, Particles<D> particles,
                  std::vector<Wall<D>> walls, std::unique_ptr<RateEvaluator<D>> rates)
    : settings_(settings),
      materials_(std::move(materials)),
      particles_(std::move(particles)),
      walls_(std::move(walls)),
      evaluator_(std::move(rates)) {
  check_materials();
  particles_.shrink();
  kernel_ = Kernel{settings_.kernel, D, settings_.smoothing_ratio * settings_.spacing};
  search_.configure(kernel_.support(), 0.3 * kernel_.h);
  search_.keep_cell_order(settings_.reorder_every > 0);
  const double sound_speed = materials_.largest_sound_speed();
  time_step_ = settings_.courant * kernel_.h / sound_speed;  // Eq 3.34
  mechanical_step_ = time_step_;
  // Wall particles carry their wall's velocity; their mass and density never change.
  for (std::size_t i = particles_.soil_count; i < particles_.size(); ++i) {
    particles_.velocity[i] = walls_.at(particles_.wall[i]).velocity;
  }
  const std::size_t soil = particles_.soil_count;
  RateContext<D>& context = context_;
  context.particles = &particles_;
  context.walls = &walls_;
  context.search = &search_;
  context.kernel = kernel_;
  context.spacing = settings_.spacing;
  context.reference_density = settings_.density;
  context.sound_speed = sound_speed;
  context.young = materials_.largest_young();
  context.beta_max = settings_.walls.beta_max;
  context.time_step = time_step_;
  context.soil = soil;
  context.acceleration.assign(soil, Vec::Zero());
  context.density_rate.assign(soil, 0.0);
  context.gradient.assign(soil, Mat::Zero());
  context.correction.assign(soil, Mat::Identity());
  for (const auto& wall : walls_) any_interpolated_ = any_interpolated_ || wall.interpolated;
  // Only interpolation particles (Eq 3.29) read these.
  const std::size_t interpolated = any_interpolated_ ? particles_.size() - soil : 0;
  context.boundary_stress.assign(interpolated, Mat::Zero());
  context.boundary_velocity.assign(interpolated, Vec::Zero());
  evaluator_->setup(context);
  context.form = context.corrected ? settings_.stress_divergence.form : DivergenceForm::plain;
  // Leap-frog updates into predicted_state_, which the rates have read by then.
  if (settings_.integrator == Integrator::rk4) state_scratch_.resize(soil);
  last_acceleration_.assign(soil, Vec::Zero());
  last_density_rate_.assign(soil, 0.0);
  last_stress_increment_.assign(soil, Vector6::Zero());
  predicted_velocity_ = particles_.velocity;
  predicted_density_ = particles_.density;
  predicted_state_.assign(particles_.state.begin(), particles_.state.begin() + soil);
  original_.resize(soil);
  for (std::size_t i = 0; i < soil; ++i) original_[i] = static_cast<int>(i);
  if (settings_.regularisation.mode == terms::RegularisationMode::nonlocal) {
    nonlocal_ = std::make_unique<terms::NonlocalAverage<D>>(
        settings_.regularisation.length, settings_.regularisation.factor, settings_.spacing);
  }
}

template <int D>
void Engine<D>::rates(const Vec* position, const Vec* velocity, const double* density,
                      const MaterialState* state) {
  rebuilt_ = search_.update(particles_.position, particles_.soil_count);
  context_.position = position;
  context_.velocity = velocity;
  context_.density = density;
  context_.state = state;
  if (any_interpolated_) terms::interpolate_boundary(context_);
  evaluator_->evaluate(context_);
  for (std::size_t i : held_) context_.acceleration[i].setZero();  // prescribed velocities
}

template <int D>
void Engine<D>::evaluate_rates() {
  terms::place_ghosts(particles_, walls_, particles_.position.data());
  rates(particles_.position.data(), particles_.velocity.data(), particles_.density.data(),
        particles_.state.data());
}

template <int D>
void Engine<D>::advance_state(const MaterialState* before, double dt, MaterialState* after) {
  const long soil = static_cast<long>(particles_.soil_count);
  StepContext context;
  context.time_increment = dt;
  const MaterialState* start = before;
  if (nonlocal_) start = nonlocal_start(before);
  // One model call per block of particles (each particle's update is independent of the others).
  // The increments and reports live in the block (the increments are rebuilt from the gradient
  // where the step needs them again); a block keeps its first particle that did not converge.
  constexpr long kBlock = 32;
  const long blocks = (soil + kBlock - 1) / kBlock;
  failed_block_.assign(blocks, -1);
  previous_region_.resize(soil, Region::elastic);
  SHEARBAND_PARALLEL_FOR_BLOCKS
  for (long block = 0; block < blocks; ++block) {
    const long begin = block * kBlock, end = std::min(soil, begin + kBlock);
    Vector6 increments[kBlock];
    UpdateReport reports[kBlock];
    for (long i = begin; i < end; ++i) {
      increments[i - begin] = strain_increment<D>(context_.gradient[i], dt);
    }
    const int* material = particles_.material.data();
    const bool own_suction = !suction_.empty();  // one update per particle, at its suction
    for (long run = begin; run < end;) {
      long next = run + 1;
      while (!own_suction && next < end && material[next] == material[run]) ++next;
      StepContext local = context;
      if (own_suction) local.suction = suction_[run];
      materials_.model(material[run])
          .update_many(next - run, start + run, increments + (run - begin), local, after + run,
                       reports + (run - begin), previous_region_.data() + run);
      run = next;
    }
    for (long i = end - 1; i >= begin; --i) {
      if (!reports[i - begin].converged) failed_block_[block] = i;
      previous_region_[i] = reports[i - begin].region;
    }
    if (nonlocal_) {
      for (long i = begin; i < end; ++i) {
        after[i].internal[0] =
            before[i].internal[0] + (after[i].internal[0] - start[i].internal[0]);
      }
    }
    for (long i = begin; i < end; ++i) {
      after[i].stress += jaumann_increment<D>(context_.gradient[i], before[i].stress, dt);
    }
  }
  for (const long i : failed_block_) {
    if (i >= 0) {
      std::ostringstream message;
      message << "sph: the " << materials_.model(particles_.material[i]).name()
              << " update of particle " << original_[i] << " (material " << particles_.material[i]
              << ") did not converge at step " << steps_ << " (t = " << time_ << " s)";
      throw NumericalError(message.str());
    }
  }
}

template <int D>
const MaterialState* Engine<D>::nonlocal_start(const MaterialState* before) {
  // The update starts from eps_hat (Eq 5.28) in place of the local eps_p_eq.
  const std::size_t soil = particles_.soil_count;
  nonlocal_position_.assign(particles_.position.begin(), particles_.position.begin() + soil);
  nonlocal_volume_.resize(soil);
  nonlocal_local_.resize(soil);
  nonlocal_value_.resize(soil);
  for (std::size_t i = 0; i < soil; ++i) {
    nonlocal_volume_[i] = particles_.mass[i] / particles_.density[i];
    nonlocal_local_[i] = before[i].internal[0];
  }
  nonlocal_->over_nonlocal(nonlocal_position_, nonlocal_volume_.data(), nonlocal_local_.data(),
                           nonlocal_value_.data());
  nonlocal_state_.assign(before, before + soil);
  for (std::size_t i = 0; i < soil; ++i) nonlocal_state_[i].internal[0] = nonlocal_value_[i];
  return nonlocal_state_.data();
}

template <int D>
void Engine<D>::move_walls(double dt) {
  for (auto& wall : walls_) {
    if (wall.free_tangential && wall.mass > 0.0) {
      for (int axis = 0; axis < D; ++axis) {
        if (axis != wall.axis) wall.velocity[axis] += dt * wall.reaction[axis] / wall.mass;
      }
    }
    wall.plane += dt * wall.velocity[wall.axis];
  }
  for (std::size_t i = particles_.soil_count; i < particles_.size(); ++i) {
    const Vec& velocity = walls_[particles_.wall[i]].velocity;
    particles_.velocity[i] = velocity;
    particles_.position[i] += dt * velocity;
    particles_.displacement[i] += dt * velocity;
  }
}

template <int D>
void Engine<D>::attach_seepage(std::unique_ptr<terms::Seepage<D>> seepage) {
  keep_order();
  search_.update(particles_.position, particles_.soil_count);
  seepage->setup(particles_, walls_, search_, kernel_);
  time_step_ = seepage->stable_time_step();
  if (!std::isfinite(time_step_)) {
    throw InputError("sph: seepage: no free soil particle has a neighbour to exchange water with");
  }
  seepage_ = std::move(seepage);
}

template <int D>
void Engine<D>::step() {
  if (seeping_dynamics_) {
    dynamic_seepage_step();
  } else if (coupled_) {
    hydro_mechanical_step();
  } else if (seepage_) {
    seepage_->advance(time_step_);
  } else if (settings_.integrator == Integrator::rk4) {
    rk4_step();
  } else {
    leap_frog_step();
  }
  ++steps_;
  time_ += time_step_;
  as_built_current_ = false;
}

namespace {
// array[k] = old[order[k]] over the first order.size() entries; the rest stay in place.
template <class T>
void permute(std::vector<T>& array, const std::vector<int>& order) {
  if (array.size() < order.size()) return;  // not formed yet
  std::vector<T> old(array.begin(), array.begin() + order.size());
  for (std::size_t k = 0; k < order.size(); ++k) array[k] = old[order[k]];
}

// The soil part of every particle array a restart carries (binary::particle_fields: one list of
// them for the checkpoint, a reorder and the built numbering).
template <int D>
void permute_particles(Particles<D>& particles, const std::vector<int>& order) {
  auto permuting = [&order](auto& array, unsigned long long) { permute(array, order); };
  binary::particle_fields(particles, permuting);
}
}  // namespace

template <int D>
const Particles<D>& Engine<D>::particles_as_built() const {
  if (reorders_ == 0) return particles_;
  if (as_built_current_) return as_built_;
  const std::size_t soil = particles_.soil_count;
  as_built_ = particles_;
  std::vector<int> current(soil);  // the index now of each built one
  for (std::size_t k = 0; k < soil; ++k) current[original_[k]] = static_cast<int>(k);
  permute_particles(as_built_, current);
  for (std::size_t b = soil; b < particles_.size(); ++b) {
    int& image = as_built_.mirror[b];
    if (image >= 0) image = original_[image];
  }
  as_built_current_ = true;
  return as_built_;
}

template <int D>
void Engine<D>::leap_frog_step() {
  const std::size_t soil = particles_.soil_count;
  const double dt = mechanical_step_;
  // The arrays hold the half-step values v, rho, sigma at n - 1/2 (Eqs 3.30-3.32); predict them
  // at n with the rates of the last step, evaluate the rates at n, then advance to n + 1/2.
  double kick = dt;
  if (first_step_) {
    kick = 0.5 * dt;
    first_step_ = false;
    for (std::size_t i = 0; i < soil; ++i) predicted_state_[i] = particles_.state[i];
    std::copy(particles_.velocity.begin(), particles_.velocity.end(), predicted_velocity_.begin());
    std::copy(particles_.density.begin(), particles_.density.end(), predicted_density_.begin());
  } else {
    SHEARBAND_PARALLEL_FOR
    for (std::size_t i = 0; i < soil; ++i) {
      predicted_velocity_[i] = particles_.velocity[i] + 0.5 * dt * last_acceleration_[i];
      predicted_density_[i] = particles_.density[i] + 0.5 * dt * last_density_rate_[i];
      predicted_state_[i].stress =
          particles_.state[i].stress + 0.5 * dt * last_stress_increment_[i];
    }
    for (std::size_t i = soil; i < particles_.size(); ++i) {
      predicted_velocity_[i] = particles_.velocity[i];
    }
  }
  terms::place_ghosts(particles_, walls_, particles_.position.data());
  rates(particles_.position.data(), predicted_velocity_.data(), predicted_density_.data(),
        predicted_state_.data());
  // The predicted states are not read again this step: the update goes into them.
  std::vector<MaterialState>& updated = predicted_state_;
  advance_state(particles_.state.data(), kick, updated.data());
  work_scratch_.resize(soil);
  SHEARBAND_PARALLEL_FOR
  for (std::size_t i = 0; i < soil; ++i) {
    const Vector6 increment = strain_increment<D>(context_.gradient[i], kick);
    const Vector6 middle = 0.5 * (particles_.state[i].stress + updated[i].stress);
    work_scratch_[i] = particles_.mass[i] / particles_.density[i] * middle.dot(increment);
    particles_.strain[i] += increment;
    last_stress_increment_[i] = (updated[i].stress - particles_.state[i].stress) / kick;
    particles_.state[i] = updated[i];
    particles_.velocity[i] += kick * context_.acceleration[i];  // Eq 3.31
    particles_.density[i] += kick * context_.density_rate[i];   // Eq 3.30
    last_acceleration_[i] = context_.acceleration[i];
    last_density_rate_[i] = context_.density_rate[i];
    particles_.position[i] += dt * particles_.velocity[i];  // Eq 3.33
    particles_.displacement[i] += dt * particles_.velocity[i];
  }
  // The sum in particle order, the same for any thread count.
  double work = 0.0;
  for (std::size_t i = 0; i < soil; ++i) work += work_scratch_[i];
  internal_work_ += work;
  move_walls(dt);
  if (rebuilt_ && settings_.reorder_every > 0 &&
      (search_.rebuilds() - 1) % settings_.reorder_every == 0 && can_reorder()) {
    reorder_by_cell();
  }
}

template <int D>
void Engine<D>::keep_order() {
  // Arrays by particle index handed in after a reorder would be in the wrong order.
  if (reorders_ > 0) {
    throw InputError(
        "sph: per-particle state was handed to an engine whose particles were "
        "already reordered (set [sph] reorder_every = 0 for this scene)");
  }
  order_kept_ = true;
}

template <int D>
bool Engine<D>::can_reorder() const {
  return !order_kept_ && settings_.integrator == Integrator::leap_frog && !seepage_ && !nonlocal_ &&
         held_.empty() && suction_.empty() && context_.pore_fluid_pressure.empty();
}

template <int D>
void Engine<D>::reorder_by_cell() {
  // At the end of a step: what the next step reads are the particle arrays, the leap-frog
  // history, the predicted fields (their internal variables and the wall particles' part are
  // carried over), each particle's last region and the terms' own arrays; the rates of this
  // step are permuted too, since outputs after the step show them.
  const std::vector<int> order = search_.cell_order();  // the old index of each new one
  const std::size_t soil = particles_.soil_count;
  if (order.size() != soil) return;
  std::vector<int> new_index(soil);
  for (std::size_t k = 0; k < soil; ++k) new_index[order[k]] = static_cast<int>(k);
  permute_particles(particles_, order);
  for (std::size_t b = soil; b < particles_.size(); ++b) {
    int& image = particles_.mirror[b];
    if (image >= 0) image = new_index[image];
  }
  permute(original_, order);
  permute(previous_region_, order);
  permute(last_acceleration_, order);
  permute(last_density_rate_, order);
  permute(last_stress_increment_, order);
  permute(predicted_velocity_, order);
  permute(predicted_density_, order);
  permute(predicted_state_, order);
  permute(context_.acceleration, order);
  permute(context_.density_rate, order);
  permute(context_.gradient, order);
  permute(context_.correction, order);
  permute(context_.surface_index, order);
  permute(context_.confining_factor, order);
  evaluator_->permute(order);
  std::vector<Vec> reference = search_.reference();
  permute(reference, order);
  search_.restore(reference, soil, search_.rebuilds());
  ++reorders_;
  as_built_current_ = false;
}

template <int D>
void Engine<D>::rk4_step() {
  // Eqs 3.35-3.40 on (r, v, rho, material state). The stress "rate" of a stage is the model's
  // update over the stage increment divided by it, so each stage calls the model once.
  const std::size_t soil = particles_.soil_count, count = particles_.size();
  const double dt = time_step_;
  std::vector<Vec>& stage_position = rk_position_;
  std::vector<Vec>& stage_velocity = predicted_velocity_;
  std::vector<double>& stage_density = predicted_density_;
  std::vector<MaterialState>& stage_state = predicted_state_;
  stage_position = particles_.position;
  std::copy(particles_.velocity.begin(), particles_.velocity.end(), stage_velocity.begin());
  std::copy(particles_.density.begin(), particles_.density.end(), stage_density.begin());
  for (std::size_t i = 0; i < soil; ++i) stage_state[i] = particles_.state[i];
  rk_sum_velocity_.assign(soil, Vec::Zero());
  rk_sum_acceleration_.assign(soil, Vec::Zero());
  rk_sum_density_.assign(soil, 0.0);
  rk_sum_stress_.assign(soil, Vector6::Zero());
  rk_sum_internal_.assign(soil * kMaxInternal, 0.0);
  rk_sum_strain_.assign(soil, Vector6::Zero());
  const double weights[4] = {1.0, 2.0, 2.0, 1.0};
  const double next[4] = {0.5, 0.5, 1.0, 0.0};
  for (int stage = 0; stage < 4; ++stage) {
    terms::place_ghosts(particles_, walls_, stage_position.data());
    rates(stage_position.data(), stage_velocity.data(), stage_density.data(), stage_state.data());
    // The stress rate of this stage from the state at n.
    advance_state(particles_.state.data(), dt, state_scratch_.data());
    const double w = weights[stage];
    for (std::size_t i = 0; i < soil; ++i) {
      rk_sum_velocity_[i] += w * stage_velocity[i];
      rk_sum_acceleration_[i] += w * context_.acceleration[i];
      rk_sum_density_[i] += w * context_.density_rate[i];
      rk_sum_stress_[i] += w * (state_scratch_[i].stress - particles_.state[i].stress) / dt;
      for (int k = 0; k < kMaxInternal; ++k) {
        rk_sum_internal_[i * kMaxInternal + k] +=
            w * (state_scratch_[i].internal[k] - particles_.state[i].internal[k]) / dt;
      }
      rk_sum_strain_[i] += w * strain_increment<D>(context_.gradient[i], dt) / dt;
    }
    if (stage == 3) break;
    const double c = next[stage] * dt;
    for (std::size_t i = 0; i < soil; ++i) {
      const Vec rate_position = stage_velocity[i];
      stage_velocity[i] = particles_.velocity[i] + c * context_.acceleration[i];
      stage_density[i] = particles_.density[i] + c * context_.density_rate[i];
      stage_state[i].stress = particles_.state[i].stress +
                              c * (state_scratch_[i].stress - particles_.state[i].stress) / dt;
      for (int k = 0; k < kMaxInternal; ++k) {
        stage_state[i].internal[k] =
            particles_.state[i].internal[k] +
            c * (state_scratch_[i].internal[k] - particles_.state[i].internal[k]) / dt;
      }
      stage_position[i] = particles_.position[i] + c * rate_position;
    }
    for (std::size_t i = soil; i < count; ++i) {
      stage_position[i] = particles_.position[i] + c * walls_[particles_.wall[i]].velocity;
    }
  }
  double work = 0.0;
  for (std::size_t i = 0; i < soil; ++i) {
    const Vector6 increment = dt / 6.0 * rk_sum_strain_[i];
    const Vector6 before = particles_.state[i].stress;
    particles_.state[i].stress += dt / 6.0 * rk_sum_stress_[i];
    for (int k = 0; k < kMaxInternal; ++k) {
      particles_.state[i].internal[k] += dt / 6.0 * rk_sum_internal_[i * kMaxInternal + k];
    }
    work += particles_.mass[i] / particles_.density[i] *
            (0.5 * (before + particles_.state[i].stress)).dot(increment);
    particles_.strain[i] += increment;
    const Vec displacement = dt / 6.0 * rk_sum_velocity_[i];
    particles_.position[i] += displacement;
    particles_.displacement[i] += displacement;
    particles_.velocity[i] += dt / 6.0 * rk_sum_acceleration_[i];
    particles_.density[i] += dt / 6.0 * rk_sum_density_[i];
  }
  internal_work_ += work;
  move_walls(dt);
}

template <int D>
double Engine<D>::kinetic_energy() const {
  double energy = 0.0;
  for (std::size_t i = 0; i < particles_.soil_count; ++i) {
    energy += 0.5 * particles_.mass[i] * particles_.velocity[i].squaredNorm();
  }
  return energy;
}

template <int D>
double Engine<D>::soil_volume() const {
  double volume = 0.0;
  for (std::size_t i = 0; i < particles_.soil_count; ++i) {
    volume += particles_.mass[i] / particles_.density[i];
  }
  return volume;
}

template <int D>
bool Engine<D>::interpolate(const Vec& where, Vector6& stress, Vector6& strain) const {
  double weight = 0.0;
  stress.setZero();
  strain.setZero();
  const double support = kernel_.support();
  for (std::size_t i = 0; i < particles_.soil_count; ++i) {
    const double distance = (particles_.position[i] - where).norm();
    if (distance >= support) continue;
    const double w = particles_.mass[i] / particles_.density[i] * kernel_.value(distance);
    weight += w;
    stress += w * particles_.state[i].stress;
    strain += w * particles_.strain[i];
  }
  if (weight <= 0.0) return false;
  stress /= weight;  // Eq 3.21
  strain /= weight;
  return true;
}

template struct Particles<2>;
template struct Particles<3>;
template class Engine<2>;
template class Engine<3>;

}  // namespace shearband::sph
