// The constitutive model interface: one update routine that serves the driver and SPH alike.
//
// In the spirit of CB-Geo MPM's materials: a model is a small class with an update and its
// tangents, registered in its own file (models/model_registry.hpp) and tested next to itself.
// What only some models have (the rate form the reference integrates, the parameters of a
// family with closed forms) is reached through accessors that return null when absent.
// State lives in plain arrays, never in string-keyed maps. All 6-vectors and 6x6 matrices are
// Mandel (models/tensor.hpp); tension is positive.
//
// A model knows nothing of the driver or SPH. The virtual call is made once per update (or once
// per batch with update_many); nothing inside a scheme's iterations is virtual or allocates.
#pragma once

#include <cstddef>
#include <memory>
#include <string_view>

#include "core/tensor.hpp"
#include "models/elasticity.hpp"

namespace shearband {

constexpr int kMaxInternal = 4;

// The parameters of the families with closed forms (models/mohr_coulomb_surface.hpp,
// models/von_mises_perzyna.hpp).
struct MohrCoulombParameters;
struct PerzynaParameters;

// The state of one material point. internal[0] is always the model's equivalent plastic strain
// (eps_p_eq of Eq 3.81 for Mohr-Coulomb, gamma_p for Drucker-Prager, eps_vp for Perzyna); the
// model names the others.
struct MaterialState {
  Vector6 stress = Vector6::Zero();
  double internal[kMaxInternal] = {0.0, 0.0, 0.0, 0.0};
};

// Which return an update took (the `region` column of `step`, DESIGN.md §4).
enum class Region : unsigned char { elastic, plane, edge, apex, plastic };
const char* region_name(Region region);

// What an update needs besides the strain increment.
struct StepContext {
  double time_increment = 0.0;  // s; rate-dependent models only
  double suction = 0.0;         // Pa; suction-dependent models only (positive suction)
  // The region of the previous step at this point, when the caller knows it: a model may try that
  // return first. It never changes the result, only how fast it is found.
  Region previous_region = Region::elastic;
};

struct UpdateReport {
  Region region = Region::elastic;
  int iterations = 0;     // local Newton iterations or substeps
  bool converged = true;  // false: the caller must cut the step back
};

// The rate equations of a model, for the reference integrator (driver/reference.hpp). The model
// has surface_count() yield surfaces; with none (elasticity, a viscoplastic model) the rates
// need no active set, surface_values writes nothing and loading_set is empty.
class RateForm {
 public:
  virtual ~RateForm() = default;

  virtual int surface_count() const = 0;
  virtual void surface_values(const MaterialState& state, const StepContext& context,
                              double* values) const = 0;
  // The surfaces that are active and loading for this strain rate (bit i is surface i), chosen
  // so that every plastic multiplier is non-negative (Koiter's rule).
  virtual unsigned loading_set(const MaterialState& state, const Vector6& strain_rate,
                               const StepContext& context) const = 0;
  // Stress and internal-variable rates for a strain rate with the given surfaces active.
  virtual void rates(const MaterialState& state, const Vector6& strain_rate, unsigned active,
                     const StepContext& context, Vector6& stress_rate,
                     double* internal_rate) const = 0;
  // Koiter margins of an active set at a strain rate, for the reference's root functions:
  // margins[i] for every active surface i, positive while the set keeps loading and crossing
  // zero where surface i should leave it (its plastic multiplier,
  // scaled to be dimensionless; at a vertex whose multipliers are not unique, a margin of the
  // vertex's loading condition). Continuous along a path with a fixed set. Returns false when
  // the model gives none; the reference then uses a finite-difference indicator.
  virtual bool loading_margins(const MaterialState& state, const Vector6& strain_rate,
                               unsigned active, const StepContext& context, double* margins) const {
    (void)state, (void)strain_rate, (void)active, (void)context, (void)margins;
    return false;
  }
};

class Model {
 public:
  virtual ~Model() = default;

  virtual std::string_view name() const = 0;
  virtual const ElasticConstants& elastic() const = 0;
  virtual int internal_count() const = 0;
  virtual std::string_view internal_name(int index) const = 0;

  // One strain increment from `before` with the configured integration scheme. When `tangent` is
  // not null it receives the algorithmic tangent d(stress after)/d(strain increment).
  virtual UpdateReport update(const MaterialState& before, const Vector6& strain_increment,
                              const StepContext& context, MaterialState& after,
                              Matrix6* tangent) const = 0;

  // The same update for many points with one virtual call (SPH). `previous_regions`, when not
  // null, gives each point's previous region (StepContext::previous_region) in place of the
  // context's.
  virtual void update_many(std::size_t count, const MaterialState* before,
                           const Vector6* strain_increments, const StepContext& context,
                           MaterialState* after, UpdateReport* reports,
                           const Region* previous_regions = nullptr) const = 0;

  // Value of the governing yield function at a state (<= 0 admissible), in stress units. For
  // multi-surface models, the largest of the surfaces.
  virtual double yield_value(const MaterialState& state, const StepContext& context) const = 0;

  // Continuum elastoplastic tangent of the loading branch at a state (the elastic tangent when
  // the state is strictly inside the surface). At Mohr-Coulomb edges and the apex, the
  // multi-surface form with every active plane.
  virtual Matrix6 continuum_tangent(const MaterialState& state,
                                    const StepContext& context) const = 0;

  // Optional capabilities, null when the model has none. The CVODE reference
  // (driver/reference.hpp) and the snap-back diagnosis of the mixed-control driver need the rate
  // form; scenes and tests that compare with a closed form need that family's parameters, so
  // they never cast to a concrete model.
  virtual const RateForm* rate_form() const { return nullptr; }
  virtual const MohrCoulombParameters* mohr_coulomb_parameters() const { return nullptr; }
  virtual const PerzynaParameters* perzyna_parameters() const { return nullptr; }
};

// Implements update_many with statically bound calls to Derived::update.
template <class Derived>
class ModelBase : public Model {
 public:
  void update_many(std::size_t count, const MaterialState* before, const Vector6* strain_increments,
                   const StepContext& context, MaterialState* after, UpdateReport* reports,
                   const Region* previous_regions = nullptr) const final {
    const Derived& self = static_cast<const Derived&>(*this);
    StepContext local = context;
    for (std::size_t i = 0; i < count; ++i) {
      if (previous_regions) local.previous_region = previous_regions[i];
      reports[i] = self.Derived::update(before[i], strain_increments[i], local, after[i], nullptr);
    }
  }
};

}  // namespace shearband
