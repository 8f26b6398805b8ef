// Unit tests of the constant-normal-stress servo against its closed-form behaviour.
#include "ServoKernel.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace geogrid::servo;

TEST(Servo, GainAndSign)
{
	const double A = 0.09, k = 3.25e9, dt = 1e-7;
	EXPECT_NEAR(gain(0.5, A, k, dt), 0.5 * A / (k * dt), 1e-15);
	// Below target: move towards the sample; above: back off.
	EXPECT_GT(plateSpeed(1e3, 2e3, 0.5, A, k, dt, 1.0), 0);
	EXPECT_LT(plateSpeed(3e3, 2e3, 0.5, A, k, dt, 1.0), 0);
	EXPECT_EQ(plateSpeed(2e3, 2e3, 0.5, A, k, dt, 1.0), 0);
}

TEST(Servo, CappedAndApproachesWithoutContact)
{
	EXPECT_EQ(plateSpeed(0, 2e4, 0.5, 0.09, 0.0, 1e-7, 0.1), 0.1);
	EXPECT_EQ(plateSpeed(0, 2e4, 0.5, 0.09, 1.0, 1e-7, 0.1), 0.1);
	EXPECT_EQ(plateSpeed(1e9, 2e4, 0.5, 0.09, 1.0, 1e-7, 0.1), -0.1);
}

TEST(Servo, QuasiStaticSpringConvergesGeometricallyWithoutOvershoot)
{
	// Plate on a linear spring of stiffness k over area A: sigma = k u / A. Each step the
	// error shrinks by the factor (1 - alpha) exactly, so it never changes sign for alpha < 1.
	const double A = 0.09, k = 1e8, dt = 1e-6, target = 2e4, alpha = 0.3;
	double       u = 0, err0 = target;
	for (int i = 1; i <= 40; ++i) {
		const double sigma = k * u / A;
		u += plateSpeed(sigma, target, alpha, A, k, dt, 1e9) * dt;
		const double err = target - k * u / A;
		EXPECT_NEAR(err, err0 * std::pow(1 - alpha, i), 1e-9 * target);
		EXPECT_GE(err, 0);
	}
}

TEST(Servo, BadSettingsNamed)
{
	Settings ok { 2e4, 0.09, 0.5, 0.1 };
	EXPECT_NO_THROW(checkSettings(ok, "S"));
	Settings s = ok;
	s.targetStress = -6.7e3;
	EXPECT_THROW(checkSettings(s, "S"), std::invalid_argument);
	try {
		checkSettings(s, "S");
	} catch (const std::invalid_argument& e) {
		EXPECT_NE(std::string(e.what()).find("S.targetStress = -6700"), std::string::npos) << e.what();
	}
	s      = ok;
	s.area = 0;
	EXPECT_THROW(checkSettings(s, "S"), std::invalid_argument);
	s       = ok;
	s.alpha = 1.5;
	EXPECT_THROW(checkSettings(s, "S"), std::invalid_argument);
	s             = ok;
	s.maxVelocity = 0;
	EXPECT_THROW(checkSettings(s, "S"), std::invalid_argument);
}

TEST(Servo, StiffnessEstimateRisesAtOnceAndDecaysAsRunningMean)
{
	EXPECT_EQ(smoothedStiffness(0, 5e8, 20), 5e8);     // first contact
	EXPECT_EQ(smoothedStiffness(1e8, 5e8, 20), 5e8);   // stiffer: at once
	EXPECT_DOUBLE_EQ(smoothedStiffness(5e8, 1e8, 20), 5e8 - 4e8 / 20);
	EXPECT_EQ(smoothedStiffness(5e8, 1e8, 1), 1e8);    // memory 1: instantaneous
	EXPECT_EQ(smoothedStiffness(5e8, 0.0, 1), 0.0);    // memory 1: contact lost, approach at the cap
	EXPECT_EQ(smoothedStiffness(5e8, 0.0, 20), 5e8);   // memory > 1: the last estimate is kept
	EXPECT_EQ(smoothedStiffness(0.0, 0.0, 1), 0.0);    // never touched
	double k = 5e8;                                     // decays geometrically towards the new value
	for (int i = 0; i < 20; ++i)
		k = smoothedStiffness(k, 1e8, 20);
	EXPECT_NEAR(k - 1e8, 4e8 * std::pow(1 - 1.0 / 20, 20), 1e-3);
}

TEST(Servo, IntegralPartRemovesTheLagUnderSteadyDrift)
{
	// Plate on a spring whose far end recedes at a constant rate (a dilating sample): the
	// proportional servo settles at the lag e = rate / G; with the integral part e -> 0.
	const double A = 0.09, k = 1e8, dt = 1e-6, target = 2e4, alpha = 0.5, rate = 1e-3;
	const double G = gain(alpha, A, k, dt);
	auto run = [&](double integralSteps) {
		double u = 0, base = 0, sum = 0, err = 0;
		for (int i = 0; i < 20000; ++i) {
			const double sigma = k * (u - base) / A;
			u += plateSpeedPI(sigma, target, alpha, A, k, dt, 1e9, integralSteps, true, sum) * dt;
			base += rate * dt;
			err = target - k * (u - base) / A;
		}
		return err;
	};
	EXPECT_NEAR(run(0), rate / G, 1e-6 * rate / G);
	EXPECT_LT(std::abs(run(50)), 1e-9 * target);
	// Without drift the integral servo reaches the target too, without overshoot for this gain.
	double u = 0, sum = 0, worst = 0;
	for (int i = 0; i < 5000; ++i) {
		u += plateSpeedPI(k * u / A, target, alpha, A, k, dt, 1e9, 50, true, sum) * dt;
		worst = std::max(worst, k * u / A - target);
	}
	EXPECT_NEAR(k * u / A, target, 1e-9 * target);
	EXPECT_LT(worst, 0.1 * target);
}

TEST(Servo, NoIntegralWindUpWithoutContact)
{
	double sum = 0;
	for (int i = 0; i < 100; ++i)
		plateSpeedPI(0, 2e4, 0.5, 0.09, 1e8, 1e-6, 1e9, 50, false, sum);
	EXPECT_EQ(sum, 0);
	plateSpeedPI(0, 2e4, 0.5, 0.09, 1e8, 1e-6, 1e9, 50, true, sum); // error 100 % of target: none
	EXPECT_EQ(sum, 0);
	plateSpeedPI(1.9e4, 2e4, 0.5, 0.09, 1e8, 1e-6, 1e9, 50, true, sum); // 5 %: accumulated
	EXPECT_EQ(sum, 1e3);
	plateSpeedPI(1.9e4, 2e4, 0.5, 0.09, 1e8, 1e-6, 1e-12, 50, true, sum); // capped: not
	EXPECT_EQ(sum, 1e3);
}

TEST(Servo, WiderIntegralWindowRemovesALagLargerThanTheDefaultWindow)
{
	// A drift so fast that the proportional lag (rate / G = 40 % of the target) lies outside
	// the default 10 % window: the integral part never starts, the lag stays; with a window
	// of 2 x the target it starts at once and removes the lag.
	const double A = 0.09, k = 1e8, dt = 1e-6, target = 2e4, alpha = 0.5;
	const double G = gain(alpha, A, k, dt), rate = 0.4 * target * G;
	auto run = [&](double window) {
		double u = 0, base = 0, sum = 0, err = 0;
		for (int i = 0; i < 20000; ++i) {
			const double sigma = std::max(0.0, k * (u - base) / A);
			u += plateSpeedPI(sigma, target, alpha, A, k, dt, 1e9, 50, true, sum, window) * dt;
			base += rate * dt;
			err = target - k * (u - base) / A;
		}
		return err;
	};
	EXPECT_NEAR(run(0.1), rate / G, 1e-6 * rate / G);
	EXPECT_LT(std::abs(run(2.0)), 1e-9 * target);
}

TEST(Servo, IntegralIsDischargedWhenThePlateLosesTheSample)
{
	// The sample dilates (its surface advances on the plate) at a rate whose proportional lag
	// is 3 x the target (inside a wide window), then stops at once (the jam eases). The
	// integral part has learnt the plate's retreat; it overshoots, the plate leaves the
	// sample, and without contact the integral is discharged, so the plate comes back under
	// the proportional part and settles on the target. (Kept, the learnt retreat would carry
	// the plate away for good: once the plate is free the error is bounded by the target and
	// cannot unwind it.)
	const double A = 0.09, k = 1e8, dt = 1e-6, target = 2e4, alpha = 0.5, N = 50;
	const double G = gain(alpha, A, k, dt), rate = 3 * target * G;
	double u = 0, surface = 0, sum = 0, sigma = 0, learnt = 0;
	bool   lost = false;
	for (int i = 0; i < 40000; ++i) {
		sigma = k * std::max(0.0, u - surface) / A;
		const bool touching = sigma > 0;
		lost = lost || (i > 20000 && !touching);
		u += plateSpeedPI(sigma, target, alpha, A, k, dt, 1e9, N, touching, sum, 10.0) * dt;
		if (i < 20000) surface -= rate * dt;
		if (i == 19999) {
			EXPECT_LT(std::abs(target - sigma), 1e-6 * target); // the lag was removed
			learnt = G * sum / N;
		}
	}
	EXPECT_NEAR(learnt, -rate, 1e-6 * rate);
	EXPECT_TRUE(lost);
	EXPECT_NEAR(sigma, target, 1e-6 * target);
}
