// Backward-Euler return mapping of Mohr-Coulomb in principal stress space (see the header).
//
// Principal planes k = 0, 1, 2 are F(sigma_1, sigma_3), F(sigma_1, sigma_2), F(sigma_2, sigma_3)
// (the order of models/mohr_coulomb_rate_form.hpp). With the trial stress sorted
// lambda_1 >= lambda_2 >= lambda_3 and its eigenvectors kept, the returned stress is
//   sigma = lambda - sum_i dgamma_i D n_i(psi(kappa)),
// with F_j(sigma, kappa) = 0 for the active planes j and
//   kappa = kappa_n + eps_p_eq(sum_i dgamma_i n_i)                              (Eq 3.81).
// The apex return sets sigma = c cot(phi) (1, 1, 1) with the plastic strain D^-1 (trial - sigma),
// whose deviator is s_trial / 2G, so kappa follows in closed form there too.
#include "models/mohr_coulomb_return_mapping.hpp"

#include <algorithm>
#include <cmath>

namespace shearband {

namespace {

constexpr int kMajor[3] = {0, 0, 1};
constexpr int kMinor[3] = {2, 1, 2};
constexpr int kMaxNewton = 50;
// Relative residual at which the local Newton stops (round-off is ~1e-16).
constexpr double kNewtonTolerance = 1e-13;
// Relative eigenvalue gap below which the spin coefficient uses its coalescence limit.
constexpr double kRepeatedGap = 1e-8;
// Relative yield value up to which a trial counts as on the surface and the step as elastic. Ten
// times the Newton tolerance, so that a returned state fed back with a zero increment is elastic
// (a state the return accepted is never plastic again); far above the round-off of the spectral
// decomposition (~1e-15 relative).
constexpr double kYieldTolerance = 10.0 * kNewtonTolerance;

// The strength in the form the planes use, with derivatives with respect to kappa.
struct PlaneStrength {
  double sin_friction, cos_friction, cohesion, sin_dilation;
  double d_sin_friction, d_cos_friction, d_cohesion, d_sin_dilation;
};

// From a strength whose friction's sine and cosine and dilation's sine are known.
PlaneStrength plane_strength(const MohrCoulombStrength& s, double sin_friction, double cos_friction,
                             double sin_dilation) {
  PlaneStrength p;
  p.sin_friction = sin_friction;
  p.cos_friction = cos_friction;
  p.cohesion = s.cohesion;
  p.sin_dilation = sin_dilation;
  p.d_sin_friction = p.cos_friction * s.friction_rate;
  p.d_cos_friction = -p.sin_friction * s.friction_rate;
  p.d_cohesion = s.cohesion_rate;
  // cos(psi) * rate is a zero of the rate's sign when the rate is zero (|psi| < 90 degrees).
  p.d_sin_dilation =
      s.dilation_rate == 0.0 ? s.dilation_rate : std::cos(s.dilation) * s.dilation_rate;
  return p;
}

PlaneStrength plane_strength(const MohrCoulombParameters& parameters, double kappa) {
  const MohrCoulombStrength s = strength_at(parameters, kappa);
  return plane_strength(s, std::sin(s.friction), std::cos(s.friction), std::sin(s.dilation));
}

// Whether the strength is the same at every kappa (the condition of strength_at), so that the
// step start's serves every iteration of every return.
bool constant_strength(const MohrCoulombParameters& parameters) {
  return mohr_coulomb_strength_is_constant(parameters);
}

// Gradient of plane k for an angle with sine `sine`: (1 + sin) on the major stress, -(1 - sin)
// on the minor one. It is also the flow direction when `sine` is that of the dilation angle.
Vector3 plane_gradient(int plane, double sine) {
  Vector3 a = Vector3::Zero();
  a(kMajor[plane]) = 1.0 + sine;
  a(kMinor[plane]) = -(1.0 - sine);
  return a;
}

// d(plane_gradient)/d(sine).
Vector3 plane_gradient_rate(int plane) {
  Vector3 a = Vector3::Zero();
  a(kMajor[plane]) = 1.0;
  a(kMinor[plane]) = 1.0;
  return a;
}

// Principal elastic stiffness (K - 2G/3) 1 (x) 1 + 2G I.
Matrix3 principal_stiffness(const ElasticConstants& elastic) {
  return elastic.lame_lambda() * Matrix3::Ones() + 2.0 * elastic.shear * Matrix3::Identity();
}

struct PrincipalReturn {
  Vector3 stress = Vector3::Zero();
  Vector3 plastic_strain = Vector3::Zero();
  Matrix3 stress_rate = Matrix3::Identity();  // d stress / d trial (principal)
  double multipliers[2] = {0.0, 0.0};
  double kappa = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Return to M simultaneous planes (M = 1 plane, M = 2 edge).
template <int M>
PrincipalReturn return_to_planes(const MohrCoulombParameters& parameters, const Vector3& trial,
                                 const int (&planes)[M], double kappa_old,
                                 const PlaneStrength& initial, double scale, bool linearise) {
  using VectorX = Eigen::Matrix<double, M + 1, 1>;
  using MatrixX = Eigen::Matrix<double, M + 1, M + 1>;
  const Matrix3 stiffness = principal_stiffness(parameters.elastic);
  const bool constant = constant_strength(parameters);
  PrincipalReturn result;

  // Start from the closed form at the strength of the step start: exact without softening.
  VectorX x = VectorX::Zero();
  {
    const PlaneStrength& s = initial;
    Eigen::Matrix<double, M, M> coupling;
    Eigen::Matrix<double, M, 1> trial_values;
    for (int j = 0; j < M; ++j) {
      const Vector3 a = plane_gradient(planes[j], s.sin_friction);
      trial_values(j) = a.dot(trial) - 2.0 * s.cohesion * s.cos_friction;
      for (int i = 0; i < M; ++i) {
        coupling(j, i) = a.dot(stiffness * plane_gradient(planes[i], s.sin_dilation));
      }
    }
    const double determinant = coupling.determinant();
    if (!(std::abs(determinant) > 0.0)) return result;
    const Eigen::Matrix<double, M, 1> multipliers = coupling.inverse() * trial_values;
    Vector3 plastic = Vector3::Zero();
    for (int i = 0; i < M; ++i) {
      x(i) = multipliers(i);
      plastic += multipliers(i) * plane_gradient(planes[i], s.sin_dilation);
    }
    const Vector3 deviatoric = plastic - Vector3::Constant(plastic.sum() / 3.0);
    x(M) = kappa_old + std::sqrt(2.0 / 3.0 * deviatoric.squaredNorm());
    // Without softening the start is the return; its check, the first iteration below, only
    // confirms the residual. The same bits as that iteration's exit, without its Jacobian.
    if (!parameters.softening && !linearise) {
      Vector3 stress = trial;
      for (int i = 0; i < M; ++i)
        stress -= x(i) * (stiffness * plane_gradient(planes[i], s.sin_dilation));
      bool small = stress.allFinite() && std::isfinite(x(M));
      for (int j = 0; j < M; ++j) {
        const double residual = plane_gradient(planes[j], s.sin_friction).dot(stress) -
                                2.0 * s.cohesion * s.cos_friction;
        small = small && std::abs(residual) <= kNewtonTolerance * scale;
      }
      if (small) {
        result.stress = stress;
        result.plastic_strain = plastic;
        for (int i = 0; i < M; ++i) result.multipliers[i] = x(i);
        result.kappa = x(M);
        result.converged = true;
        return result;
      }
    }
  }

  MatrixX jacobian;
  Vector3 flow_stiffness[M];
  Vector3 stress_kappa_rate;
  bool polished = false;
  for (int iteration = 0;; ++iteration) {
    const double kappa = x(M);
    const PlaneStrength s = constant ? initial : plane_strength(parameters, kappa);
    Vector3 plastic = Vector3::Zero();
    Vector3 plastic_kappa_rate = Vector3::Zero();
    Vector3 flow[M];
    for (int i = 0; i < M; ++i) {
      flow[i] = plane_gradient(planes[i], s.sin_dilation);
      flow_stiffness[i] = stiffness * flow[i];
      plastic += x(i) * flow[i];
      plastic_kappa_rate += x(i) * plane_gradient_rate(planes[i]) * s.d_sin_dilation;
    }
    Vector3 stress = trial;
    for (int i = 0; i < M; ++i) stress -= x(i) * flow_stiffness[i];
    stress_kappa_rate = -(stiffness * plastic_kappa_rate);

    VectorX residual;
    const double cohesion_term = 2.0 * s.cohesion * s.cos_friction;
    const double cohesion_term_rate =
        2.0 * (s.d_cohesion * s.cos_friction + s.cohesion * s.d_cos_friction);
    for (int j = 0; j < M; ++j) {
      const Vector3 a = plane_gradient(planes[j], s.sin_friction);
      residual(j) = a.dot(stress) - cohesion_term;
      for (int i = 0; i < M; ++i) jacobian(j, i) = -a.dot(flow_stiffness[i]);
      jacobian(j, M) = a.dot(stress_kappa_rate) +
                       plane_gradient_rate(planes[j]).dot(stress) * s.d_sin_friction -
                       cohesion_term_rate;
    }
    const Vector3 deviatoric = plastic - Vector3::Constant(plastic.sum() / 3.0);
    const double equivalent = std::sqrt(2.0 / 3.0 * deviatoric.squaredNorm());
    residual(M) = kappa - kappa_old - equivalent;
    for (int i = 0; i < M; ++i) {
      jacobian(M, i) = equivalent > 0.0 ? -2.0 / 3.0 * deviatoric.dot(flow[i]) / equivalent : 0.0;
    }
    jacobian(M, M) =
        1.0 -
        (equivalent > 0.0 ? 2.0 / 3.0 * deviatoric.dot(plastic_kappa_rate) / equivalent : 0.0);

    if (!residual.allFinite() || !jacobian.allFinite()) return result;
    bool small = std::abs(residual(M)) <=
                 kNewtonTolerance * std::abs(kappa - kappa_old) + 4e-16 * std::abs(kappa);
    for (int j = 0; j < M; ++j) small = small && std::abs(residual(j)) <= kNewtonTolerance * scale;
    // One more Newton step once the tolerance is met takes the residual to round-off.
    if (small && (polished || !parameters.softening)) {
      result.stress = stress;
      result.plastic_strain = plastic;
      for (int i = 0; i < M; ++i) result.multipliers[i] = x(i);
      result.kappa = kappa;
      result.iterations = iteration;
      result.converged = true;
      break;
    }
    if (iteration >= kMaxNewton || !(std::abs(jacobian.determinant()) > 0.0)) return result;
    polished = small;
    x -= jacobian.inverse() * residual;
    x(M) = std::max(x(M), kappa_old);
  }

  if (!linearise) return result;
  // Consistent linearisation at the converged point: d x / d trial = -J^-1 dR/d trial, where
  // dF_j/d trial = a_j and the kappa equation does not depend on the trial stress.
  const PlaneStrength s = constant ? initial : plane_strength(parameters, result.kappa);
  Eigen::Matrix<double, M + 1, 3> residual_rate = Eigen::Matrix<double, M + 1, 3>::Zero();
  for (int j = 0; j < M; ++j) {
    residual_rate.row(j) = plane_gradient(planes[j], s.sin_friction).transpose();
  }
  const Eigen::Matrix<double, M + 1, 3> solution_rate = -(jacobian.inverse() * residual_rate);
  Matrix3 rate = Matrix3::Identity();
  for (int i = 0; i < M; ++i) rate -= flow_stiffness[i] * solution_rate.row(i);
  rate += stress_kappa_rate * solution_rate.row(M);
  result.stress_rate = rate;
  return result;
}

PrincipalReturn return_to_apex(const MohrCoulombParameters& parameters, const Vector3& trial,
                               double kappa_old, const PlaneStrength& initial) {
  const ElasticConstants& elastic = parameters.elastic;
  const double mean = trial.sum() / 3.0;
  const Vector3 deviatoric = trial - Vector3::Constant(mean);
  const double norm = deviatoric.norm();
  const double equivalent_rate = std::sqrt(2.0 / 3.0) / (2.0 * elastic.shear);
  PrincipalReturn result;
  result.kappa = kappa_old + equivalent_rate * norm;
  const MohrCoulombStrength s = strength_at(parameters, result.kappa);
  const bool constant = constant_strength(parameters);
  const double sin_friction = constant ? initial.sin_friction : std::sin(s.friction);
  const double cotangent = (constant ? initial.cos_friction : std::cos(s.friction)) / sin_friction;
  const double apex = s.cohesion * cotangent;
  result.stress = Vector3::Constant(apex);
  result.plastic_strain =
      deviatoric / (2.0 * elastic.shear) + Vector3::Constant((mean - apex) / (3.0 * elastic.bulk));
  // d apex / d kappa, times d kappa / d trial = equivalent_rate * s_trial / |s_trial|.
  const double apex_rate =
      s.cohesion_rate * cotangent - s.cohesion * s.friction_rate / (sin_friction * sin_friction);
  result.stress_rate = Matrix3::Zero();
  if (norm > 0.0 && apex_rate != 0.0) {
    result.stress_rate =
        Vector3::Ones() * (apex_rate * equivalent_rate / norm * deviatoric.transpose());
  }
  result.converged = true;
  return result;
}

// Mandel tangent of the isotropic tensor function sigma(trial) times the elastic stiffness:
// sum_km (A D)_km M_k M_m^T + sum_k<l 2G theta_kl N_kl N_kl^T, with M_k = v_k v_k^T,
// N_kl = (v_k v_l^T + v_l v_k^T)/sqrt 2 and theta_kl = (sigma_k - sigma_l)/(lambda_k - lambda_l),
// or its coalescence limit A_kk - A_kl when the trial eigenvalues (nearly) coincide.
Matrix6 spectral_tangent(const ElasticConstants& elastic, const Spectral& trial,
                         const PrincipalReturn& principal, double scale) {
  const Matrix3 principal_tangent = principal.stress_rate * principal_stiffness(elastic);
  Vector6 dyads[3];
  for (int k = 0; k < 3; ++k) {
    dyads[k] = mandel_from_tensor(trial.vectors.col(k) * trial.vectors.col(k).transpose());
  }
  Matrix6 tangent = Matrix6::Zero();
  for (int k = 0; k < 3; ++k) {
    for (int m = 0; m < 3; ++m)
      tangent += principal_tangent(k, m) * dyads[k] * dyads[m].transpose();
  }
  constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (const auto& pair : kPairs) {
    const int k = pair[0], l = pair[1];
    const double gap = trial.values(k) - trial.values(l);
    const double theta = std::abs(gap) > kRepeatedGap * scale
                             ? (principal.stress(k) - principal.stress(l)) / gap
                             : principal.stress_rate(k, k) - principal.stress_rate(k, l);
    const Matrix3 outer = trial.vectors.col(k) * trial.vectors.col(l).transpose();
    const Vector6 shear = mandel_from_tensor(outer + outer.transpose()) / std::sqrt(2.0);
    tangent += 2.0 * elastic.shear * theta * shear * shear.transpose();
  }
  return tangent;
}

// Margin of the main-plane value, relative to the stress, below which a plane trial is elastic
// whatever the 3x3 decomposition finds: its closed-form eigenvalues are off by up to ~2e-8 of the
// stress (kMohrCoulombAmbiguousBand), the 2x2 closed form below by a few round-offs.
constexpr double kClearlyElastic = 1e-4;

// A trial without out-of-plane shears (plane strain, the x-y plane) has sigma_zz and the two
// principal stresses of its in-plane block as principal stresses. When their main-plane value is
// below the surface by kClearlyElastic of the stress, the full return would take the elastic
// branch too, and that branch needs neither the principal values nor the directions: the same
// result without the 3x3 eigen-decomposition.
bool clearly_elastic_plane(const Vector6& trial, double sin_friction, double cohesion_cos,
                           double cohesion) {
  if (trial(3) != 0.0 || trial(4) != 0.0) return false;
  const double centre = 0.5 * (trial(0) + trial(1));
  const double half_difference = 0.5 * (trial(0) - trial(1));
  const double shear = trial(5) * std::sqrt(0.5);  // Mandel: sqrt(2) sigma_xy
  const double radius = std::sqrt(half_difference * half_difference + shear * shear);
  const double major = std::max(centre + radius, trial(2));
  const double minor = std::min(centre - radius, trial(2));
  const double scale = std::max({std::abs(major), std::abs(minor), cohesion, 1e-300});
  return principal_plane(major, minor, sin_friction, cohesion_cos) <= -kClearlyElastic * scale;
}

bool ordered(const Vector3& stress, double tolerance) {
  return stress(0) >= stress(1) - tolerance && stress(1) >= stress(2) - tolerance;
}

// Every flow direction has a non-negative trace (2 sin psi), so an apex return is admissible
// only if its plastic strain is not compressive in volume: the trial's mean stress at or beyond
// the apex. Without this test a trial on the surface whose plane return was rejected at
// round-off would jump to the apex.
bool in_apex_region(const Vector3& trial, const PrincipalReturn& apex, double scale) {
  return trial.sum() / 3.0 >= apex.stress(0) - kYieldTolerance * scale;
}

bool non_negative(const PrincipalReturn& r, int count) {
  const double largest = std::max(r.multipliers[0], r.multipliers[1]);
  for (int i = 0; i < count; ++i) {
    if (r.multipliers[i] < -1e-12 * largest) return false;
  }
  return true;
}

// An edge return is tried before the plane return only where the plane return is certain to
// leave the sextant: its closed-form start (the multiplier at the step-start strength) leaves it
// by at least half of the plastic correction across that edge and by kPlaneRejectedMargin of the
// stress. Without softening the start is the plane return (its Newton stops there or moves by
// rounding); with softening the Newton changes the multiplier by the strength's change over the
// step, and rejection stays certain unless that change removes half the correction.
constexpr double kPlaneRejectedMargin = 1e-6;

bool plane_return_leaves_sextant(const MohrCoulombParameters& parameters, const Vector3& trial,
                                 const PlaneStrength& s, double scale) {
  const Vector3 gradient = plane_gradient(0, s.sin_friction);
  const Vector3 flow_stiffness =
      principal_stiffness(parameters.elastic) * plane_gradient(0, s.sin_dilation);
  const double multiplier =
      (gradient.dot(trial) - 2.0 * s.cohesion * s.cos_friction) / gradient.dot(flow_stiffness);
  if (!(multiplier > 0.0)) return false;
  const Vector3 stress = trial - multiplier * flow_stiffness;
  const auto certain = [&](int upper, int lower) {
    const double correction = multiplier * (flow_stiffness(upper) - flow_stiffness(lower));
    const double violation = stress(lower) - stress(upper);
    return violation >= 0.5 * correction && violation >= kPlaneRejectedMargin * scale;
  };
  return certain(0, 1) || certain(1, 2);
}

}  // namespace

bool mohr_coulomb_strength_is_constant(const MohrCoulombParameters& parameters) {
  return !parameters.softening || parameters.softening_rate == 0.0;
}

MohrCoulombConstantTrigonometry mohr_coulomb_constant_trigonometry(
    const MohrCoulombParameters& parameters) {
  const MohrCoulombStrength s = strength_at(parameters, 0.0);
  MohrCoulombConstantTrigonometry t;
  t.sin_friction = std::sin(s.friction);
  t.cos_friction = std::cos(s.friction);
  t.sin_dilation = std::sin(s.dilation);
  return t;
}

UpdateReport mohr_coulomb_return_mapping(const MohrCoulombParameters& parameters,
                                         const MaterialState& before,
                                         const Vector6& strain_increment, MaterialState& after,
                                         Matrix6* tangent, MohrCoulombReturnDetail* detail,
                                         Region previous_region,
                                         const MohrCoulombConstantTrigonometry* constant) {
  after = before;
  const Vector6 trial_stress =
      elastic_predictor(parameters.elastic, before.stress, strain_increment);
  const double kappa_old = before.internal[0];
  const MohrCoulombStrength start = strength_at(parameters, kappa_old);
  // Three of the update's few transcendental calls, the same at every step of a constant strength.
  const double sin_friction = constant ? constant->sin_friction : std::sin(start.friction);
  const double cos_friction = constant ? constant->cos_friction : std::cos(start.friction);
  const double cohesion_cos = start.cohesion * cos_friction;
  const auto main_plane_value = [&](const Vector3& principal) {
    return principal_plane(principal(0), principal(2), sin_friction, cohesion_cos);
  };
  // The detail wants the trial's principal stresses, which the shortcut does not compute.
  if (!detail &&
      clearly_elastic_plane(trial_stress, sin_friction, cohesion_cos, parameters.cohesion_peak)) {
    after.stress = trial_stress;
    if (tangent) *tangent = elastic_stiffness(parameters.elastic);
    return {Region::elastic, 0, true};
  }
  Spectral spectral = spectral_decomposition(trial_stress);
  const double scale =
      std::max({spectral.values.cwiseAbs().maxCoeff(), parameters.cohesion_peak, 1e-300});
  double main_trial = main_plane_value(spectral.values);
  // The closed-form eigensolver loses ~sqrt(round-off) where two principal stresses coincide,
  // which is where edge returns land; near the surface the elastic/plastic decision needs the
  // iterative one, or a state on an edge fed back with a zero increment is returned again.
  if (std::abs(main_trial) <= kMohrCoulombAmbiguousBand * scale) {
    spectral = spectral_decomposition_accurate(trial_stress);
    main_trial = main_plane_value(spectral.values);
  }
  const Vector3& trial = spectral.values;
  if (detail) {
    *detail = MohrCoulombReturnDetail{};
    detail->trial_principal = trial;
    detail->stress_principal = trial;
  }

  if (main_trial <= kYieldTolerance * scale) {
    after.stress = trial_stress;
    if (tangent) *tangent = elastic_stiffness(parameters.elastic);
    return {Region::elastic, 0, true};
  }

  // Standard selection: main plane; if its return leaves the sextant, the edge the geometric test
  // points to, then the other edge; the apex when no plane or edge return is admissible. A return
  // whose Newton failed does not count as inadmissible: the apex is only taken when every other
  // return converged and was rejected.
  const double order_tolerance = 1e-12 * scale;
  constexpr int kPlane[1] = {0};
  constexpr int kRightEdge[2] = {0, 1};
  constexpr int kLeftEdge[2] = {0, 2};
  PrincipalReturn chosen;
  MohrCoulombReturn kind = MohrCoulombReturn::apex;
  bool all_converged = true;
  bool found = false;
  int iterations = 0, tried = 0;

  // The strength at the step start, shared by the closed-form starts of every return tried and,
  // when it does not depend on kappa, by all their iterations and the apex.
  const PlaneStrength initial =
      plane_strength(start, sin_friction, cos_friction,
                     constant ? constant->sin_dilation : std::sin(start.dilation));
  const bool linearise = tangent != nullptr;
  const auto try_edges = [&] {
    const double sin_dilation = initial.sin_dilation;
    const bool right_first =
        (1.0 - sin_dilation) * trial(0) - 2.0 * trial(1) + (1.0 + sin_dilation) * trial(2) > 0.0;
    for (int attempt = 0; attempt < 2 && !found; ++attempt) {
      const bool right = (attempt == 0) == right_first;
      const PrincipalReturn edge = return_to_planes(
          parameters, trial, right ? kRightEdge : kLeftEdge, kappa_old, initial, scale, linearise);
      ++tried;
      iterations += edge.iterations;
      all_converged = all_converged && edge.converged;
      const bool sextant = right ? edge.stress(0) >= edge.stress(1) - order_tolerance
                                 : edge.stress(1) >= edge.stress(2) - order_tolerance;
      if (edge.converged && non_negative(edge, 2) && sextant) {
        chosen = edge;
        kind = right ? MohrCoulombReturn::right_edge : MohrCoulombReturn::left_edge;
        found = true;
      }
    }
  };
  // After an edge step the next is usually on the edge too: there the plane return, certain to be
  // rejected, is not tried. When no edge return is admissible the standard sequence runs whole,
  // so the choice is always that of the standard sequence.
  if (previous_region == Region::edge &&
      plane_return_leaves_sextant(parameters, trial, initial, scale)) {
    try_edges();
    if (!found) iterations = 0, all_converged = true;
  }
  if (!found) {
    const PrincipalReturn plane =
        return_to_planes(parameters, trial, kPlane, kappa_old, initial, scale, linearise);
    ++tried;
    iterations += plane.iterations;
    all_converged = all_converged && plane.converged;
    if (plane.converged && non_negative(plane, 1) && ordered(plane.stress, order_tolerance)) {
      chosen = plane;
      kind = MohrCoulombReturn::plane;
      found = true;
    }
    if (!found) try_edges();
  }
  if (!found && all_converged) {
    chosen = return_to_apex(parameters, trial, kappa_old, initial);
    ++tried;
    kind = MohrCoulombReturn::apex;
    found = in_apex_region(trial, chosen, scale);
  }
  if (detail) detail->returns_tried = tried;
  if (!found || !chosen.stress.allFinite()) {
    after = before;
    if (tangent) *tangent = elastic_stiffness(parameters.elastic);
    return {Region::plane, iterations, false};
  }

  if (kind == MohrCoulombReturn::apex) {
    // Hydrostatic whatever the trial's axes: rotating it back with eigenvectors of a trial with a
    // repeated eigenvalue (closed-form, orthonormal only to about sqrt(round-off)) left shears
    // and a yield value of 1e-8 of the stress (found by fuzzing, docs/robustness.md).
    after.stress.setZero();
    after.stress.head<3>() = chosen.stress;
  } else {
    after.stress = reconstruct(chosen.stress, spectral.vectors);
  }
  after.internal[0] = chosen.kappa;
  if (tangent) *tangent = spectral_tangent(parameters.elastic, spectral, chosen, scale);
  if (detail) {
    detail->kind = kind;
    detail->multipliers[0] = chosen.multipliers[0];
    detail->multipliers[1] = chosen.multipliers[1];
    detail->stress_principal = chosen.stress;
    detail->plastic_strain_principal = chosen.plastic_strain;
  }
  const Region region = kind == MohrCoulombReturn::plane  ? Region::plane
                        : kind == MohrCoulombReturn::apex ? Region::apex
                                                          : Region::edge;
  return {region, iterations, true};
}

}  // namespace shearband
