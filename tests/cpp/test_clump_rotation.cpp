// Unit tests of a rigid body's rotational stiffness about its centre from its contact springs,
// against hand solutions: a dumbbell on one spring, the moment of a small rotation, frame
// invariance.
#include "ClumpRotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

using namespace geogrid::rotation;

TEST(ClumpRotation, DumbbellOnOneSpringAtItsEnd)
{
	// two point masses m at x = +-a (J = 2 m a^2 about y and z; a tiny J about x), a vertical
	// contact spring at x = +a: rotation about y lifts that end, omega^2 = kn a^2 / (2 m a^2)
	const double m = 0.3, a = 0.02, kn = 4e6, ks = 1e6;
	const Mat3   K = contactStiffness(Vec3(a, 0, 0), Vec3(0, 0, 1), kn, ks);
	EXPECT_NEAR(K(1, 1), kn * a * a, 1e-12 * kn * a * a); // about y: the normal spring's lever arm
	EXPECT_NEAR(K(2, 2), ks * a * a, 1e-12 * ks * a * a); // about z: the shear spring's
	EXPECT_NEAR(K(0, 0), 0.0, 1e-12 * kn * a * a);        // about x: the end point does not move
	const double w2 = largestOmega2(K, Vec3(1, 2 * m * a * a, 2 * m * a * a), Mat3::Identity());
	EXPECT_NEAR(w2, kn / (2 * m), 1e-9 * kn / (2 * m));
}

TEST(ClumpRotation, MomentOfASmallRotationIsThatOfTheSprings)
{
	// K dtheta against the moment about the centre of the springs' forces for the displacement
	// dtheta x d of the contact point, for random contacts
	std::mt19937                           rng(3);
	std::uniform_real_distribution<double> u(-1, 1);
	for (int k = 0; k < 1000; ++k) {
		const Vec3   d(u(rng), u(rng), u(rng)), n = Vec3(u(rng), u(rng), u(rng)).normalized(), th = 1e-3 * Vec3(u(rng), u(rng), u(rng));
		const double kn = 1 + std::abs(u(rng)), ks = std::abs(u(rng));
		const Vec3   du = th.cross(d);
		const Vec3   F  = -(kn * n * n.dot(du) + ks * (du - n * n.dot(du)));
		const Vec3   M  = d.cross(F);
		EXPECT_LT((M + contactStiffness(d, n, kn, ks) * th).norm(), 1e-12 * (1 + M.norm()));
	}
}

TEST(ClumpRotation, TheFrequencyDoesNotDependOnTheFrame)
{
	// a body with a few contacts, and the same body and contacts rotated as a whole: the same
	// largest frequency, with the principal frame rotated along
	std::mt19937                           rng(11);
	std::uniform_real_distribution<double> u(-1, 1);
	const Vec3                             J(2e-6, 3e-6, 5e-6);
	Mat3                                   K = Mat3::Zero(), Kr = Mat3::Zero();
	const Mat3 Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
	for (int k = 0; k < 6; ++k) {
		const Vec3 d = 0.01 * Vec3(u(rng), u(rng), u(rng)), n = Vec3(u(rng), u(rng), u(rng)).normalized();
		K += contactStiffness(d, n, 2e6, 1e6) + momentStiffness(n, 3, 5);
		Kr += contactStiffness(Q * d, Q * n, 2e6, 1e6) + momentStiffness(Q * n, 3, 5);
	}
	const double w2 = largestOmega2(K, J, Mat3::Identity()), w2r = largestOmega2(Kr, J, Q);
	EXPECT_GT(w2, 0);
	EXPECT_NEAR(w2r, w2, 1e-9 * w2);
	EXPECT_EQ(largestOmega2(Mat3::Zero(), J, Q), 0.0);
}
