// Unit tests of one rigid body's leapfrog step against hand solutions: free fall, a constant
// torque about a principal axis, the torque-free symmetric top (precession at the analytic
// rate, angular momentum and energy kept), Cundall's damping, blocked DOFs, a clump member's
// rigid motion and the collider's trigger.
#include "RigidMotion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace geogrid::rigid;

TEST(RigidMotion, FreeFallIsTheLeapfrogSumExactly)
{
	// v(n+1/2) = v0 + (n+1) g dt, x(n+1) = x(n) + v(n+1/2) dt: after N steps
	// x = x0 + N dt v0 + g dt^2 N (N + 1) / 2, to round-off
	const Vec3   g(0, 0, -9.81), x0(0.1, 0.2, 0.3), v0(0.5, 0, 1);
	const double dt = 1e-4, m = 0.02;
	Vec3         x = x0, v = v0;
	const int    N = 1000;
	for (int n = 0; n < N; n++) {
		v += dt * linearAcceleration(Vec3::Zero(), m, g, 0, true);
		x += v * dt;
	}
	const Vec3 exact = x0 + N * dt * v0 + g * dt * dt * N * (N + 1) / 2.0;
	EXPECT_LT((x - exact).norm(), 1e-12);
}

TEST(RigidMotion, BlockedAxesGetNoAcceleration)
{
	const Vec3 f(1, 2, 3), g(0, 0, -10);
	const Vec3 a = linearAcceleration(f, 2.0, g, dofX | dofRZ, true);
	EXPECT_EQ(a[0], 0.0);
	EXPECT_EQ(a[1], 1.0);
	EXPECT_EQ(a[2], 1.5 - 10);
	EXPECT_EQ(linearAcceleration(f, 2.0, g, dofY, false)[2], 1.5); // gravity left out
	EXPECT_EQ(gravityOnFree(g, dofZ)[2], 0.0);
	const Vec3 aa = angularAcceleration(Vec3(1, 1, 1), Vec3(1, 2, 4), dofRY);
	EXPECT_EQ(aa[0], 1.0);
	EXPECT_EQ(aa[1], 0.0);
	EXPECT_EQ(aa[2], 0.25);
}

TEST(RigidMotion, DampingOpposesSpeedingUpAndHelpsSlowingDown)
{
	Vec3 a(1, -1, 1);
	dampAcceleration(0.2, 1e-3, Vec3(1, -1, -1), a); // x, y speed up; z slows down
	EXPECT_DOUBLE_EQ(a[0], 0.8);
	EXPECT_DOUBLE_EQ(a[1], -0.8);
	EXPECT_DOUBLE_EQ(a[2], 1.2);
	Vec3 m(2, -2, 0);
	dampTorque(0.5, m, Vec3(1, 1, 1));
	EXPECT_DOUBLE_EQ(m[0], 1.0);
	EXPECT_DOUBLE_EQ(m[1], -3.0);
	EXPECT_EQ(m[2], 0.0);
}

TEST(RigidMotion, ConstantTorqueAboutAPrincipalAxis)
{
	// about a principal axis Euler's equations are linear: w = tau / J t, angle = the leapfrog
	// sum of w dt; the orientation stays a rotation about that axis
	const Vec3   J(2e-6, 3e-6, 5e-6), M(0, 0, 1e-6);
	const double dt = 1e-4;
	Quat         q   = Quat::Identity();
	Vec3         w   = Vec3::Zero(), L = Vec3::Zero();
	const int    N   = 2000;
	double       ang = 0;
	for (int n = 1; n <= N; n++) {
		rotateAspherical(q, w, L, J, M, dt, n % 100 == 0);
		ang += n * M[2] / J[2] * dt * dt; // w(n - 1/2) = n tau / J dt
	}
	EXPECT_NEAR(w[2], N * M[2] / J[2] * dt, 1e-12 * w[2]);
	EXPECT_LT(std::abs(w[0]) + std::abs(w[1]), 1e-15);
	const Eigen::AngleAxis<double> aa(q);
	EXPECT_NEAR(std::abs(aa.axis()[2]), 1.0, 1e-12);
	EXPECT_NEAR(std::fmod(aa.angle(), 2 * M_PI), std::fmod(ang, 2 * M_PI), 1e-9);
	EXPECT_NEAR(L[2], J[2] * w[2], 1e-15);
}

namespace {
struct TopRun {
	double phaseError, wPerpError, momentumError, energyError, normError;
};
// A torque-free symmetric top (J1 = J2 = A, J3 = C) run for 0.2 s at step dt. In the body
// frame w3 stays constant and (w1, w2) turns at Omega = (C - A) / A w3; in the world frame
// the angular momentum and the kinetic energy stay fixed.
TopRun symmetricTop(double dt)
{
	const double A = 2e-6, C = 5e-6;
	const Vec3   J(A, A, C);
	Quat         q = Quat(Eigen::AngleAxis<double>(0.3, Vec3(1, 2, 3).normalized()));
	const Vec3   wb0(4.0, 0.0, 30.0); // body frame [rad/s]
	Vec3         w  = q * wb0, L = Vec3::Zero();
	const Vec3   L0 = q * J.cwiseProduct(wb0); // its scale
	const double E0 = 0.5 * wb0.dot(J.cwiseProduct(wb0));
	const int    N  = (int)std::lround(0.2 / dt);
	Quat         qStart = q; // the frame at the start of the last step, in which the scheme
	Vec3         Lhalf = L;  // advances the body-frame w
	for (int n = 0; n < N; n++) {
		qStart = q;
		rotateAspherical(q, w, L, J, Vec3::Zero(), dt, false);
		if (n + 1 == N / 2) Lhalf = L;
	}
	const Vec3   wb    = qStart.conjugate() * w;
	const double Omega = (C - A) / A * wb0[2];
	const double t     = N * dt; // each step advances the body-frame w by dt
	TopRun       r;
	r.phaseError    = std::abs(std::remainder(std::atan2(wb[1], wb[0]) - Omega * t, 2 * M_PI));
	r.wPerpError    = std::abs(std::hypot(wb[0], wb[1]) - 4.0);
	r.momentumError = (L - Lhalf).norm() / L0.norm(); // its drift over the second half of the run
	r.energyError   = std::abs(0.5 * wb.dot(J.cwiseProduct(wb)) - E0) / E0;
	r.normError     = std::abs(q.norm() - 1.0);
	return r;
}
} // namespace

TEST(RigidMotion, TorqueFreeSymmetricTopPrecessesAtTheAnalyticRate)
{
	// Omega t = 9 rad over the run. The body-frame equations are integrated by Runge-Kutta
	// of third order: the precession phase and the energy are kept to round-off. The frame
	// is turned by the body rate at the end of each step's Runge-Kutta stage, a first-order
	// lead, so that the world angular momentum drifts in proportion to dt: halving the step
	// must halve the drift (ratio within 10 % of 2), and at |w| dt = 3e-4 it stays below 1e-4
	// of |L| over 0.1 s.
	const TopRun a = symmetricTop(1e-5), b = symmetricTop(0.5e-5);
	EXPECT_LT(a.phaseError, 1e-7);
	EXPECT_LT(a.energyError, 1e-7);
	EXPECT_LT(a.wPerpError, 1e-7 * 4.0);
	EXPECT_LT(a.momentumError, 1e-4);
	EXPECT_NEAR(a.momentumError / b.momentumError, 2.0, 0.2);
	EXPECT_LT(a.normError, 1e-12); // the scheme keeps the quaternion's norm without normalising
	std::printf("symmetric top at dt, dt/2: phase %.3g, %.3g rad; |L| %.3g, %.3g; E %.3g, %.3g\n", a.phaseError, b.phaseError,
	            a.momentumError, b.momentumError, a.energyError, b.energyError);
}

TEST(RigidMotion, SphericalRotationTurnsByOmegaDt)
{
	Quat       q = Quat::Identity();
	const Vec3 w(0, 0, 2.0);
	for (int n = 0; n < 100; n++)
		rotateSpherical(q, w, 1e-3);
	EXPECT_NEAR(Eigen::AngleAxis<double>(q).angle(), 0.2, 1e-12);
	Quat q2 = q;
	rotateSpherical(q2, Vec3::Zero(), 1e-3);
	EXPECT_EQ(q2.coeffs(), q.normalized().coeffs());
}

TEST(RigidMotion, MembersMoveAsOneRigidBody)
{
	// member velocity = v + w x r, its distance to the centre and its orientation relative to
	// the clump unchanged
	const Quat q(Eigen::AngleAxis<double>(0.7, Vec3(0, 1, 1).normalized()));
	const Vec3 c(1, 2, 3), v(0.1, 0, 0), w(0, 0, 5), rel(0.01, -0.02, 0.005);
	const Quat relOri(Eigen::AngleAxis<double>(0.2, Vec3::UnitX()));
	const auto m = followClump(c, q, v, w, rel, relOri);
	EXPECT_NEAR((m.pos - c).norm(), rel.norm(), 1e-15);
	EXPECT_LT((m.vel - (v + w.cross(m.pos - c))).norm(), 1e-15);
	EXPECT_LT((q.conjugate() * m.ori).angularDistance(relOri), 1e-12);
}

TEST(RigidMotion, ColliderTriggerOnTheSweepLength)
{
	const Vec3 p0(0, 0, 0);
	EXPECT_EQ(colliderTrigger(p0, p0, 1e-3), 0.5);                    // not moved: still 0.5, "updated"
	EXPECT_EQ(colliderTrigger(Vec3(0, -0.9e-3, 0), p0, 1e-3), 0.5);   // within the sweep
	EXPECT_EQ(colliderTrigger(Vec3(0, 0, -1e-3), p0, 1e-3), 2.0);     // at it: the collider runs
	EXPECT_EQ(colliderTrigger(Vec3(0.7e-3, 0.7e-3, 0), p0, 1e-3), 0.5); // the largest component counts
}
