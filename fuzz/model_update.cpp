// Fuzz target: one update of every registered model and scheme, from a state and a strain
// increment made of the input bytes, with the parameter set the studies use (models/
// model_registry.hpp). Properties, each a finding when it fails:
// - no exception escapes the update;
// - a converged update gives a finite stress and finite internal variables;
// - the rate-independent returns end on or inside the surface: the yield value at most 1e-10 of
//   the stress scale for return mapping, 1e-5 for substepping (its drift
//   correction works to the error tolerance); the thesis' explicit scheme (one forward-Euler step,
//   no drift correction, Eq 3.54) and the viscoplastic model (whose stress lies outside by its
//   overstress) are held to the first two properties only;
// - a zero increment from the state an update returned gives that state back (issue 13, defect
//   2: a zero increment once sent a state on the surface to the apex).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "core/errors.hpp"
#include "fuzz/fuzz_target.hpp"
#include "models/model_factory.hpp"
#include "models/model_registry.hpp"

namespace {

using namespace shearband;

struct Candidate {
  std::string label;  // model/scheme
  std::unique_ptr<Model> model;
  double surface_tolerance;  // relative; negative: no surface property
  std::size_t first_scheme;  // the candidate of the same model with its default scheme
};

std::vector<Candidate> make_candidates() {
  std::vector<Candidate> candidates;
  for (const ModelRegistration& registration : registered_models()) {
    for (const std::string& scheme : registration.schemes) {
      Config config = Config::from_string("[material]\nmodel = \"" + registration.name + "\"\n" +
                                              registration.material + "[integration]\nscheme = \"" +
                                              scheme + "\"\n",
                                          "fuzz.toml");
      ConfigSection material = config.section("material");
      ConfigSection integration = config.section("integration");
      const std::size_t first = scheme == registration.schemes.front()
                                    ? candidates.size()
                                    : candidates.back().first_scheme;
      Candidate candidate{registration.name + "/" + scheme, make_model(material, integration), -1.0,
                          first};
      const bool rate_independent = candidate.model->perzyna_parameters() == nullptr;
      if (rate_independent && scheme == "return-mapping") candidate.surface_tolerance = 1e-10;
      if (rate_independent && scheme == "substepping") candidate.surface_tolerance = 1e-5;
      candidates.push_back(std::move(candidate));
    }
  }
  return candidates;
}

// A number in [-1, 1] from 8 bytes (0 when the input has run out).
double unit(const std::uint8_t*& data, std::size_t& size) {
  std::uint64_t bits = 0;
  const std::size_t take = std::min<std::size_t>(size, 8);
  std::memcpy(&bits, data, take);
  data += take;
  size -= take;
  return 2.0 * (double(bits >> 11) / double(1ull << 53)) - 1.0;
}

// The failing call as `shearband step` arguments (Mandel components, as the update sees them).
std::string describe(const Candidate& candidate, const MaterialState& state,
                     const Vector6& increment, const StepContext& context, const char* what) {
  char text[768];
  std::snprintf(text, sizeof text,
                "%s: %s; --stress=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g --eps-p-eq=%.17g "
                "--dstrain=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g --suction=%.17g "
                "--time-increment=%.17g (Mandel)",
                candidate.label.c_str(), what, state.stress(0), state.stress(1), state.stress(2),
                state.stress(3), state.stress(4), state.stress(5), state.internal[0], increment(0),
                increment(1), increment(2), increment(3), increment(4), increment(5),
                context.suction, context.time_increment);
  return text;
}

bool finite(const MaterialState& state) {
  if (!state.stress.allFinite()) return false;
  return std::all_of(std::begin(state.internal), std::end(state.internal),
                     [](double value) { return std::isfinite(value); });
}

void check(const Candidate& candidate, const MaterialState& before, const Vector6& increment,
           const StepContext& context) {
  const Model& model = *candidate.model;
  MaterialState after, again;
  UpdateReport report;
  try {
    report = model.update(before, increment, context, after, nullptr);
    if (!report.converged) return;  // the caller cuts the step back
    if (!finite(after)) {
      fuzz::finding("model_update",
                    describe(candidate, before, increment, context, "non-finite result").c_str());
    }
    const double scale =
        std::max({after.stress.cwiseAbs().maxCoeff(), before.stress.cwiseAbs().maxCoeff(), 1e3});
    const double yield = model.yield_value(after, context);
    if (candidate.surface_tolerance > 0.0 && yield > candidate.surface_tolerance * scale) {
      char what[160];
      std::snprintf(what, sizeof what,
                    "returned outside the surface (yield value %.3g Pa, region %s, eps_p_eq "
                    "after %.17g, stress scale %.3g Pa)",
                    yield, region_name(report.region), after.internal[0], scale);
      fuzz::finding("model_update", describe(candidate, before, increment, context, what).c_str());
    }
    const UpdateReport held = model.update(after, Vector6::Zero(), context, again, nullptr);
    if (held.converged && candidate.surface_tolerance > 0.0 &&
        (again.stress - after.stress).cwiseAbs().maxCoeff() > 1e-9 * scale) {
      fuzz::finding("model_update", describe(candidate, after, Vector6::Zero(), context,
                                             "a zero increment moved the stress")
                                        .c_str());
    }
  } catch (const std::exception& error) {
    fuzz::finding("model_update",
                  describe(candidate, before, increment, context, error.what()).c_str());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<Candidate> candidates = make_candidates();
  if (size < 2) return 0;
  const Candidate& candidate = candidates[data[0] % candidates.size()];
  // Stresses up to 10^(1..7) Pa, increments up to 10^-(1..12), both signs and every direction;
  // a flag byte makes some inputs exact zeros or pure hydrostatic states.
  const int stress_decade = 1 + data[1] % 7, strain_decade = 1 + (data[1] / 7) % 12;
  const bool hydrostatic = (data[1] & 0x80) != 0;
  data += 2;
  size -= 2;
  MaterialState before;
  const double stress_scale = std::pow(10.0, stress_decade);
  for (int i = 0; i < 6; ++i) before.stress(i) = stress_scale * unit(data, size);
  if (hydrostatic)
    before.stress.tail<3>().setZero(), before.stress.head<3>().setConstant(before.stress(0));
  before.internal[0] = 0.05 * std::abs(unit(data, size));
  Vector6 increment;
  const double strain_scale = std::pow(10.0, -strain_decade);
  for (int i = 0; i < 6; ++i) increment(i) = strain_scale * unit(data, size);
  StepContext context;
  context.time_increment = 1e-3 * (1.0 + std::abs(unit(data, size)));
  context.suction = 2e5 * std::max(0.0, unit(data, size));
  // The raw state may lie outside the surface. The model's default scheme (return mapping or
  // the exact elastic update) takes it from there, and every scheme is checked from the state it
  // returned, and again from the state the scheme itself then returns.
  MaterialState start;
  const Candidate& first = candidates[candidate.first_scheme];
  check(first, before, increment, context);
  if (!first.model->update(before, increment, context, start, nullptr).converged) return 0;
  check(candidate, start, increment, context);
  MaterialState next;
  if (candidate.model->update(start, increment, context, next, nullptr).converged && finite(next)) {
    check(candidate, next, increment, context);
  }
  return 0;
}
