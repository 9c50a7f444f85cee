// Symmetric second-order tensors as 6-vectors, fourth-order tensors as 6x6 matrices, and the
// invariants the models are written in.
//
// Convention (DESIGN.md §2): components ordered xx, yy, zz, yz, xz, xy; tension positive.
// Inside the library every 6-vector and 6x6 matrix is in Mandel form (shears carry a factor
// sqrt(2)), so that the Euclidean inner product of two 6-vectors is the double contraction of
// the tensors and a symmetric operator is a symmetric matrix. Tensor components (what users
// read and write) are converted at the boundaries with the functions below and nowhere else.
#pragma once

#include <Eigen/Dense>

namespace shearband {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

// The names of the six components in that order, for column names and messages.
inline constexpr const char* kComponentNames[6] = {"xx", "yy", "zz", "yz", "xz", "xy"};

// Mandel <-> tensor components (xx, yy, zz, yz, xz, xy with tensor shears, not engineering).
// Inline: the SPH engine converts every particle's stress and strain increment at every stage.
inline Vector6 mandel_weights() {
  constexpr double kSqrt2 = 1.41421356237309504880;
  Vector6 weights;
  weights << 1.0, 1.0, 1.0, kSqrt2, kSqrt2, kSqrt2;
  return weights;
}
inline Vector6 mandel_from_components(const Vector6& components) {
  return components.cwiseProduct(mandel_weights());
}
inline Vector6 components_from_mandel(const Vector6& mandel) {
  return mandel.cwiseQuotient(mandel_weights());
}
inline Vector6 mandel_from_tensor(const Matrix3& tensor) {
  // Each component is the mean of the tensor's two entries at (row, column) and (column, row).
  Vector6 components;
  components << tensor(0, 0), tensor(1, 1), tensor(2, 2), 0.5 * (tensor(1, 2) + tensor(2, 1)),
      0.5 * (tensor(0, 2) + tensor(2, 0)), 0.5 * (tensor(0, 1) + tensor(1, 0));
  return mandel_from_components(components);
}
inline Matrix3 tensor_from_mandel(const Vector6& mandel) {
  const Vector6 c = components_from_mandel(mandel);
  Matrix3 tensor;
  tensor << c(0), c(5), c(4),  //
      c(5), c(1), c(3),        //
      c(4), c(3), c(2);
  return tensor;
}

// A Mandel tangent (dsigma^ = D^ deps^) as D_ij = d sigma_i / d eps_j in tensor components,
// the form `shearband step --tangent` prints.
Matrix6 component_tangent_from_mandel(const Matrix6& mandel_tangent);
Matrix6 mandel_tangent_from_components(const Matrix6& component_tangent);

// Second-order identity in Mandel form, and the fourth-order projectors.
Vector6 identity6();
Matrix6 volumetric_projector();  // (1/3) I (x) I
Matrix6 deviatoric_projector();  // I_sym - (1/3) I (x) I
Vector6 deviator(const Vector6& mandel);
double trace(const Vector6& mandel);

// Stress invariants. J2 = s:s/2, J3 = det(s); p = -I1/3 and q = sqrt(3 J2) in soil-mechanics
// signs (DESIGN.md §2).
struct Invariants {
  double I1 = 0.0;
  double J2 = 0.0;
  double J3 = 0.0;
  double p = 0.0;
  double q = 0.0;
  double lode = 0.0;          // radians, Eq 3.56, in [0, pi/3]; 0 when the deviator vanishes
  bool lode_defined = false;  // false when J2 is too small for the Lode angle to mean anything
};
Invariants invariants(const Vector6& mandel);

// Lode angle of Eq 3.56, theta = acos(1.5 sqrt(3) J3 / J2^1.5) / 3, in [0, pi/3]. With this
// definition theta = 0 on the extension meridian (sigma_1 > sigma_2 = sigma_3 in tension-positive
// order) and pi/3 on the compression meridian. The deviator is treated as zero when
// J2 <= (relative_floor * |sigma|)^2, and then theta = 0 is returned.
double lode_angle(double J2, double J3, double scale_squared = 0.0);

// Spectral decomposition of a symmetric 3x3 tensor with Eigen's closed-form solver, or, for a
// tensor without out-of-plane shear (mandel(3) = mandel(4) = 0: plane strain), the in-plane
// closed form, accurate to round-off also at repeated values. Values are sorted descending
// (sigma_1 >= sigma_2 >= sigma_3 with tension positive); columns of vectors are the matching
// unit eigenvectors, a right-handed orthonormal basis.
struct Spectral {
  Vector3 values;
  Matrix3 vectors;
};
Spectral spectral_decomposition(const Vector6& mandel);
// The same result from Eigen's iterative (QL) solver (the in-plane closed form without
// out-of-plane shear), whose eigenvalues are accurate to
// round-off of |sigma| also at (near) repeated eigenvalues, where the closed form above loses up
// to half the digits (errors of order sqrt(eps) |sigma|). For the rate form that the reference
// integrates: its edge and apex surfaces are differences of nearly equal eigenvalues.
Spectral spectral_decomposition_accurate(const Vector6& mandel);
Vector6 reconstruct(const Vector3& values, const Matrix3& vectors);

// Rotation of a Mandel vector by a 3x3 rotation R: sigma' = R sigma R^T.
Vector6 rotate(const Vector6& mandel, const Matrix3& rotation);
// The 6x6 Mandel matrix of that rotation, so that rotate(v, R) = mandel_rotation(R) * v.
Matrix6 mandel_rotation(const Matrix3& rotation);

}  // namespace shearband
