// One leapfrog step of a rigid body's motion: Newton's equation for its centre, Euler's
// equations for its rotation, Cundall's local damping, and the motion of a clump's members
// with their clump. Plain functions on Eigen types; no YADE.
//
// These are the steps of YADE's NewtonIntegrator for a body that is not in a periodic cell,
// written so that each performs the same floating-point operations in the same order, so
// that an integrator built on them moves the bodies exactly as NewtonIntegrator does:
//   velocity   v(n+1/2) = v(n-1/2) + dt a(n),  a = F / m + g (blocked axes: 0), damped;
//   position   x(n+1)   = x(n) + dt v(n+1/2);
//   rotation of a body with equal principal inertia (or a blocked rotation): the angular
//              velocity as the velocity, then the orientation turned by |w| dt about w;
//   rotation of an aspherical body: the scheme YADE calls delValle2023, Euler's equations
//              in the body frame, J dw/dt = tau + (J w) x w, advanced over dt by three-stage
//              Runge-Kutta (weights 1, 1, 4 over 6) with the frame held, then the
//              orientation turned by |w| dt about w (in the body frame).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace geogrid {
namespace rigid {

	using Vec3 = Eigen::Matrix<double, 3, 1>;
	using Mat3 = Eigen::Matrix<double, 3, 3>;
	using Quat = Eigen::Quaternion<double>;

	// Degrees of freedom a body may have blocked (YADE's State::blockedDOFs bits).
	enum : unsigned { dofX = 1, dofY = 2, dofZ = 4, dofRX = 8, dofRY = 16, dofRZ = 32 };
	constexpr unsigned dofRotations = dofRX | dofRY | dofRZ;
	constexpr unsigned dofAll       = dofX | dofY | dofZ | dofRotations;
	inline unsigned    axisDof(int axis, bool rotation) { return 1u << (axis + (rotation ? 3 : 0)); }

	inline int sign(double x) { return (0.0 < x) - (x < 0.0); }

	// Cundall's local (non-viscous) damping of an acceleration a, each component reduced by the
	// factor (1 - damping) while it speeds the body up and raised by (1 + damping) while it
	// slows it down, judged at the mid-step velocity v + a dt / 2.
	inline void dampAcceleration(double damping, double dt, const Vec3& v, Vec3& a)
	{
		for (int i = 0; i < 3; i++)
			a[i] *= 1 - damping * sign(a[i] * (v[i] + 0.5 * dt * a[i]));
	}

	// The same damping applied to a torque m against the angular velocity w (the aspherical
	// integrator takes a torque, not an angular acceleration).
	inline void dampTorque(double damping, Vec3& m, const Vec3& w)
	{
		for (int i = 0; i < 3; i++)
			m[i] *= 1 - damping * sign(m[i] * w[i]);
	}

	// F / m + g with the blocked translations at 0 [m/s²]; withGravity false leaves g out.
	inline Vec3 linearAcceleration(const Vec3& force, double mass, const Vec3& gravity, unsigned blocked, bool withGravity)
	{
		if (blocked == 0) return withGravity ? Vec3(force / mass + gravity) : Vec3(force / mass);
		Vec3 a(Vec3::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & axisDof(i, false))) a[i] += withGravity ? force[i] / mass + gravity[i] : force[i] / mass;
		return a;
	}

	// g with the blocked translations at 0, for the gravity added after the damping.
	inline Vec3 gravityOnFree(const Vec3& gravity, unsigned blocked)
	{
		if (blocked == 0) return gravity;
		Vec3 g(Vec3::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & axisDof(i, false))) g[i] = gravity[i];
		return g;
	}

	// T / J component by component, the blocked rotations at 0 [rad/s²].
	inline Vec3 angularAcceleration(const Vec3& torque, const Vec3& inertia, unsigned blocked)
	{
		if (blocked == 0) return torque.cwiseQuotient(inertia);
		Vec3 a(Vec3::Zero());
		for (int i = 0; i < 3; i++)
			if (!(blocked & axisDof(i, true))) a[i] += torque[i] / inertia[i];
		return a;
	}

	// Euler's equations: dw/dt in the body frame for the angular velocity w and torque tau
	// (body frame) of a body of principal inertia J.
	inline Vec3 eulerAcceleration(const Vec3& w, const Vec3& tau, const Vec3& J)
	{
		return Vec3(
		        (tau[0] + w[1] * w[2] * (J[1] - J[2])) / J[0], (tau[1] + w[2] * w[0] * (J[2] - J[0])) / J[1], (tau[2] + w[0] * w[1] * (J[0] - J[1])) / J[2]);
	}

	// A rotation of |w| dt about w (world frame) applied to ori; ori is normalised.
	inline void rotateSpherical(Quat& ori, const Vec3& angVel, double dt)
	{
		const double a2 = angVel.squaredNorm();
		if (a2 != 0) {
			const double a = std::sqrt(a2);
			Quat         q(Eigen::AngleAxis<double>(a * dt, angVel / a));
			ori = q * ori;
		}
		ori.normalize();
	}

	// One step of an aspherical body's rotation (principal inertia J, body frame = ori) under
	// the world torque M: angVel and angMom (world frame) become those at mid-step, ori that at
	// the end of the step; ori is normalised when `normalize` (YADE does it every
	// NewtonIntegrator.normalizeEvery steps, the scheme keeping the norm otherwise).
	inline void rotateAspherical(Quat& ori, Vec3& angVel, Vec3& angMom, const Vec3& J, const Vec3& M, double dt, bool normalize)
	{
		const Mat3 A = ori.conjugate().toRotationMatrix(); // world to body
		Vec3       w = A * angVel;
		const Vec3 tau = A * M;
		const Vec3 K1  = dt * eulerAcceleration(w, tau, J);
		const Vec3 K2  = dt * eulerAcceleration(w + K1, tau, J);
		const Vec3 K3  = dt * eulerAcceleration(w + 0.25 * (K1 + K2), tau, J);
		w += (K1 + K2 + 4.0 * K3) / 6.0;
		double wNorm = w.squaredNorm();
		if (wNorm != 0) {
			wNorm            = std::sqrt(wNorm);
			const double th  = dt * wNorm * 0.5;
			ori              = ori * Quat(std::cos(th), std::sin(th) * w[0] / wNorm, std::sin(th) * w[1] / wNorm, std::sin(th) * w[2] / wNorm);
		}
		if (normalize) ori.normalize();
		angMom = A.transpose() * w.cwiseProduct(J);
		angVel = A.transpose() * w;
	}

	// A clump member's place and motion from its clump's (centre c, orientation q, velocity v,
	// angular velocity w) and its own place in the clump's frame (relPos, relOri).
	struct MemberMotion {
		Vec3 pos;
		Quat ori;
		Vec3 vel;
	};
	inline MemberMotion followClump(const Vec3& c, const Quat& q, const Vec3& v, const Vec3& w, const Vec3& relPos, const Quat& relOri)
	{
		MemberMotion m;
		m.pos = c + q * relPos;
		m.ori = q * relOri;
		m.vel = v + w.cross(m.pos - c);
		return m;
	}

	// The collider's trigger for one bounded body (YADE's convention, read through
	// NewtonIntegrator.maxVelocitySq): 2 once the body has moved from where its box was last
	// built (refPos) by its sweep length or more along some axis, 0.5 otherwise (below 1: no
	// collider run needed, but not 0, which would read as "not updated").
	inline double colliderTrigger(const Vec3& pos, const Vec3& refPos, double sweepLength)
	{
		const Vec3   d = pos - refPos;
		const double m = std::max(std::abs(d[0]), std::max(std::abs(d[1]), std::abs(d[2])));
		return (!m || m < sweepLength) ? 0.5 : 2.0;
	}

} // namespace rigid
} // namespace geogrid
