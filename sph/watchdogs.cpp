// The watchdogs of the run loop (watchdogs.hpp).
#include "sph/watchdogs.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "sph/binary_io.hpp"

namespace shearband::sph {

template <int D>
std::string watchdog(const Engine<D>& engine, const Eigen::Matrix<double, D, 1>& low,
                     const Eigen::Matrix<double, D, 1>& high) {
  const auto& particles = engine.particles();
  auto where = [&](std::size_t i) {
    std::ostringstream text;
    // Named in the scene's numbering (a reordered engine keeps its particles in another).
    text << std::setprecision(6) << "particle " << engine.original_index()[i] << " at (";
    for (int k = 0; k < D; ++k) text << (k ? ", " : "") << particles.position[i][k];
    text << ") m";
    return text.str();
  };
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    const auto& r = particles.position[i];
    const bool finite = r.allFinite() && particles.velocity[i].allFinite() &&
                        std::isfinite(particles.density[i]) &&
                        particles.state[i].stress.allFinite();
    if (!finite) {
      return "watchdog 'field': " + where(i) +
             ": NaN or Inf in its position, velocity, density or stress";
    }
    for (int k = 0; k < D; ++k) {
      if (r[k] < low[k] || r[k] > high[k]) {
        return "watchdog 'domain': " + where(i) +
               " left the domain (the initial bounding box grown by its size on every side)";
      }
    }
  }
  return {};
}

template <int D>
double stable_time_step(const Engine<D>& engine, std::string* limit) {
  const auto& particles = engine.particles();
  const auto& acceleration = engine.acceleration();
  double speed = 0.0, push = 0.0;
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    speed = std::max(speed, particles.velocity[i].squaredNorm());
    if (i < acceleration.size()) push = std::max(push, acceleration[i].squaredNorm());
  }
  speed = std::sqrt(speed);
  push = std::sqrt(push);
  const double h = engine.kernel().h, courant = engine.settings().courant;
  // The engine's mechanical step is C h / c (Eq 3.34), which gives its sound speed.
  const double sound = courant * h / engine.mechanical_time_step();
  const double by_speed = courant * h / (sound + speed);
  const double by_force = push > 0.0 ? 0.25 * std::sqrt(h / push) : by_speed;
  if (limit) *limit = by_force < by_speed ? "acceleration" : "speed";
  return std::min(by_speed, by_force);
}

template <int D>
std::string time_step_watchdog(const Engine<D>& engine, double fraction) {
  if (fraction <= 0.0) return {};
  std::string limit;
  const double stable = stable_time_step(engine, &limit);
  if (stable >= fraction * engine.mechanical_time_step()) return {};
  std::ostringstream text;
  text << std::setprecision(4) << "watchdog 'time step': the stable step of the current state is "
       << stable << " s, below " << fraction << " of the step " << engine.mechanical_time_step()
       << " s the run takes (limited by the particles' "
       << (limit == "speed" ? "speed, Eq 3.34 with c + max |v|"
                            : "acceleration, 0.25 sqrt(h / max |a|)")
       << ")";
  return text.str();
}

std::string KineticEnergyWatch::observe(double kinetic, double floor) {
  if (growth_ <= 0.0) return {};
  current_ = std::max(current_, kinetic);
  if (++in_window_ < window_) return {};
  const bool grew = previous_ > 0.0 && current_ > growth_ * previous_;
  if (grew) {
    if (growing_ == 0) first_ = previous_;
    ++growing_;
  } else {
    growing_ = 0;
  }
  const double last = current_;
  previous_ = current_;
  current_ = 0.0;
  in_window_ = 0;
  if (growing_ < windows_ || last <= floor) return {};
  std::ostringstream text;
  text << std::setprecision(4) << "watchdog 'kinetic energy': the kinetic energy of the soil grew "
       << "from " << first_ << " J to " << last << " J over " << growing_ * window_
       << " steps, more than " << growth_ << " times in each of " << growing_ << " windows of "
       << window_ << " steps in a row (exponential growth: an instability, not the loading)";
  return text.str();
}

template <class Self, class Archive>
void KineticEnergyWatch::fields(Self& self, Archive& archive) {
  archive(self.in_window_);
  archive(self.current_);
  archive(self.previous_);
  archive(self.growing_);
  archive(self.first_);
}

void KineticEnergyWatch::save(std::ostream& out) const {
  binary::save_fields(out, *this);
}

void KineticEnergyWatch::restore(std::istream& in) {
  binary::restore_fields(in, *this);
}

template <int D>
double elastic_energy_scale(const Engine<D>& engine) {
  const auto& particles = engine.particles();
  double energy = 0.0;
  // Mandel vectors keep the inner product: s.squaredNorm() is sigma : sigma.
  for (std::size_t i = 0; i < particles.soil_count; ++i) {
    energy += particles.mass[i] / particles.density[i] * particles.state[i].stress.squaredNorm();
  }
  return energy / (2.0 * engine.model().elastic().young());
}

template std::string watchdog<2>(const Engine<2>&, const Eigen::Matrix<double, 2, 1>&,
                                 const Eigen::Matrix<double, 2, 1>&);
template std::string watchdog<3>(const Engine<3>&, const Eigen::Matrix<double, 3, 1>&,
                                 const Eigen::Matrix<double, 3, 1>&);
template double stable_time_step<2>(const Engine<2>&, std::string*);
template double stable_time_step<3>(const Engine<3>&, std::string*);
template std::string time_step_watchdog<2>(const Engine<2>&, double);
template std::string time_step_watchdog<3>(const Engine<3>&, double);
template double elastic_energy_scale<2>(const Engine<2>&);
template double elastic_energy_scale<3>(const Engine<3>&);

}  // namespace shearband::sph
