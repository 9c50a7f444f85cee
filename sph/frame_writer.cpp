// The VTK frames of an SPH run (frame_writer.hpp).
#include "sph/frame_writer.hpp"

#include <algorithm>

#include "sph/scenes/scene_support.hpp"
#include "sph/vtp_writer.hpp"

namespace shearband::sph {

const std::vector<std::string>& frame_fields() {
  static const std::vector<std::string> names = {"stress",   "strain",   "deviatoric_strain",
                                                 "eps_p_eq", "velocity", "displacement"};
  return names;
}

std::vector<std::string> read_frame_fields(ConfigSection& output) {
  if (!output.has("fields")) return frame_fields();
  std::string valid;
  for (const std::string& name : frame_fields()) valid += (valid.empty() ? "" : ", ") + name;
  const std::vector<std::string> fields = output.texts("fields");
  for (const std::string& name : fields) {
    if (std::find(frame_fields().begin(), frame_fields().end(), name) == frame_fields().end()) {
      output.fail("fields", "expected names among " + valid + ", found '" + name + "'");
    }
    if (std::count(fields.begin(), fields.end(), name) > 1) {
      output.fail("fields", "expected each name once, found '" + name + "' twice");
    }
  }
  return fields;
}

namespace {
template <int D>
void points_of(const Particles<D>& particles, std::size_t begin, std::size_t end,
               std::vector<double>& points) {
  points.assign(3 * (end - begin), 0.0);
  for (std::size_t i = begin; i < end; ++i) {
    for (int k = 0; k < D; ++k) points[3 * (i - begin) + k] = particles.position[i][k];
  }
}

template <int D>
vtp::Array vector_field(const std::string& name, const std::vector<Eigen::Matrix<double, D, 1>>& v,
                        std::size_t begin, std::size_t end) {
  vtp::Array array{name, 3, {}, {}};
  array.values.reserve(3 * (end - begin));
  for (std::size_t i = begin; i < end; ++i) {
    for (int k = 0; k < 3; ++k) array.values.push_back(k < D ? v[i][k] : 0.0);
  }
  return array;
}

vtp::Array tensor_field(const std::string& name, const std::vector<Vector6>& mandel,
                        std::size_t count) {
  std::vector<double> components;
  components.reserve(6 * count);
  for (std::size_t i = 0; i < count; ++i) {
    const Vector6 c = components_from_mandel(mandel[i]);
    components.insert(components.end(), c.data(), c.data() + 6);
  }
  return vtp::symmetric_tensor(name, components);
}
}  // namespace

template <int D>
std::string particle_frame(const Engine<D>& engine, const std::vector<std::string>& fields,
                           std::vector<vtp::Array> extra) {
  const auto& particles = engine.particles_as_built();
  const std::size_t n = particles.soil_count;
  std::vector<double> points;
  points_of(particles, 0, n, points);
  std::vector<vtp::Array> arrays;
  for (const std::string& name : fields.empty() ? frame_fields() : fields) {
    if (name == "stress") {
      std::vector<Vector6> stress(n);
      for (std::size_t i = 0; i < n; ++i) stress[i] = particles.state[i].stress;
      arrays.push_back(tensor_field(name, stress, n));
    } else if (name == "strain") {
      arrays.push_back(tensor_field(name, particles.strain, n));
    } else if (name == "deviatoric_strain" || name == "eps_p_eq") {
      vtp::Array array{name, 1, {}, {}};
      array.values.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        array.values[i] = name == "eps_p_eq" ? particles.state[i].internal[0]
                                             : deviatoric_strain(particles.strain[i]);
      }
      arrays.push_back(std::move(array));
    } else if (name == "velocity") {
      arrays.push_back(vector_field<D>(name, particles.velocity, 0, n));
    } else if (name == "displacement") {
      arrays.push_back(vector_field<D>(name, particles.displacement, 0, n));
    }
  }
  if (const auto* seepage = engine.seepage()) {  // the hydraulic state (terms/seepage.hpp)
    vtp::Array suction{"suction", 1, {}, {}};
    for (std::size_t i = 0; i < n; ++i) suction.values.push_back(seepage->suction(i));
    arrays.push_back({"liquid_pressure", 1, seepage->pressure(), {}});
    arrays.push_back(std::move(suction));
    arrays.push_back({"saturation", 1, seepage->saturation(), {}});
    arrays.push_back({"porosity", 1, seepage->porosity(), {}});
    if (seepage->parameters().flowing_air()) {  // uniform otherwise: atmospheric frames keep theirs
      arrays.push_back({"air_pressure", 1, seepage->air_pressure(), {}});
    }
  }
  for (vtp::Array& array : extra) arrays.push_back(std::move(array));
  return vtp::polydata(points, arrays);
}

template <int D>
std::string wall_frame(const Engine<D>& engine) {
  const auto& particles = engine.particles();
  const std::size_t begin = particles.soil_count, end = particles.size();
  if (begin == end) return {};
  std::vector<double> points;
  points_of(particles, begin, end, points);
  vtp::Array wall{"wall", 1, {}, {}};
  for (std::size_t i = begin; i < end; ++i) wall.values.push_back(particles.wall[i]);
  return vtp::polydata(points,
                       {wall, vector_field<D>("velocity", particles.velocity, begin, end),
                        vector_field<D>("displacement", particles.displacement, begin, end)});
}

template std::string particle_frame<2>(const Engine<2>&, const std::vector<std::string>&,
                                       std::vector<vtp::Array>);
template std::string particle_frame<3>(const Engine<3>&, const std::vector<std::string>&,
                                       std::vector<vtp::Array>);
template std::string wall_frame<2>(const Engine<2>&);
template std::string wall_frame<3>(const Engine<3>&);

}  // namespace shearband::sph
