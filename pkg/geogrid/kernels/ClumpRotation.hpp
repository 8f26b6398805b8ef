// The rotational stiffness of a rigid body (a clump) about its centre of mass from its contact
// springs, and the largest angular frequency it gives the body. Plain functions on Eigen
// types; no YADE.
//
// A contact at branch d (contact point minus the body's centre) with unit normal n, normal
// stiffness kn and shear stiffness ks resists a small rotation dtheta of the body about its
// centre: the contact point moves by du = dtheta x d = -[d]x dtheta, the spring pushes back
// with F = -S du, S = kn n n^T + ks (1 - n n^T), and its moment about the centre is
// M = d x F = -K dtheta with
//     K = [d]x^T S [d]x = (kn - ks) (d x n)(d x n)^T + ks (|d|^2 1 - d d^T).
// A contact moment stiffness (twist kt about n, rolling kr about the other axes) adds
// (kt - kr) n n^T + kr 1. Summed over the contacts, K and the principal inertia J give the
// body's largest squared angular frequency, the largest eigenvalue of J^-1/2 R^T K R J^-1/2
// (R: the rotation from the principal frame to the global one).
//
// YADE's GlobalStiffnessTimeStepper counts a clump's rotation from its members' contacts about
// each member's own centre, ks r^2 per contact, where a normal spring has no lever arm; about
// the clump's centre the same springs act at the lever arms d, so its estimate may be several
// times too soft for clumps whose contacts lie far from their centres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace geogrid {
namespace rotation {

	using Vec3 = Eigen::Matrix<double, 3, 1>;
	using Mat3 = Eigen::Matrix<double, 3, 3>;

	// The rotational stiffness about the body's centre of one contact spring [N m / rad].
	inline Mat3 contactStiffness(const Vec3& branch, const Vec3& normal, double kn, double ks)
	{
		const Vec3 dn = branch.cross(normal);
		return (kn - ks) * dn * dn.transpose() + ks * (branch.squaredNorm() * Mat3::Identity() - branch * branch.transpose());
	}

	// ... of a contact's moment springs: twist kt about the normal, rolling kr about the others.
	inline Mat3 momentStiffness(const Vec3& normal, double kt, double kr)
	{
		return (kt - kr) * normal * normal.transpose() + kr * Mat3::Identity();
	}

	// The largest squared angular frequency [rad^2/s^2] of a body of principal inertia
	// `inertia` (all > 0) whose principal frame is rotated by R into the global one, held by the
	// global-frame rotational stiffness K. 0 without stiffness.
	inline double largestOmega2(const Mat3& K, const Vec3& inertia, const Mat3& R)
	{
		const Vec3 s = inertia.cwiseInverse().cwiseSqrt();
		const Mat3 M = s.asDiagonal() * (R.transpose() * K * R) * s.asDiagonal();
		Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
		return std::max(0.0, es.eigenvalues().maxCoeff());
	}

} // namespace rotation
} // namespace geogrid
