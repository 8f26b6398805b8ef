// Unit tests of the collider's reach criterion: it may never call "cannot touch" a pair that
// can touch before the next collider run, and it is sharp (the bound is attained).
#include "VerletReach.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace geogrid::verlet;

TEST(VerletReach, NeverMissesAPairThatTouchesWithinTheSweep)
{
	// Random pairs and random motions of each centre within its sweep cube |d|_inf < s (what
	// NewtonIntegrator allows between collider runs): whenever the moved spheres touch, the
	// criterion evaluated at the run must have said "may touch".
	std::mt19937                           rng(7);
	std::uniform_real_distribution<double> u(-1, 1), pos(0, 1);
	long                                   touching = 0;
	for (int k = 0; k < 200000; ++k) {
		const double R1 = 0.002 + 0.01 * pos(rng), R2 = 0.002 + 0.01 * pos(rng);
		const double s1 = 0.003 * pos(rng), s2 = 0.003 * pos(rng);
		const Vec3   p1(u(rng), u(rng), u(rng));
		const Vec3   dir = Vec3(u(rng), u(rng), u(rng)).normalized();
		const Vec3   p2  = p1 + dir * (R1 + R2 + 2 * (s1 + s2) * (1 + u(rng)));
		// the worst motion for the pair is towards each other along the diagonals; sample
		// motions biased towards it as well as uniformly
		Vec3 d1(u(rng) * s1, u(rng) * s1, u(rng) * s1), d2(u(rng) * s2, u(rng) * s2, u(rng) * s2);
		if (k % 2) {
			const Vec3 sgn = (p2 - p1).unaryExpr([](double x) { return x > 0 ? 1.0 : -1.0; });
			d1             = 0.999999 * s1 * sgn;
			d2             = -0.999999 * s2 * sgn;
		}
		const bool touches = ((p2 + d2) - (p1 + d1)).norm() <= R1 + R2;
		touching += touches;
		if (touches) {
			ASSERT_TRUE(mayTouch(p1, reach(R1, s1), p2, reach(R2, s2))) << "pair " << k;
		}
	}
	EXPECT_GT(touching, 1000); // the sample did exercise the criterion
}

TEST(VerletReach, BoundIsSharp)
{
	// Two spheres on a body diagonal, each moving by s along every axis towards the other,
	// close by sqrt(3) (s1 + s2): the criterion's reach, no more, no less.
	const double R1 = 0.004, R2 = 0.007, s1 = 0.001, s2 = 0.0005;
	const Vec3   diag = Vec3(1, 1, 1).normalized();
	const double full = R1 + R2 + sqrt3 * (s1 + s2);
	const Vec3   p1   = Vec3::Zero();
	EXPECT_TRUE(mayTouch(p1, reach(R1, s1), p1 + diag * full * (1 - 1e-6), reach(R2, s2)));
	EXPECT_FALSE(mayTouch(p1, reach(R1, s1), p1 + diag * full * (1 + 1e-6), reach(R2, s2)));
	// the motion that attains it: after it the spheres just touch
	const Vec3 a = p1 + Vec3(s1, s1, s1), b = p1 + diag * full - Vec3(s2, s2, s2);
	EXPECT_NEAR((b - a).norm(), R1 + R2, 1e-15);
	// without sweep the criterion is contact itself
	EXPECT_TRUE(mayTouch(p1, R1, p1 + Vec3(R1 + R2, 0, 0), R2));
	EXPECT_FALSE(mayTouch(p1, R1, p1 + Vec3((R1 + R2) * (1 + 1e-6), 0, 0), R2));
}

TEST(VerletReach, BoxesOverlapCountsTouching)
{
	const Vec3 lo(0, 0, 0), hi(1, 1, 1);
	EXPECT_TRUE(boxesOverlap(lo, hi, Vec3(1, 0.5, 0.5), Vec3(2, 2, 2)));
	EXPECT_FALSE(boxesOverlap(lo, hi, Vec3(1.0000001, 0.5, 0.5), Vec3(2, 2, 2)));
	EXPECT_FALSE(boxesOverlap(lo, hi, Vec3(0.5, 0.5, -2), Vec3(2, 2, -0.1)));
}

TEST(VerletReach, SweepDeferredDropsPromotesAndKeepsInOrder)
{
	// pairs (i, i+1): boxes overlap unless i % 3 == 0; may touch when i % 4 == 1
	std::vector<Pair> deferred;
	for (int i = 0; i < 24; ++i)
		deferred.emplace_back(i, i + 1);
	std::vector<Pair> promoted;
	const std::size_t n = sweepDeferred(
	        deferred, [](int i, int) { return i % 3 != 0; }, [](int i, int) { return i % 4 == 1; },
	        [&](int i, int j) { promoted.emplace_back(i, j); });
	std::vector<Pair> keptExpected, promotedExpected;
	for (int i = 0; i < 24; ++i) {
		if (i % 3 == 0) continue;
		(i % 4 == 1 ? promotedExpected : keptExpected).emplace_back(i, i + 1);
	}
	EXPECT_EQ(n, promotedExpected.size());
	EXPECT_EQ(promoted, promotedExpected);
	EXPECT_EQ(deferred, keptExpected);
}
