// Pure maths of the parallel bond (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41:1329;
// strength form of PFC 5's linear parallel bond model, "linearpbond") and of the linear
// frictional contact that acts beside it. Plain functions on Eigen types; no YADE.
//
// Conventions (those of YADE's ScGeom): the contact normal n points from body 1 to body 2.
// Forces and moments stored here are those the bond exerts on body 2; body 1 gets the opposite.
// The normal force is positive in compression; the overlap (penetration) is positive when the
// surfaces interpenetrate and its increase is a compressive normal displacement.
#pragma once

#include "Checks.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace geogrid {
namespace pbond {

	using Vec3 = Eigen::Matrix<double, 3, 1>;

	constexpr double pi = 3.14159265358979323846;

	// Cross-section of a bond of radius R = lambda * min(R1, R2) [m]: area A = pi R^2 [m^2],
	// second moment of area I = pi R^4 / 4 [m^4], polar moment J = 2 I [m^4].
	struct Section {
		double radius  = 0;
		double area    = 0;
		double inertia = 0;
		double polar   = 0;
	};

	// Section from the bond radius alone [m] (I = A R^2 / 4, J = 2 I).
	inline Section sectionFromRadius(double radius)
	{
		Section s;
		s.radius  = radius;
		s.area    = pi * radius * radius;
		s.inertia = 0.25 * s.area * radius * radius;
		s.polar   = 2 * s.inertia;
		return s;
	}

	inline Section section(double radiusMultiplier, double radius1, double radius2)
	{
		if (!(radiusMultiplier > 0)) rejectValue("parallel bond", "radiusMultiplier", radiusMultiplier, "a value > 0");
		if (!(radius1 > 0)) rejectValue("parallel bond", "radius1", radius1, "a particle radius > 0 [m]");
		if (!(radius2 > 0)) rejectValue("parallel bond", "radius2", radius2, "a particle radius > 0 [m]");
		return sectionFromRadius(radiusMultiplier * std::min(radius1, radius2));
	}

	// Bond stiffness per unit area [Pa/m] and strength parameters.
	struct Stiffness {
		double kn = 0; // normal stiffness per unit area [Pa/m]
		double ks = 0; // shear stiffness per unit area [Pa/m]
	};
	struct Strength {
		double tensile       = std::numeric_limits<double>::infinity(); // sigma_c [Pa]
		double cohesion      = std::numeric_limits<double>::infinity(); // c [Pa]
		double frictionAngle = 0;                                        // phi [rad], 0: constant shear strength c
		double momentFactor  = 1;                                        // beta in [0, 1]
	};

	// Loads carried by an intact bond (on body 2).
	struct Loads {
		double normalForce   = 0;             // [N], > 0 compression, along n
		Vec3   shearForce    = Vec3::Zero();  // [N], in the tangent plane
		double twistMoment   = 0;             // [N m], about n
		Vec3   bendingMoment = Vec3::Zero();  // [N m], in the tangent plane
	};

	// Relative motion of body 2 with respect to body 1 over one step.
	struct Increments {
		double normal  = 0;            // increase of overlap [m] (> 0: approach)
		Vec3   shear   = Vec3::Zero(); // tangential displacement at the contact [m]
		double twist   = 0;            // rotation about n [rad]
		Vec3   bending = Vec3::Zero(); // rotation about tangent axes [rad]
	};

	// Velocity of body 2's material point at the contact point c relative to body 1's (each
	// from its centre velocity v, spin w and branch vector c - x).
	inline Vec3 relativeVelocity(const Vec3& v1, const Vec3& w1, const Vec3& x1, const Vec3& v2, const Vec3& w2, const Vec3& x2, const Vec3& c)
	{
		return (v2 + w2.cross(c - x2)) - (v1 + w1.cross(c - x1));
	}

	// Tangential relative displacement of body 2 with respect to body 1 at the contact point c
	// over a step dt (PFC's definition: the relative velocity of the material points at c,
	// projected on the contact plane). Exact for any translation, and zero for any rigid
	// rotation of the pair, with or without a gap between the surfaces.
	inline Vec3 shearIncrement(const Vec3& relVel, const Vec3& n, double dt) { return (relVel - n.dot(relVel) * n) * dt; }
	inline Vec3 shearIncrement(
	        const Vec3& v1, const Vec3& w1, const Vec3& x1, const Vec3& v2, const Vec3& w2, const Vec3& x2, const Vec3& c, const Vec3& n, double dt)
	{
		return shearIncrement(relativeVelocity(v1, w1, x1, v2, w2, x2, c), n, dt);
	}

	// Split a relative rotation vector dtheta = (w2 - w1) dt into twist (about n) and bending.
	inline void splitRotation(const Vec3& relativeRotation, const Vec3& normal, double& twist, Vec3& bending)
	{
		twist   = normal.dot(relativeRotation);
		bending = relativeRotation - twist * normal;
	}

	// Rotation that carries tangent vectors with the contact frame from one step to the next:
	// the smallest rotation that takes oldNormal to newNormal, followed by a rotation of
	// twistAngle [rad] about newNormal. Both are exact rotations (Rodrigues' formula, without
	// normalising the axis: v' = c v + k x v + k (k.v) / (1 + c), k = n0 x n1, c = n0.n1), so
	// lengths are preserved to rounding for any step; the result is projected on the new
	// tangent plane to remove rounding drift. Built once per contact and step, applied to
	// every stored tangent vector.
	// sin and cos of an angle [rad]; below 0.01 rad (the per-step spin of any quasi-static
	// contact) by their Taylor series to the 7th / 6th power, whose truncation error
	// (< 2e-18) is below double rounding, which avoids two libm calls per contact and step.
	inline void sinCos(double t, double& s, double& c)
	{
		if (std::abs(t) < 0.01) {
			// (multiplications by the reciprocals: a division costs ~15 cycles of latency)
			const double t2 = t * t;
			s               = t * (1 - t2 * (1.0 / 6) * (1 - t2 * (1.0 / 20) * (1 - t2 * (1.0 / 42))));
			c               = 1 - t2 * 0.5 * (1 - t2 * (1.0 / 12) * (1 - t2 * (1.0 / 30)));
		} else {
			s = std::sin(t);
			c = std::cos(t);
		}
	}

	struct FrameRotation {
		Vec3   k = Vec3::Zero(), n = Vec3::Zero();
		double c = 1, inv1pc = 0.5, cosT = 1, sinT = 0;
		bool   swing = false, twist = false;

		FrameRotation(const Vec3& oldNormal, const Vec3& newNormal, double twistAngle)
		        : n(newNormal)
		{
			if (oldNormal != newNormal) {
				k      = oldNormal.cross(newNormal);
				c      = oldNormal.dot(newNormal);
				inv1pc = 1 / (1 + c);
				swing  = true;
			}
			if (twistAngle != 0) {
				sinCos(twistAngle, sinT, cosT);
				twist = true;
			}
		}
		bool identity() const { return !swing && !twist; }
		Vec3 operator()(const Vec3& v) const
		{
			Vec3 r = v;
			if (swing) r = c * r + k.cross(r) + k * (k.dot(r) * inv1pc);
			// r is tangent to n here (to rounding), so the (1 - cos) n (n.r) term of the
			// twist vanishes; the projection below removes what rounding leaves.
			if (twist) r = cosT * r + sinT * n.cross(r);
			return r - n.dot(r) * n;
		}
	};

	inline Vec3 carryWithFrame(const Vec3& v, const Vec3& oldNormal, const Vec3& newNormal, double twistAngle)
	{
		return FrameRotation(oldNormal, newNormal, twistAngle)(v);
	}

	// Incremental elastic update (PFC's force-displacement law of the parallel bond):
	//   Fn += kn A dUn,  Fs -= ks A dUs,  Mt -= ks J dThetaT,  Mb -= kn I dThetaB.
	inline void addIncrements(Loads& l, const Increments& d, const Section& s, const Stiffness& k)
	{
		l.normalForce += k.kn * s.area * d.normal;
		l.shearForce -= k.ks * s.area * d.shear;
		l.twistMoment -= k.ks * s.polar * d.twist;
		l.bendingMoment -= k.kn * s.inertia * d.bending;
	}

	// Peak stresses on the bond periphery (tension positive for sigma):
	//   sigma = -Fn/A + beta |Mb| R / I,   tau = |Fs|/A + beta |Mt| R / J.
	struct PeakStresses {
		double sigma       = 0; // [Pa]
		double tau         = 0; // [Pa]
		double compressive = 0; // normal stress Fn / A [Pa], compression positive
	};
	inline PeakStresses peakStresses(const Loads& l, const Section& s, double momentFactor)
	{
		// R / I = 4 / (A R), R / J = 2 / (A R) and 1 / A = R / (A R): one division.
		const double invAR = 1 / (s.area * s.radius), invA = invAR * s.radius;
		PeakStresses p;
		p.compressive = l.normalForce * invA;
		p.sigma       = -p.compressive + momentFactor * l.bendingMoment.norm() * 4 * invAR;
		p.tau         = l.shearForce.norm() * invA + momentFactor * std::abs(l.twistMoment) * 2 * invAR;
		return p;
	}

	// Shear strength c + sigma_c tan(phi) with sigma_c = Fn/A the compressive normal stress
	// (negative under tension, which lowers the strength); c alone when phi == 0.
	inline double shearStrength(const Strength& st, double compressiveStress)
	{
		if (st.frictionAngle == 0) return st.cohesion;
		return st.cohesion + compressiveStress * std::tan(st.frictionAngle);
	}

	enum class Failure { none = 0, tension = 1, shear = 2 };

	// Tension is checked first (as PFC does): sigma >= sigma_c breaks in tension, else
	// tau >= shear strength breaks in shear.
	inline Failure checkFailure(const PeakStresses& p, const Strength& st)
	{
		if (p.sigma >= st.tensile) return Failure::tension;
		if (p.tau >= shearStrength(st, p.compressive)) return Failure::shear;
		return Failure::none;
	}
	// The same decision from the loads, without forming the stresses: both criteria multiplied
	// by A R > 0 and, where both sides are non-negative, squared, so that no division and no
	// square root is taken (the law checks every bond every step; peakStresses is for output):
	//   tension: 4 beta |Mb| >= (sigma_c A + Fn) R,
	//   shear:   |Fs| R      >= (c A + Fn tan(phi)) R - 2 beta |Mt|.
	inline Failure checkFailure(const Loads& l, const Section& s, const Strength& st)
	{
		const double tensionSide = (st.tensile * s.area + l.normalForce) * s.radius;
		if (tensionSide <= 0) return Failure::tension; // the left side is never negative
		const double bending = 4 * st.momentFactor;
		if (bending * bending * l.bendingMoment.squaredNorm() >= tensionSide * tensionSide) return Failure::tension;
		double strengthForce = st.cohesion * s.area;
		if (st.frictionAngle != 0) strengthForce += l.normalForce * std::tan(st.frictionAngle);
		const double shearSide = strengthForce * s.radius - 2 * st.momentFactor * std::abs(l.twistMoment);
		if (shearSide <= 0) return Failure::shear;
		return l.shearForce.squaredNorm() * (s.radius * s.radius) >= shearSide * shearSide ? Failure::shear : Failure::none;
	}

	// Elastic strain energy stored in the bond [J].
	inline double elasticEnergy(const Loads& l, const Section& s, const Stiffness& k)
	{
		double e = 0;
		if (k.kn > 0) e += 0.5 * l.normalForce * l.normalForce / (k.kn * s.area) + 0.5 * l.bendingMoment.squaredNorm() / (k.kn * s.inertia);
		if (k.ks > 0) e += 0.5 * l.shearForce.squaredNorm() / (k.ks * s.area) + 0.5 * l.twistMoment * l.twistMoment / (k.ks * s.polar);
		return e;
	}

	// Parameters of one material of the linear + parallel-bond model, as a user sets them.
	struct MaterialParameters {
		double kn = 0, ks = 0;                  // linear stiffness per body [N/m]
		double normalDampingRatio = 0;          // critical-damping ratio of the normal dashpot [-]
		double shearDampingRatio  = 0;          // ... of the shear dashpot [-]
		double frictionAngle = 0;               // linear friction angle [rad]
		double pbKn = 0, pbKs = 0;              // bond stiffness per unit area [Pa/m]
		double radiusMultiplier = 1;            // lambda [-]
		double tensile = 0, cohesion = 0;       // [Pa]
		double pbFrictionAngle = 0;             // [rad]
		double momentFactor = 1;                // beta [-]
	};

	// Throws std::invalid_argument naming the first bad value and what was expected.
	inline void checkMaterial(const MaterialParameters& m, const std::string& who)
	{
		auto fail = [&](const std::string& name, double v, const std::string& expected) { rejectValue(who, name, v, expected); };
		auto nonNegative = [&](const std::string& name, double v) {
			if (!(v >= 0)) fail(name, v, "a value >= 0");
		};
		nonNegative("kn", m.kn);
		nonNegative("ks", m.ks);
		nonNegative("pbKn", m.pbKn);
		nonNegative("pbKs", m.pbKs);
		nonNegative("pbTensileStrength", m.tensile);
		nonNegative("pbCohesion", m.cohesion);
		if (!(m.radiusMultiplier > 0) || std::isinf(m.radiusMultiplier)) fail("pbRadiusMultiplier", m.radiusMultiplier, "a finite value > 0");
		if (!(m.momentFactor >= 0 && m.momentFactor <= 1)) fail("pbMomentFactor", m.momentFactor, "a value in [0, 1]");
		if (!(m.pbFrictionAngle >= 0 && m.pbFrictionAngle < pi / 2)) fail("pbFrictionAngle", m.pbFrictionAngle, "an angle in [0, pi/2) rad");
		if (!(m.frictionAngle >= 0 && m.frictionAngle < pi / 2)) fail("frictionAngle", m.frictionAngle, "an angle in [0, pi/2) rad");
		if (!(m.normalDampingRatio >= 0 && m.normalDampingRatio <= 1))
			fail("normalDampingRatio", m.normalDampingRatio, "a critical-damping ratio in [0, 1]");
		if (!(m.shearDampingRatio >= 0 && m.shearDampingRatio <= 1))
			fail("shearDampingRatio", m.shearDampingRatio, "a critical-damping ratio in [0, 1]");
	}

	// ---- the linear frictional contact that acts beside the bond (PFC 4 linear model) ----

	// Two springs in series [N/m]; 0 when either is 0.
	inline double seriesStiffness(double k1, double k2) { return (k1 > 0 && k2 > 0) ? k1 * k2 / (k1 + k2) : 0.0; }

	// Normal force of the linear part [N]: kn * overlap in compression, no tension.
	inline double linearNormalForce(double kn, double overlap) { return overlap > 0 ? kn * overlap : 0.0; }

	// Incremental shear force of the linear part, Fs -= ks dUs, capped by Coulomb |Fs| <= mu Fn.
	// Returns true when the contact slides (the cap was active).
	inline bool updateLinearShear(Vec3& shearForce, const Vec3& shearIncrement, double ks, double normalForce, double frictionCoefficient)
	{
		shearForce -= ks * shearIncrement;
		const double cap  = frictionCoefficient * std::max(normalForce, 0.0);
		const double mag2 = shearForce.squaredNorm(); // the square root only when sliding
		if (mag2 > cap * cap) {
			shearForce = (cap > 0) ? Vec3(shearForce * (cap / std::sqrt(mag2))) : Vec3::Zero();
			return true;
		}
		return false;
	}

	// ---- the dashpots of the linear part (PFC's linear model, dp_nratio and dp_sratio) ----
	// Viscous forces in parallel with the linear springs, F = c v with c = 2 zeta sqrt(m k):
	// zeta the critical-damping ratio, m the contact's effective mass, k the spring stiffness.

	// Effective mass of a contact [kg]: m1 m2 / (m1 + m2); a body of infinite mass (fixed,
	// or its translation prescribed) leaves the other's mass; 0 when both are infinite.
	inline double effectiveMass(double m1, double m2)
	{
		if (std::isinf(m1)) return std::isinf(m2) ? 0.0 : m2;
		if (std::isinf(m2)) return m1;
		return (m1 > 0 && m2 > 0) ? m1 * m2 / (m1 + m2) : 0.0;
	}

	inline double dashpotCoefficient(double ratio, double effectiveMass, double stiffness)
	{
		return 2 * ratio * std::sqrt(effectiveMass * stiffness);
	}

	// Coefficient of restitution of a normal impact on a linear spring-dashpot contact of
	// critical-damping ratio zeta: e = exp(-pi zeta / sqrt(1 - zeta^2)) (the rebound speed
	// over the impact speed; 0 for zeta >= 1, where the contact no longer oscillates).
	inline double restitution(double zeta)
	{
		if (!(zeta >= 0)) rejectValue("dashpot", "dampingRatio", zeta, "a critical-damping ratio >= 0");
		return zeta < 1 ? std::exp(-pi * zeta / std::sqrt(1 - zeta * zeta)) : 0.0;
	}

	// Its inverse: the ratio that gives restitution e in (0, 1]: zeta = -ln e / sqrt(pi^2 + ln^2 e).
	inline double dampingRatio(double e)
	{
		if (!(e > 0 && e <= 1)) rejectValue("dashpot", "restitution", e, "a coefficient of restitution in (0, 1]");
		const double l = std::log(e);
		return -l / std::sqrt(pi * pi + l * l);
	}

	// Critical time step of the central-difference (leapfrog) integration of a spring-dashpot
	// oscillator, relative to the undamped one: sqrt(1 + zeta^2) - zeta (Belytschko et al.,
	// Nonlinear Finite Elements for Continua and Structures, 2000, §6.2).
	inline double criticalStepFactor(double zeta) { return std::sqrt(1 + zeta * zeta) - zeta; }

	// Normal dashpot force [N], compression positive, for an approach speed vn [m/s] (> 0 when
	// the surfaces close). Acting beside the spring over the whole contact, it may pull at the
	// end of an impact, as the classical spring-dashpot whose restitution `restitution` gives.
	inline double dashpotNormalForce(double cn, double approachSpeed) { return cn * approachSpeed; }

} // namespace pbond
} // namespace geogrid
