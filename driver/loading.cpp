// Standard tests, tables and stages reduced to mixed-control segments (DESIGN.md §5).
#include "driver/loading.hpp"

#include <libfccp/csv.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <sstream>

#include "core/constants.hpp"
#include "core/errors.hpp"
#include "core/printable.hpp"

namespace shearband {

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

struct TypeName {
  TestType type;
  const char* name;
};
constexpr TypeName kTypes[] = {
    {TestType::isotropic, "isotropic"},
    {TestType::oedometer, "oedometer"},
    {TestType::triaxial_compression, "triaxial-compression"},
    {TestType::triaxial_extension, "triaxial-extension"},
    {TestType::undrained_triaxial, "undrained-triaxial"},
    {TestType::biaxial, "biaxial"},
    {TestType::simple_shear, "simple-shear"},
    {TestType::true_triaxial, "true-triaxial"},
    {TestType::table, "table"},
};

TestType read_type(ConfigSection& section) {
  const std::string name = section.choice(
      "type", {"isotropic", "oedometer", "triaxial-compression", "triaxial-extension",
               "undrained-triaxial", "biaxial", "simple-shear", "true-triaxial", "table"});
  for (const auto& entry : kTypes) {
    if (name == entry.name) return entry.type;
  }
  section.fail("type", "unknown test type \"" + name + "\"");
}

// One cell of a table as a finite number in `range`; an empty cell, text, NaN/Inf or a value
// out of range is an error naming the file, line and column (an empty cell was read as 0
// before).
double table_number(const char* cell, const std::string& column, const std::string& at,
                    const Range& range = Range::any()) {
  const std::string text = cell ? cell : "";
  const auto fail = [&](const std::string& found) {
    throw InputError(at + ": table: column " + column + ": expected a finite number; found " +
                     found);
  };
  if (text.empty()) fail("an empty cell");
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) fail("\"" + printable(text, 40) + "\"");
  if (!std::isfinite(value)) fail("\"" + printable(text, 40) + "\" (not finite)");
  if (!range.contains(value)) fail(printable(text, 40) + ", outside " + range.describe());
  return value;
}

// Row segments of a table file: columns `time` and, per component, eps_<c> or sig_<c> (tensor
// components, tension positive). Row 0 is the start; each later row ends a segment of
// `steps_per_row` steps. An optional `suction` column (Pa) gives the suction at each row;
// without it the suction stays `default_suction`.
std::vector<Stage> read_table(const std::string& path, int steps_per_row, Vector6& first_row,
                              double& first_suction, std::array<Control, 6>& control,
                              double default_suction) {
  std::vector<Stage> stages;
  try {
    io::CSVReader<14, io::trim_chars<' ', '\t'>, io::no_quote_escape<','>, io::throw_on_overflow,
                  io::single_and_empty_line_comment<'#'>>
        reader(path);
    reader.read_header(io::ignore_missing_column, "time", "eps_xx", "eps_yy", "eps_zz", "eps_yz",
                       "eps_xz", "eps_xy", "sig_xx", "sig_yy", "sig_zz", "sig_yz", "sig_xz",
                       "sig_xy", "suction");
    const std::string header_at = path + ":1";
    if (!reader.has_column("time")) {
      throw InputError(header_at + ": table: expected a column named time; found none");
    }
    for (int i = 0; i < 6; ++i) {
      const bool strain = reader.has_column(std::string("eps_") + kComponentNames[i]);
      const bool stress = reader.has_column(std::string("sig_") + kComponentNames[i]);
      if (strain && stress) {
        throw InputError(header_at + ": table: component " + kComponentNames[i] + " has both eps_" +
                         kComponentNames[i] + " and sig_" + kComponentNames[i] +
                         "; expected exactly one of them");
      }
      if (!strain && !stress) {
        throw InputError(header_at + ": table: missing column for component " + kComponentNames[i] +
                         "; expected eps_" + kComponentNames[i] + " or sig_" + kComponentNames[i]);
      }
      control[i] = stress ? Control::stress : Control::strain;
    }
    const bool has_suction = reader.has_column("suction");
    double previous_time = 0.0;
    char* cells[14];
    int row = 0;
    for (;;) {
      std::fill(std::begin(cells), std::end(cells), nullptr);
      if (!reader.read_row(cells[0], cells[1], cells[2], cells[3], cells[4], cells[5], cells[6],
                           cells[7], cells[8], cells[9], cells[10], cells[11], cells[12],
                           cells[13])) {
        break;
      }
      const std::string at = path + ":" + std::to_string(reader.get_file_line());
      const double time = table_number(cells[0], "time", at);
      Vector6 components;
      for (int i = 0; i < 6; ++i) {
        const bool stress = control[i] == Control::stress;
        components(i) = table_number(cells[1 + i + (stress ? 6 : 0)],
                                     std::string(stress ? "sig_" : "eps_") + kComponentNames[i], at,
                                     stress ? Range::stress() : Range::strain());
      }
      const double suction =
          has_suction ? table_number(cells[13], "suction", at,
                                     Range::closed(-Range::kLargestStress, Range::kLargestStress))
                      : default_suction;
      if (!(suction >= 0.0)) {
        std::ostringstream message;
        message << at << ": table: expected a suction >= 0 Pa; found " << suction;
        throw InputError(message.str());
      }
      const Vector6 mandel = mandel_from_components(components);
      if (row == 0) {
        first_row = mandel;
        first_suction = suction;
      } else {
        if (!(time > previous_time)) {
          std::ostringstream message;
          message << at << ": table: expected time to increase; found " << time << " after "
                  << previous_time;
          throw InputError(message.str());
        }
        Stage stage;
        stage.type = TestType::table;
        stage.steps = steps_per_row;
        stage.duration = time - previous_time;
        stage.table_control = control;
        stage.table_end = mandel;
        stage.suction = suction;
        stage.origin = at;
        stages.push_back(stage);
      }
      previous_time = time;
      ++row;
    }
    if (row < 2) {
      throw InputError(path +
                       ": table: expected at least two rows (a start and one target); "
                       "found " +
                       std::to_string(row));
    }
  } catch (const io::error::base& error) {
    const auto* located = dynamic_cast<const io::error::with_file_line*>(&error);
    const std::string at = located ? path + ":" + std::to_string(located->file_line) : path;
    throw InputError(at + ": table: " + error.what());
  }
  return stages;
}

// The keys of one stage (a [[stage]] table, or [test] for a single-stage program).
// `suction` is the suction before the stage (kept when the stage names none).
std::vector<Stage> read_stage(ConfigSection& section, bool in_sequence, Vector6& table_first_row,
                              double& table_first_suction, std::array<Control, 6>& table_control,
                              bool& has_table, double suction) {
  Stage stage;
  stage.type = read_type(section);
  stage.origin = section.name();
  if (stage.type == TestType::table) {
    const std::string path = section.input_file("file", "a CSV table of time and six components");
    const int steps_per_row = static_cast<int>(section.integer_or("steps_per_row", 1, 1, 10000000));
    has_table = true;
    if (section.has("suction")) {
      section.fail("suction",
                   "a table gives its suction in a column named suction; remove it here");
    }
    return read_table(path, steps_per_row, table_first_row, table_first_suction, table_control,
                      suction);
  }
  const Range target_range = in_sequence ? Range::strain() : Range::strain_magnitude();
  if (stage.type == TestType::true_triaxial) {
    stage.target = section.number("deviatoric_strain", target_range);
    stage.lode = section.number("lode_angle", Range::closed(0.0, 60.0)) * kPi / 180.0;
  } else {
    stage.target = section.number("axial_strain", target_range);
  }
  stage.steps = static_cast<int>(section.integer("steps", 1, 100000000));
  stage.duration = section.number_or("duration", 1.0, Range::positive());
  stage.suction =
      in_sequence ? section.number_or("suction", suction, Range::stress_magnitude()) : suction;
  return {stage};
}

bool plane_strain_type(TestType type) {
  return type == TestType::biaxial || type == TestType::simple_shear;
}

}  // namespace

const char* test_type_name(TestType type) {
  for (const auto& entry : kTypes) {
    if (entry.type == type) return entry.name;
  }
  return "unknown";
}

int Segment::stress_controlled() const {
  int count = 0;
  for (Control kind : control) count += kind == Control::stress;
  return count;
}

bool TestProgram::has_suction() const {
  if (initial_suction != 0.0) return true;
  for (const auto& stage : stages) {
    if (stage.suction != 0.0) return true;
  }
  return false;
}

int TestProgram::total_steps() const {
  int total = 0;
  for (const auto& stage : stages) total += stage.steps;
  return total;
}

double TestProgram::total_time() const {
  double total = 0.0;
  for (const auto& stage : stages) total += stage.duration;
  return total;
}

Matrix6 axisymmetric_basis() {
  Matrix6 basis = Matrix6::Identity();
  basis(0, 0) = basis(0, 2) = 1.0 / kSqrt2;  // mean lateral (stress-controlled)
  basis(2, 0) = 1.0 / kSqrt2;                // lateral difference (strain-controlled)
  basis(2, 2) = -1.0 / kSqrt2;
  return basis;
}

Matrix6 true_triaxial_basis(double lode) {
  // Principal deviator at Lode angle theta (Eq 3.56): s_k = cos(theta - 2 pi (k-1)/3) up to a
  // factor, s_1 >= s_2 >= s_3; y takes s_3 (major compressive), x s_2, z s_1.
  const Vector3 principal(std::cos(lode - 2.0 * kPi / 3.0), std::cos(lode + 2.0 * kPi / 3.0),
                          std::cos(lode));
  const Vector3 hydrostatic = Vector3::Ones() / std::sqrt(3.0);
  const Vector3 deviator = principal.normalized();
  const Vector3 orthogonal = hydrostatic.cross(deviator);
  Matrix6 basis = Matrix6::Zero();
  basis.block<1, 3>(0, 0) = hydrostatic.transpose();
  basis.block<1, 3>(1, 0) = deviator.transpose();
  basis.block<1, 3>(2, 0) = orthogonal.transpose();
  basis(3, 3) = basis(4, 4) = basis(5, 5) = 1.0;
  return basis;
}

Segment begin_segment(const Stage& stage, const Vector6& strain, const Vector6& stress,
                      double suction) {
  Segment segment;
  segment.suction_start = suction;
  segment.suction_end = stage.suction;
  segment.stage = &stage;
  segment.steps = stage.steps;
  segment.duration = stage.duration;
  segment.control.fill(Control::strain);
  const double a = stage.target;
  // Driving strain increment of the axial component (y, compression negative).
  auto axial_to = [&](double final_yy) { return final_yy - strain(1); };
  Vector6 increment = Vector6::Zero();  // strain increments of strain-controlled components
  switch (stage.type) {
    case TestType::isotropic: {
      const double d = axial_to(-a);
      increment << d, d, d, 0, 0, 0;
      break;
    }
    case TestType::oedometer:
      increment(1) = axial_to(-a);
      break;
    case TestType::triaxial_compression:
    case TestType::triaxial_extension:
      // Axisymmetric control: the mean lateral stress (xx + zz)/sqrt2 is held and the lateral
      // strain difference (xx - zz)/sqrt2 kept at zero. Controlling xx and zz separately leaves
      // the split of plastic flow between them free on the Mohr-Coulomb edge sigma_xx = sigma_zz,
      // and round-off then picks a one-sided branch.
      segment.basis = axisymmetric_basis();
      segment.control[0] = Control::stress;
      increment(1) = axial_to(stage.type == TestType::triaxial_compression ? -a : a);
      break;
    case TestType::undrained_triaxial: {
      const double d = axial_to(-a);
      increment << -0.5 * d, d, -0.5 * d, 0, 0, 0;
      break;
    }
    case TestType::biaxial:
      segment.control[0] = Control::stress;
      increment(1) = axial_to(-a);
      break;
    case TestType::simple_shear:
      segment.control[1] = Control::stress;
      increment(5) = kSqrt2 * a - strain(5);
      break;
    case TestType::true_triaxial:
      segment.basis = true_triaxial_basis(stage.lode);
      segment.control[0] = segment.control[2] = Control::stress;
      break;
    case TestType::table:
      segment.control = stage.table_control;
      break;
  }
  const Vector6 strain_in_basis = segment.basis * strain;
  const Vector6 stress_in_basis = segment.basis * stress;
  for (int i = 0; i < 6; ++i) {
    segment.start(i) =
        segment.control[i] == Control::stress ? stress_in_basis(i) : strain_in_basis(i);
  }
  segment.end = segment.start + increment;
  if (stage.type == TestType::true_triaxial) {
    segment.end(1) = std::sqrt(1.5) * a;  // |e| along the deviator for eps_q = a
  }
  if (stage.type == TestType::table) segment.end = stage.table_end;
  return segment;
}

void require_stages(const TestProgram& program, const Config& config) {
  if (program.stages.empty()) {
    throw InputError(config.source_name() +
                     ": expected a [test] section (or [[stage]] tables); found none");
  }
}

TestProgram read_test_program(Config& config) {
  TestProgram program;
  ConfigSection test = config.section_or_empty("test");
  std::vector<ConfigSection> stage_sections = config.section_array("stage");
  Vector6 table_first_row = Vector6::Zero();
  double table_first_suction = 0.0;
  std::array<Control, 6> table_control{};
  // Suction of the start (and of a single-stage test): constant unless stages or a table's
  // suction column change it.
  const double suction = test.number_or("suction", 0.0, Range::stress_magnitude());
  program.initial_suction = suction;
  bool has_table = false;
  TestType first_type;
  if (stage_sections.empty()) {
    // Reported by the caller after unknown keys, which are the likelier mistake.
    if (!config.has_section("test")) return program;
    program.stages = read_stage(test, false, table_first_row, table_first_suction, table_control,
                                has_table, suction);
    first_type = program.stages.front().type;
    program.name = test_type_name(first_type);
  } else {
    if (test.has("type")) {
      test.fail("type", "with [[stage]] tables the test type goes in each stage; remove it here");
    }
    double stage_suction = suction;
    for (std::size_t i = 0; i < stage_sections.size(); ++i) {
      bool stage_table = false;
      std::vector<Stage> stages =
          read_stage(stage_sections[i], true, table_first_row, table_first_suction, table_control,
                     stage_table, stage_suction);
      if (!stages.empty()) stage_suction = stages.back().suction;
      if (i == 0) has_table = stage_table;
      program.stages.insert(program.stages.end(), stages.begin(), stages.end());
    }
    first_type = program.stages.front().type;
    program.name = "staged";
  }
  program.plane_strain = true;
  for (const auto& stage : program.stages) {
    program.plane_strain = program.plane_strain && plane_strain_type(stage.type);
  }

  // Initial stress: isotropic at the confining stress (mean stress for true-triaxial), unless
  // initial_stress gives all six components; a leading table's stress columns start at row 0.
  const bool confining_required = first_type != TestType::table &&
                                  first_type != TestType::true_triaxial &&
                                  !test.has("initial_stress");
  double confining = confining_required
                         ? test.number("confining_stress", Range::stress_magnitude())
                         : test.number_or("confining_stress", 0.0, Range::stress_magnitude());
  if (first_type == TestType::true_triaxial) {
    confining = test.number_or("mean_stress", confining, Range::stress_magnitude());
  }
  program.initial_stress = -confining * identity6();
  if (test.has("initial_stress")) {
    const std::vector<double> values = test.numbers("initial_stress", Range::stress());
    if (values.size() != 6) {
      test.fail("initial_stress",
                "expected 6 numbers (xx, yy, zz, yz, xz, xy, tension "
                "positive); found " +
                    std::to_string(values.size()));
    }
    Vector6 components;
    for (int i = 0; i < 6; ++i) components(i) = values[i];
    program.initial_stress = mandel_from_components(components);
  }
  if (has_table) {
    for (int i = 0; i < 6; ++i) {
      if (table_control[i] == Control::stress) program.initial_stress(i) = table_first_row(i);
    }
    if (program.stages.front().type == TestType::table) {
      if (test.has("suction")) {
        test.fail("suction", "a leading table gives the suction in its first row; remove it here");
      }
      program.initial_suction = table_first_suction;
    }
  }
  program.stress_scale = confining;
  if (!(program.stress_scale > 0.0)) program.stress_scale = program.initial_stress.norm();
  if (!(program.stress_scale > 0.0)) {
    for (const auto& stage : program.stages) {
      program.stress_scale = std::max(program.stress_scale, stage.table_end.norm());
    }
  }
  if (!(program.stress_scale > 0.0)) program.stress_scale = 1.0;
  return program;
}

}  // namespace shearband
