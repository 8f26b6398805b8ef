// Numerical servo-control of a loading plate at constant normal stress (the form used by
// PFC's wall servo, Itasca PFC3D manual, "servo-control of walls"): the plate velocity is
//   v = G (sigma_target - sigma_measured),   G = alpha A / (sum_kn dt),
// so that the stress changes by at most alpha (sigma_target - sigma_measured) per step
// (sum_kn v dt / A): 0 < alpha < 1 approaches the target without overshoot in the
// quasi-static limit. Pure maths, no YADE.
#pragma once

#include "Checks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace geogrid {
namespace servo {

	// Servo gain G [m/(s Pa)] for gain factor alpha [-], plate area [m^2], the sum of the
	// normal stiffnesses of the plate's contacts [N/m] and the time step [s].
	inline double gain(double alpha, double area, double sumKn, double dt) { return alpha * area / (sumKn * dt); }

	// Plate speed along its pushing direction [m/s] (positive: towards the sample), capped to
	// [-maxVelocity, maxVelocity]. Without any contact stiffness the plate approaches at the cap.
	inline double plateSpeed(double measuredStress, double targetStress, double alpha, double area, double sumKn, double dt, double maxVelocity)
	{
		if (!(sumKn > 0)) return maxVelocity;
		const double v = gain(alpha, area, sumKn, dt) * (targetStress - measuredStress);
		return std::max(-maxVelocity, std::min(maxVelocity, v));
	}

	// Proportional-integral variant: v = G (e + S / N), e = sigma_target - sigma_measured,
	// S the sum of e over past steps, N = integralSteps (0: no integral part, the plain PFC
	// form above). Under a steady deformation rate of the sample the proportional servo lags
	// by e = v / G, which with stiff contacts and a soft sample is a sizeable fraction of the
	// target; the integral part removes that lag. S is only accumulated while the plate
	// touches the sample (`touching`), the error is within `window` x the target (default
	// 10 %) and the speed is not capped: large transients (approach, first contact, a change
	// of target) are the proportional servo's alone (which also keeps the integral speed
	// G S / N within maxVelocity). S is discharged (set to 0) as soon as the plate has no
	// contact: the lag it held belonged to a sample the plate has left, and
	// kept, it would carry the plate away from the sample for good (the error, bounded by the
	// target once the plate is free, cannot unwind it). A sample that dilates so fast that the
	// proportional lag itself exceeds the window (shearing against stiff plate contacts)
	// needs a wider window. Returns the speed; updates S.
	inline double plateSpeedPI(
	        double  measuredStress,
	        double  targetStress,
	        double  alpha,
	        double  area,
	        double  sumKn,
	        double  dt,
	        double  maxVelocity,
	        double  integralSteps,
	        bool    touching,
	        double& errorSum,
	        double  window = 0.1)
	{
		if (!(sumKn > 0) || !(integralSteps > 0)) return plateSpeed(measuredStress, targetStress, alpha, area, sumKn, dt, maxVelocity);
		if (!touching) errorSum = 0;
		const double e = targetStress - measuredStress;
		const double G = gain(alpha, area, sumKn, dt);
		const double trial = G * (e + (errorSum + e) / integralSteps);
		if (touching && std::abs(e) < window * std::abs(targetStress) && std::abs(trial) < maxVelocity) {
			errorSum += e;
			return trial;
		}
		return std::max(-maxVelocity, std::min(maxVelocity, G * (e + errorSum / integralSteps)));
	}

	// Running estimate of the plate's contact stiffness [N/m]: any increase is taken at once
	// (the gain must never be too large for the current stiffness: stability), a decrease
	// is followed as a running mean over `memory` updates (>= 1; 1 follows it at once).
	// With memory > 1, while the plate has no contact at all, the last estimate is kept: a
	// plate that has lost its sample comes back at the speed at which the old contacts, were
	// they all to close at once, would raise the stress by alpha of the error in one step
	// (no impact). With memory 1 (PFC's form) the estimate is the current sum, and a plate
	// without contact approaches at the cap, which compacts a loose cloud fastest.
	inline double smoothedStiffness(double previous, double current, double memory)
	{
		if (current >= previous || previous <= 0 || memory <= 1) return current;
		if (current <= 0) return previous;
		return previous + (current - previous) / memory;
	}

	struct Settings {
		double targetStress = 0; // [Pa], compression positive
		double area         = 0; // [m^2]
		double alpha        = 0; // [-]
		double maxVelocity  = 0; // [m/s]
	};

	// Throws std::invalid_argument naming the first bad value and what was expected.
	inline void checkSettings(const Settings& s, const std::string& who)
	{
		auto fail = [&](const std::string& name, double v, const std::string& expected) { rejectValue(who, name, v, expected); };
		if (!(s.targetStress > 0) || std::isinf(s.targetStress)) fail("targetStress", s.targetStress, "a finite stress > 0 [Pa] (compression positive)");
		if (!(s.area > 0) || std::isinf(s.area)) fail("area", s.area, "a finite area > 0 [m^2]");
		if (!(s.alpha > 0 && s.alpha <= 1)) fail("gain", s.alpha, "a gain factor in (0, 1]");
		if (!(s.maxVelocity > 0) || std::isinf(s.maxVelocity)) fail("maxVelocity", s.maxVelocity, "a finite speed > 0 [m/s]");
	}

} // namespace servo
} // namespace geogrid
