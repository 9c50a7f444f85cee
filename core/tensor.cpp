#include "core/tensor.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/constants.hpp"

namespace shearband {

Matrix6 component_tangent_from_mandel(const Matrix6& mandel_tangent) {
  // sigma_i = sigma^_i / w_i and eps^_j = w_j eps_j, so D_ij = D^_ij w_j / w_i.
  const Vector6 w = mandel_weights();
  Matrix6 result;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) result(i, j) = mandel_tangent(i, j) * w(j) / w(i);
  }
  return result;
}

Matrix6 mandel_tangent_from_components(const Matrix6& component_tangent) {
  const Vector6 w = mandel_weights();
  Matrix6 result;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) result(i, j) = component_tangent(i, j) * w(i) / w(j);
  }
  return result;
}

Vector6 identity6() {
  Vector6 identity;
  identity << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0;
  return identity;
}

Matrix6 volumetric_projector() {
  const Vector6 identity = identity6();
  return identity * identity.transpose() / 3.0;
}

Matrix6 deviatoric_projector() {
  return Matrix6::Identity() - volumetric_projector();
}

double trace(const Vector6& mandel) {
  return mandel(0) + mandel(1) + mandel(2);
}

Vector6 deviator(const Vector6& mandel) {
  Vector6 s = mandel;
  const double mean = trace(mandel) / 3.0;
  s(0) -= mean;
  s(1) -= mean;
  s(2) -= mean;
  return s;
}

double lode_angle(double J2, double J3, double scale_squared) {
  // Below this floor the deviator is round-off and its direction is meaningless.
  const double floor = 1e-28 * std::max(scale_squared, 1e-300);
  if (!(J2 > floor) || J2 <= 0.0) return 0.0;
  double argument = 1.5 * std::sqrt(3.0) * J3 / std::pow(J2, 1.5);
  argument = std::clamp(argument, -1.0, 1.0);
  return std::acos(argument) / 3.0;
}

Invariants invariants(const Vector6& mandel) {
  Invariants result;
  result.I1 = trace(mandel);
  const Vector6 s = deviator(mandel);
  result.J2 = 0.5 * s.squaredNorm();
  result.J3 = tensor_from_mandel(s).determinant();
  result.p = -result.I1 / 3.0;
  result.q = std::sqrt(3.0 * result.J2);
  const double scale_squared = mandel.squaredNorm();
  result.lode_defined = result.J2 > 1e-28 * std::max(scale_squared, 1e-300);
  result.lode = result.lode_defined ? lode_angle(result.J2, result.J3, scale_squared) : 0.0;
  (void)kPi;
  return result;
}

namespace {

// The columns of `vectors` ordered by descending value, made right-handed.
Spectral sorted_spectral(const Vector3& values, const Matrix3& vectors, const int (&order)[3]) {
  Spectral result;
  for (int i = 0; i < 3; ++i) {
    result.values(i) = values(order[i]);
    result.vectors.col(i) = vectors.col(order[i]);
  }
  if (result.vectors.determinant() < 0.0) result.vectors.col(2) *= -1.0;
  return result;
}

// A tensor with no out-of-plane shear (every plane-strain state) has e_z as an eigenvector and
// the in-plane block's eigenpairs in closed form: lambda = m +- r with r = sqrt(d^2 + c^2)
// computed from the block's half difference d and shear c directly, so the values are accurate
// to round-off of |sigma| also where they nearly coincide (the 3x3 closed form loses half the
// digits there), and the direction's cosine and sine come from the double angle without
// cancellation. About a fifth of the 3x3 solver's work.
Spectral plane_spectral_decomposition(const Vector6& mandel) {
  const double centre = 0.5 * (mandel(0) + mandel(1));
  const double half_difference = 0.5 * (mandel(0) - mandel(1));
  const double shear = mandel(5) * std::sqrt(0.5);  // Mandel: sqrt(2) sigma_xy
  const double radius = std::sqrt(half_difference * half_difference + shear * shear);
  double cosine = 1.0, sine = 0.0;  // of the major in-plane direction's angle to x
  if (radius > 0.0) {
    const double cos_double = half_difference / radius, sin_double = shear / radius;
    if (cos_double >= 0.0) {
      cosine = std::sqrt(0.5 * (1.0 + cos_double));
      sine = sin_double / (2.0 * cosine);
    } else {
      sine = std::copysign(std::sqrt(0.5 * (1.0 - cos_double)), sin_double);
      cosine = sin_double / (2.0 * sine);
    }
  }
  const Vector3 values(centre + radius, centre - radius, mandel(2));
  Matrix3 vectors;
  vectors << cosine, -sine, 0.0,  //
      sine, cosine, 0.0,          //
      0.0, 0.0, 1.0;
  static constexpr int kOutOfPlaneFirst[3] = {2, 0, 1}, kOutOfPlaneMiddle[3] = {0, 2, 1},
                       kOutOfPlaneLast[3] = {0, 1, 2};
  if (values(2) > values(0)) return sorted_spectral(values, vectors, kOutOfPlaneFirst);
  if (values(2) > values(1)) return sorted_spectral(values, vectors, kOutOfPlaneMiddle);
  return sorted_spectral(values, vectors, kOutOfPlaneLast);
}

bool without_out_of_plane_shear(const Vector6& mandel) {
  return mandel(3) == 0.0 && mandel(4) == 0.0;
}

}  // namespace

Spectral spectral_decomposition(const Vector6& mandel) {
  if (without_out_of_plane_shear(mandel)) return plane_spectral_decomposition(mandel);
  Eigen::SelfAdjointEigenSolver<Matrix3> solver;
  solver.computeDirect(tensor_from_mandel(mandel));
  // Eigen returns ascending order; the models want sigma_1 >= sigma_2 >= sigma_3.
  Spectral result;
  for (int i = 0; i < 3; ++i) {
    result.values(i) = solver.eigenvalues()(2 - i);
    result.vectors.col(i) = solver.eigenvectors().col(2 - i);
  }
  if (result.vectors.determinant() < 0.0) result.vectors.col(2) *= -1.0;
  return result;
}

Spectral spectral_decomposition_accurate(const Vector6& mandel) {
  if (without_out_of_plane_shear(mandel)) return plane_spectral_decomposition(mandel);
  Eigen::SelfAdjointEigenSolver<Matrix3> solver(tensor_from_mandel(mandel));
  Spectral result;
  for (int i = 0; i < 3; ++i) {
    result.values(i) = solver.eigenvalues()(2 - i);
    result.vectors.col(i) = solver.eigenvectors().col(2 - i);
  }
  if (result.vectors.determinant() < 0.0) result.vectors.col(2) *= -1.0;
  return result;
}

Vector6 reconstruct(const Vector3& values, const Matrix3& vectors) {
  return mandel_from_tensor(vectors * values.asDiagonal() * vectors.transpose());
}

Vector6 rotate(const Vector6& mandel, const Matrix3& rotation) {
  return mandel_from_tensor(rotation * tensor_from_mandel(mandel) * rotation.transpose());
}

Matrix6 mandel_rotation(const Matrix3& rotation) {
  Matrix6 result;
  for (int j = 0; j < 6; ++j) {
    result.col(j) = rotate(Vector6::Unit(j), rotation);
  }
  return result;
}

}  // namespace shearband
