// Reading a calibration configuration (driver/calibration_problem.hpp) and the measured CSVs
// (fast-cpp-csv-parser). The model is built through the factory with a ParameterSource that
// serves the free parameters' trial values and passes every other key to [material], so the
// model checks its own ranges and cross-constraints exactly as in `drive`.
#include "calibration/calibration_problem.hpp"

#include <filesystem>

// fast-cpp-csv-parser copies file names with strncpy into a fixed buffer on purpose; GCC's
// truncation warning fires where its code is inlined into ours.
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <libfccp/csv.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "core/printable.hpp"
#include "models/model_factory.hpp"

namespace shearband::calibration {

namespace {

std::string literal_number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  std::string text = out.str();
  // A TOML float needs a point or an exponent; "30" would be read back as an integer, which
  // every number key also accepts, but keep floats floats.
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// [material] with the free parameters replaced by trial values. While `record` is set it also
// notes every key the model reads (for material.toml) and the range each free key must lie in.
class MaterialSource final : public ParameterSource {
 public:
  MaterialSource(ConfigSection base, std::vector<FreeParameter> free,
                 const std::vector<double>* values)
      : base_(std::move(base)), free_(std::move(free)), values_(values) {}

  struct Record {
    std::vector<MaterialKey> keys;
    std::vector<bool> asked;
    std::vector<Range> ranges;
    std::vector<double> configured;  // the [material] value of each free parameter
  };
  void start_recording(Record* record) {
    record_ = record;
    record_->asked.assign(free_.size(), false);
    record_->ranges.assign(free_.size(), Range{});
    record_->configured.assign(free_.size(), 0.0);
  }

  double number(std::string_view key, const Range& range) override {
    const int j = free_index(key);
    if (j < 0) {
      const double value = base_.number(key, range);
      note(key, literal_number(value), -1);
      return value;
    }
    if (!values_) {
      const double value = base_.number(key, range);
      if (record_) {
        record_->asked[j] = true;
        record_->ranges[j] = range;
        record_->configured[j] = value;
      }
      note(key, literal_number(value), j);
      return value;
    }
    const double value = (*values_)[j];
    if (!range.contains(value)) {
      std::ostringstream message;
      message.precision(10);
      message << "trial value " << value << " outside " << range.describe();
      fail(key, message.str());
    }
    return value;
  }
  double number_or(std::string_view key, double fallback, const Range& range) override {
    return has(key) ? number(key, range) : fallback;
  }
  long integer(std::string_view key, long low, long high) override {
    const long value = base_.integer(key, low, high);
    note(key, std::to_string(value), -1);
    return value;
  }
  long integer_or(std::string_view key, long fallback, long low, long high) override {
    return has(key) ? integer(key, low, high) : fallback;
  }
  std::string text(std::string_view key) override {
    const std::string value = base_.text(key);
    note(key, quoted(value), -1);
    return value;
  }
  std::string text_or(std::string_view key, std::string_view fallback) override {
    return has(key) ? text(key) : std::string(fallback);
  }
  std::string choice(std::string_view key, std::initializer_list<const char*> choices) override {
    const std::string value = base_.choice(key, choices);
    note(key, quoted(value), -1);
    return value;
  }
  std::string choice_or(std::string_view key, std::string_view fallback,
                        std::initializer_list<const char*> choices) override {
    return has(key) ? choice(key, choices) : std::string(fallback);
  }
  bool boolean_or(std::string_view key, bool fallback) override {
    if (!base_.has(key)) return fallback;
    const bool value = base_.boolean_or(key, fallback);
    note(key, value ? "true" : "false", -1);
    return value;
  }
  bool has(std::string_view key) override { return free_index(key) >= 0 || base_.has(key); }
  [[noreturn]] void fail(std::string_view key, const std::string& message) override {
    base_.fail(key, message);
  }
  std::string name() const override { return base_.name(); }

 private:
  int free_index(std::string_view key) const {
    for (std::size_t j = 0; j < free_.size(); ++j) {
      if (free_[j].name == key) return static_cast<int>(j);
    }
    return -1;
  }
  void note(std::string_view key, const std::string& literal, int parameter) {
    if (!record_) return;
    for (const MaterialKey& known : record_->keys) {
      if (known.key == key) return;
    }
    record_->keys.push_back({std::string(key), literal, parameter});
  }

  ConfigSection base_;
  std::vector<FreeParameter> free_;  // a copy: the problem that owns this source may move
  const std::vector<double>* values_;
  Record* record_ = nullptr;
};

// The quantities a series can fit, with their keys.
struct QuantityKeys {
  Quantity quantity;
  const char* weight;
  const char* scale;
};
constexpr QuantityKeys kQuantityKeys[] = {
    {Quantity::deviatoric_stress, "weight_q", "scale_q"},
    {Quantity::volumetric_strain, "weight_eps_v", "scale_eps_v"},
};

// Test types whose response is naturally plotted against the axial strain.
constexpr std::initializer_list<const char*> kTestTypes = {
    "triaxial-compression", "triaxial-extension", "biaxial", "undrained-triaxial"};

std::string format(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

void read_fit_options(ConfigSection& section, FitOptions& options) {
  options.starts = static_cast<int>(section.integer_or("starts", options.starts, 1, 10000));
  options.max_iterations =
      static_cast<int>(section.integer_or("max_iterations", options.max_iterations, 1, 100000));
  options.xtol = section.number_or("xtol", options.xtol, Range::open(0.0, 1.0));
  options.gtol = section.number_or("gtol", options.gtol, Range::open(0.0, 1.0));
  options.ftol = section.number_or("ftol", options.ftol, Range::closed(0.0, 1.0));
  options.difference_step =
      section.number_or("difference_step", options.difference_step, Range::open(0.0, 0.1));
  const std::string method =
      section.choice_or("method", "levenberg-marquardt",
                        {"levenberg-marquardt", "levenberg-marquardt-geodesic", "dogleg"});
  options.method = method == "dogleg" ? TrustRegionMethod::dogleg
                   : method == "levenberg-marquardt-geodesic"
                       ? TrustRegionMethod::levenberg_marquardt_geodesic
                       : TrustRegionMethod::levenberg_marquardt;
  options.flag_relative_error =
      section.number_or("flag_relative_error", options.flag_relative_error, Range::positive());
  options.flag_correlation =
      section.number_or("flag_correlation", options.flag_correlation, Range::open(0.0, 1.0));
}

}  // namespace

MeasuredCurve read_measured_csv(const std::string& path) {
  MeasuredCurve curve;
  try {
    io::CSVReader<3, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>> reader(path);
    reader.read_header(io::ignore_extra_column | io::ignore_missing_column, "eps_a", "q", "eps_v");
    if (!reader.has_column("eps_a")) {
      throw InputError(path + ":1: expected a column eps_a (axial strain, compression positive)");
    }
    curve.has_q = reader.has_column("q");
    curve.has_eps_v = reader.has_column("eps_v");
    if (!curve.has_q && !curve.has_eps_v) {
      throw InputError(path + ":1: expected a column q and/or eps_v next to eps_a");
    }
    // Fields are parsed with strtod (correctly rounded), not the parser's own digit loop.
    char* fields[3] = {nullptr, nullptr, nullptr};
    const char* names[3] = {"eps_a", "q", "eps_v"};
    while (reader.read_row(fields[0], fields[1], fields[2])) {
      const std::string line = path + ":" + std::to_string(reader.get_file_line());
      double values[3] = {0.0, 0.0, 0.0};
      for (int c = 0; c < 3; ++c) {
        if (c == 1 && !curve.has_q) continue;
        if (c == 2 && !curve.has_eps_v) continue;
        const char* text = fields[c] ? fields[c] : "";
        char* end = nullptr;
        values[c] = std::strtod(text, &end);
        if (*text == '\0' || *end != '\0' || !std::isfinite(values[c])) {
          throw InputError(line + ": column " + names[c] + ": expected a finite number, found \"" +
                           printable(text, 40) + "\"");
        }
      }
      curve.axial_strain.push_back(values[0]);
      if (curve.has_q) curve.q.push_back(values[1]);
      if (curve.has_eps_v) curve.eps_v.push_back(values[2]);
    }
  } catch (const io::error::base& error) {
    // fast-cpp-csv-parser's messages name the file and the line.
    throw InputError(std::string(error.what()));
  }
  if (curve.axial_strain.size() < 2) {
    throw InputError(path + ": expected at least two measured rows, found " +
                     std::to_string(curve.axial_strain.size()));
  }
  return curve;
}

CalibrationProblem read_calibration(Config& config) {
  CalibrationProblem problem;
  problem.source = config.source_name();
  ConfigSection material = config.section("material");
  ConfigSection integration = config.section_or_empty("integration");
  ConfigSection fit_section = config.section_or_empty("fit");
  read_fit_options(fit_section, problem.options);

  // Free parameters.
  std::vector<ConfigSection> parameter_sections = config.section_array("parameter");
  if (parameter_sections.empty()) {
    throw InputError(problem.source +
                     ": expected at least one [[parameter]] (name, lower, upper) to fit");
  }
  for (ConfigSection& section : parameter_sections) {
    FreeParameter parameter;
    parameter.name = section.text("name");
    for (const FreeParameter& earlier : problem.parameters) {
      if (earlier.name == parameter.name)
        section.fail("name", "\"" + parameter.name + "\" is already free");
    }
    parameter.lower = section.number("lower", Range::any());
    parameter.upper = section.number("upper", Range::any());
    if (!(parameter.lower < parameter.upper)) {
      section.fail("upper", "expected a value above lower = " + format(parameter.lower) +
                                ", found " + format(parameter.upper));
    }
    problem.parameters.push_back(parameter);
  }

  // The model at the configured values, recording what it reads.
  auto source = std::make_shared<MaterialSource>(material, problem.parameters, nullptr);
  MaterialSource::Record record;
  source->start_recording(&record);
  std::unique_ptr<Model> model = make_model(*source, integration);
  problem.model_name = std::string(model->name());
  std::string known;
  for (const MaterialKey& key : record.keys) {
    if (key.key != "model") known += (known.empty() ? "" : ", ") + key.key;
  }
  for (std::size_t j = 0; j < problem.parameters.size(); ++j) {
    FreeParameter& parameter = problem.parameters[j];
    ConfigSection& section = parameter_sections[j];
    if (!record.asked[j]) {
      section.fail("name", "model \"" + problem.model_name + "\" has no number parameter \"" +
                               parameter.name + "\" (it reads: " + known + ")");
    }
    parameter.start = record.configured[j];
    const Range& range = record.ranges[j];
    if (!range.contains(parameter.lower) || !range.contains(parameter.upper)) {
      section.fail("lower", "bounds [" + format(parameter.lower) + ", " + format(parameter.upper) +
                                "] must lie in the model's range " + range.describe() + " of " +
                                parameter.name);
    }
    if (!(parameter.start > parameter.lower && parameter.start < parameter.upper)) {
      section.fail("lower", "the start " + parameter.name + " = " + format(parameter.start) + " (" +
                                material.where(parameter.name) +
                                ") must lie strictly inside the bounds (" +
                                format(parameter.lower) + ", " + format(parameter.upper) + ")");
    }
  }
  problem.material = record.keys;
  // density is not read by constitutive models but belongs in a [material] block for sph.
  if (material.has("density")) {
    problem.material.push_back(
        {"density", literal_number(material.number("density", Range::positive())), -1});
  }

  // Experiments.
  std::vector<ConfigSection> experiment_sections = config.section_array("experiment");
  if (experiment_sections.empty()) {
    throw InputError(problem.source +
                     ": expected at least one [[experiment]] with a measured file");
  }
  for (std::size_t e = 0; e < experiment_sections.size(); ++e) {
    ConfigSection& section = experiment_sections[e];
    Experiment experiment;
    experiment.type = section.choice("type", kTestTypes);
    experiment.confining_stress = section.number("confining_stress", Range::stress_magnitude());
    experiment.name = section.text_or(
        "name", experiment.type + " at " + format(experiment.confining_stress / 1e3) + " kPa");
    experiment.file = section.input_file("file", "a CSV file of measured eps_a and q and/or eps_v");
    const MeasuredCurve measured = read_measured_csv(experiment.file);
    double largest = 0.0;
    for (double eps : measured.axial_strain) largest = std::max(largest, std::abs(eps));
    experiment.axial_strain = section.number_or("axial_strain", largest, Range::positive());
    if (largest > experiment.axial_strain * (1.0 + 1e-9)) {
      section.fail("axial_strain",
                   "expected at least the largest measured |eps_a| = " + format(largest) + " of " +
                       experiment.file + ", found " + format(experiment.axial_strain));
    }
    experiment.steps = static_cast<int>(section.integer_or("steps", 500, 1, 10000000));
    std::ostringstream test;
    test.precision(17);
    test << "[test]\ntype = \"" << experiment.type
         << "\"\nconfining_stress = " << experiment.confining_stress
         << "\naxial_strain = " << experiment.axial_strain << "\nsteps = " << experiment.steps
         << "\n";
    experiment.test_toml = test.str();

    for (const QuantityKeys& keys : kQuantityKeys) {
      const bool present =
          keys.quantity == Quantity::deviatoric_stress ? measured.has_q : measured.has_eps_v;
      const char* column = quantity_column(keys.quantity);
      if (!present) {
        if (section.has(keys.weight) || section.has(keys.scale)) {
          section.fail(section.has(keys.weight) ? keys.weight : keys.scale,
                       std::string("given, but ") + experiment.file + " has no column " + column);
        }
        continue;
      }
      const double weight = section.number_or(keys.weight, 1.0, Range::non_negative());
      if (weight == 0.0) continue;  // measured but not fitted
      Series series;
      series.experiment = e;
      series.quantity = keys.quantity;
      series.label = experiment.name + " " + column;
      series.abscissa = measured.axial_strain;
      series.values = keys.quantity == Quantity::deviatoric_stress ? measured.q : measured.eps_v;
      series.weight = weight;
      double scale = 0.0;
      for (double value : series.values) scale = std::max(scale, std::abs(value));
      series.scale = section.number_or(keys.scale, scale, Range::positive());
      if (!(series.scale > 0.0)) {
        section.fail(keys.scale, std::string("needed: every ") + column + " value in " +
                                     experiment.file + " is zero, so give the series' scale");
      }
      problem.series.push_back(std::move(series));
    }
    problem.experiments.push_back(std::move(experiment));
  }
  if (problem.series.empty()) {
    throw InputError(problem.source + ": every measured series has weight 0; nothing to fit");
  }
  config.reject_unknown();

  // Trial models: the same sources with the trial values.
  auto values = std::make_shared<std::vector<double>>(problem.parameters.size());
  auto trial = std::make_shared<MaterialSource>(material, problem.parameters, values.get());
  auto trial_integration = std::make_shared<ConfigSection>(integration);
  problem.make_model = [values, trial, trial_integration](const std::vector<double>& at) {
    *values = at;
    return shearband::make_model(*trial, *trial_integration);
  };
  return problem;
}

std::string fitted_material_toml(const CalibrationProblem& problem,
                                 const std::vector<double>& values) {
  std::ostringstream out;
  out << "# Fitted by shearband calibrate from " << problem.source << "\n[material]\n";
  for (const MaterialKey& key : problem.material) {
    out << key.key << " = "
        << (key.parameter >= 0 ? literal_number(values[key.parameter]) : key.literal) << "\n";
  }
  return out.str();
}

}  // namespace shearband::calibration
