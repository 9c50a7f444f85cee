// `[output] localisation = true` for any scene: the run loop runs the scene through this wrapper,
// which adds the localisation indicators (sph/analysis/localisation_fields.hpp) and leaves
// everything else to the scene.
// - history.csv: detQ_min (least over the soil particles), detQ_negative_fraction, d2W_total
//   and d2W_normalised, evaluated at every history row (d2W over the interval since the last).
// - frames: the point fields detQ_min, detQ_angle and d2W.
// - summary.json: `localisation` with the first row where det Q <= 0 anywhere and the first row
//   where the global second-order work is <= 0 (with the scene's columns at those rows), and the
//   cost of the evaluations, and the particles where det Q <= 0 first appeared (their positions
//   then and at the end of the case, to compare with the band that forms later); `shear_band`
//   with the band measure of the deviatoric strain at the end of each case
//   (sph/analysis/shear_band_measure.hpp; plane strain only).
#pragma once

#include "sph/analysis/localisation_fields.hpp"
#include "sph/analysis/shear_band_measure.hpp"
#include "sph/scenes/scene.hpp"

namespace shearband::sph {

// The columns the wrapper adds after the scene's own.
inline const std::vector<std::string> kLocalisationColumns = {"detQ_min", "detQ_negative_fraction",
                                                              "d2W_total", "d2W_normalised"};

// The band measure of the deviatoric strain field of the engine's soil particles.
template <int D>
ShearBand engine_shear_band(const Engine<D>& engine);

template <int D>
class LocalisedScene final : public Scene<D> {
 public:
  explicit LocalisedScene(Scene<D>& scene) : scene_(scene), own_(scene.columns().size()) {}

  std::string name() const override { return scene_.name(); }
  std::string fingerprint() const override { return scene_.fingerprint() + ", localisation"; }
  const Model& model() const override { return scene_.model(); }
  const RunSettings& run_settings() const override { return scene_.run_settings(); }
  int cases() const override { return scene_.cases(); }
  bool numbered_cases() const override { return scene_.numbered_cases(); }
  std::size_t estimated_particles() const override { return scene_.estimated_particles(); }
  // The monitor keeps its marks and onsets by particle index.
  std::unique_ptr<Engine<D>> build(int k) override {
    std::unique_ptr<Engine<D>> engine = scene_.build(k);
    if (engine) engine->keep_order();
    return engine;
  }
  double duration(int k) const override { return scene_.duration(k); }
  void move_boundaries(int k, Engine<D>& engine) override { scene_.move_boundaries(k, engine); }
  std::vector<std::string> columns() const override;
  void measure(int k, const Engine<D>& engine, double* row) override;
  void after_step(int k, const Engine<D>& engine) override { scene_.after_step(k, engine); }
  bool case_complete(int k) const override { return scene_.case_complete(k); }
  void finish_case(int k, const Engine<D>& engine) override;
  nlohmann::json summary(LoopResult& result) override;
  void write_data(const LoopResult& result, const std::string& directory) override {
    scene_.write_data(result, directory);
  }
  nlohmann::json write_outputs(const LoopResult& result, const std::string& directory) override {
    return scene_.write_outputs(result, directory);
  }
  std::vector<vtp::Array> frame_fields(const Engine<D>& engine) override;
  void save(std::ostream& out) const override;
  void restore(std::istream& in) override;

 private:
  const LocalisationFields& evaluate(const Engine<D>& engine);
  template <class Self, class Archive>
  static void fields(Self& self, Archive& archive);  // the checkpoint's (binary_io.hpp)

  Scene<D>& scene_;
  std::size_t own_;  // the scene's columns: the wrapper's start after them
  LocalisationMonitor<D> monitor_;
  std::vector<ShearBand> bands_;  // per finished case
  // Per case: the soil particles with det Q <= 0 at the first row where any has it, and their
  // positions then and at the end of the case (x, y, and z in 3D, one after the other).
  struct Onset {
    std::vector<long> index;
    std::vector<double> at_onset, at_end;
  };
  std::vector<Onset> onsets_;
};

extern template class LocalisedScene<2>;
extern template class LocalisedScene<3>;

}  // namespace shearband::sph
