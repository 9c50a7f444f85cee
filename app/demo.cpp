// `shearband demo`: drained triaxial compression on mohr-coulomb-softening with the reference,
// the summary on standard output and the CSV and plot in a temporary folder. While that model is
// not registered, the same test runs on linear-elastic.
#include "app/demo.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/drive_job.hpp"
#include "app/reference_materials.hpp"
#include "io/gnuplot.hpp"
#include "models/model_factory.hpp"
#include "verification/pointwise/homogeneous_solutions.hpp"

namespace shearband {

namespace {

// The demo's tests: drained triaxial compression of the reference soil
// (app/reference_materials.hpp).
constexpr const char* kSofteningTest = R"(
[test]
type = "triaxial-compression"
confining_stress = 100.0e3
axial_strain = 0.05
steps = 400
)";

constexpr const char* kElasticTest = R"(
[test]
type = "triaxial-compression"
confining_stress = 100.0e3
axial_strain = 0.01
steps = 100
)";

bool registered(const std::string& name) {
  for (const auto& known : model_names()) {
    if (known == name) return true;
  }
  return false;
}

}  // namespace

int run_demo(std::ostream& out) {
  const bool softening = registered("mohr-coulomb-softening");
  Config config =
      Config::from_string(softening ? std::string(kSofteningMaterial) + kSofteningTest
                                    : std::string(kLinearElasticMaterial) + kElasticTest,
                          "demo");
  // Under the temporary folder the environment names (TMPDIR; /tmp by default), so that the
  // tests' runs of the demo stay in their build's folder.
  std::string pattern = (std::filesystem::temp_directory_path() / "shearband-demo-XXXXXX").string();
  if (!mkdtemp(pattern.data())) {
    out << "shearband demo: cannot create a temporary folder under "
        << std::filesystem::temp_directory_path().string() << "\n";
    return 1;
  }
  const std::string folder = pattern;
  DriveRequest request;
  request.csv_path = folder + "/demo.csv";
  request.reference = true;
  request.reference_optional = true;
  const bool plot = io::gnuplot_available();
  if (plot) request.plot_path = folder + "/demo.png";
  out << "shearband demo: drained triaxial compression (y axial, confining 100 kPa) on "
      << (softening ? "mohr-coulomb-softening (phi 30 -> 20 deg, c 10 -> 2 kPa)"
                    : "linear-elastic (mohr-coulomb-softening is not built in yet)")
      << ", with the CVODE reference\n";
  const int code = run_drive_job(config, request, out);

  char line[256];
  const double confining = 100.0e3;
  if (softening) {
    const double q_peak =
        mohr_coulomb_triaxial_compression_strength(confining, 10.0e3, 30.0 * M_PI / 180.0);
    std::snprintf(line, sizeof line,
                  "  closed form: peak q = %.10g Pa (Mohr-Coulomb at phi = 30 "
                  "deg, c = 10 kPa)\n",
                  q_peak);
  } else {
    std::snprintf(line, sizeof line, "  closed form: q = E eps_a = %.10g Pa at eps_a = 0.01\n",
                  20.0e6 * 0.01);
  }
  out << line;
  out << "  files in " << folder << (plot ? "" : " (no plot: gnuplot not found)") << "\n";
  return code;
}

}  // namespace shearband
