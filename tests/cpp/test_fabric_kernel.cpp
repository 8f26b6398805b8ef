// Unit tests of the fabric kernel against known answers.
#include "FabricKernel.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace geogrid::fabric;

TEST(Fabric, HandBuiltContactsGiveTheTensorExactly)
{
	FabricAccumulator acc;
	acc.add(Vec3(0, 0, 2)); // normalised to z
	acc.add(Vec3(1, 0, 0));
	acc.add(Vec3(1, 1, 0));
	acc.add(Vec3(0, 0, -1));
	const Mat3 f = acc.tensor();
	Mat3       expected;
	expected << 1.5, 0.5, 0, 0.5, 0.5, 0, 0, 0, 2;
	expected /= 4;
	EXPECT_NEAR((f - expected).norm(), 0, 1e-15);
	EXPECT_NEAR(f.trace(), 1, 1e-15);
	EXPECT_THROW(acc.add(Vec3::Zero()), std::invalid_argument);
}

TEST(Fabric, IsotropicSampleGivesOneThirdWithinSamplingError)
{
	// Uniform directions: each F_ii has standard deviation sqrt(4/45 / N) ~ 9.4e-4 for
	// N = 1e5; 5 sigma = 4.7e-3.
	std::mt19937_64                  rng(42);
	std::normal_distribution<double> g;
	FabricAccumulator                acc;
	for (int i = 0; i < 100000; ++i)
		acc.add(Vec3(g(rng), g(rng), g(rng)));
	const Mat3 f = acc.tensor();
	EXPECT_NEAR((f - Mat3::Identity() / 3).cwiseAbs().maxCoeff(), 0, 4.7e-3);
}

TEST(Fabric, RigidRotationRotatesTheTensor)
{
	std::mt19937_64                  rng(7);
	std::normal_distribution<double> g;
	const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
	FabricAccumulator a, b;
	for (int i = 0; i < 1000; ++i) {
		const Vec3 n(g(rng), 0.3 * g(rng), 2 * g(rng));
		a.add(n);
		b.add(R * n);
	}
	EXPECT_NEAR((b.tensor() - R * a.tensor() * R.transpose()).norm(), 0, 1e-13);
	Vec3 va, vb;
	Mat3 da, db;
	principal(a.tensor(), va, da);
	principal(b.tensor(), vb, db);
	EXPECT_NEAR((va - vb).norm(), 0, 1e-13);
	EXPECT_GE(va[0], va[1]);
	EXPECT_GE(va[1], va[2]);
}

TEST(Polar, FourierFitRecoversKnownAnisotropyAndDirection)
{
	// Angles sampled from E(theta) = (1 + a cos 2 (theta - theta_r)) / 2 pi by rejection.
	// For N = 2e5 angles the standard error of a is about sqrt(2 / N) = 3.2e-3: 5 sigma =
	// 0.016; that of theta_r about 1 / (a sqrt(N / 2)) rad = 0.57 deg for a = 0.4: 5 sigma = 3 deg.
	const double a = 0.4, thetaR = 1.1; // 63 degrees
	std::mt19937_64 rng(3);
	std::uniform_real_distribution<double> u(0, 1);
	std::vector<double> angles;
	while (angles.size() < 200000) {
		const double t = 2 * pi * u(rng);
		if (u(rng) * (1 + a) <= 1 + a * std::cos(2 * (t - thetaR))) angles.push_back(t);
	}
	const double w = 10 * pi / 180;
	const std::vector<double> c = polarCounts(angles, w);
	ASSERT_EQ(c.size(), 36u);
	double total = 0;
	for (double x : c)
		total += x;
	EXPECT_EQ(total, 2 * 200000.0); // each normal counted in both directions
	const FourierFit f = fitFourier(c, w);
	EXPECT_NEAR(f.anisotropy, a, 0.016);
	EXPECT_NEAR(f.principalDirection, thetaR, 3 * pi / 180);
	EXPECT_THROW(polarCounts(angles, 0.3), std::invalid_argument);
}

TEST(Polar, PlaneAngleFromVerticalTowardsShearDirection)
{
	const Vec3 z(0, 0, 1), x(1, 0, 0);
	EXPECT_NEAR(planeAngle(Vec3(0, 0, 1), z, x), 0, 1e-15);
	EXPECT_NEAR(planeAngle(Vec3(1, 0, 0), z, x), pi / 2, 1e-15);
	EXPECT_NEAR(planeAngle(Vec3(0, 5, -1), z, x), pi, 1e-15); // y is out of the plane
	EXPECT_NEAR(planeAngle(Vec3(-1, 0, 1), z, x), 7 * pi / 4, 1e-15);
}

TEST(Polar, ForceWeightedHistogramRecoversTheWeightsAnisotropy)
{
	// Uniformly spread directions weighted by f(theta) = 1 + b cos 2 (theta - phi): the
	// weighted histogram is proportional to f, so its fit gives b and phi back. Angles are
	// a fine regular grid (7200 per turn, offset so that none lies on a bin edge), so the
	// only error is the discretisation: O(1e-4) in b against the exact integral.
	const double b = 0.3, phi = 0.4;
	std::vector<double> angles, weights;
	for (int i = 0; i < 7200; ++i) {
		const double t = (i + 0.5) * 2 * pi / 7200;
		angles.push_back(t);
		weights.push_back(1 + b * std::cos(2 * (t - phi)));
	}
	const double w = 10 * pi / 180;
	const auto   h = polarHistogram(angles, weights, w);
	double       total = 0, wsum = 0;
	for (double x : h)
		total += x;
	for (double x : weights)
		wsum += x;
	EXPECT_NEAR(total, 2 * wsum, 1e-9 * wsum);
	const FourierFit f = fitFourier(h, w);
	EXPECT_NEAR(f.anisotropy, b, 1e-4);
	EXPECT_NEAR(f.principalDirection, phi, 1e-4);
	EXPECT_THROW(polarHistogram(angles, { 1.0 }, w), std::invalid_argument);
}
