// Unit tests of the parallel-bond kernel against closed-form values.
#include "ParallelBondKernel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace geogrid::pbond;

namespace {
// Geogrid-like numbers (Table 2 of the methods brief): kn = ks = 6.27e7 kPa/m = 6.27e10 Pa/m,
// r_p = 0.5, sphere radii 0.75 mm and 1.5 mm.
const double kBar  = 6.27e10;
const double r1    = 0.75e-3;
const double r2    = 1.5e-3;
const double relEq = 1e-12; // pure arithmetic: agreement to rounding

Section sec() { return section(0.5, r1, r2); }
} // namespace

TEST(Section, RadiusAreaAndMoments)
{
	const Section s = sec();
	const double  R = 0.5 * r1;
	EXPECT_NEAR(s.radius, R, relEq * R);
	EXPECT_NEAR(s.area, pi * R * R, relEq * s.area);
	EXPECT_NEAR(s.inertia, pi * std::pow(R, 4) / 4, relEq * s.inertia);
	EXPECT_NEAR(s.polar, pi * std::pow(R, 4) / 2, relEq * s.polar);
}

TEST(Section, RejectsNonPositiveMultiplier)
{
	EXPECT_THROW(section(0.0, r1, r2), std::invalid_argument);
	EXPECT_THROW(section(-0.5, r1, r2), std::invalid_argument);
	try {
		section(-0.5, r1, r2);
	} catch (const std::invalid_argument& e) {
		EXPECT_NE(std::string(e.what()).find("-0.5"), std::string::npos) << e.what();
	}
}

TEST(Increments, FourStiffnessesMatchClosedForm)
{
	const Section   s = sec();
	const Stiffness k { kBar, 0.5 * kBar };
	Loads           l;
	Increments      d;
	d.normal  = 1e-6;
	d.shear   = Vec3(2e-6, 0, 0);
	d.twist   = 1e-3;
	d.bending = Vec3(0, 3e-3, 0);
	addIncrements(l, d, s, k);
	EXPECT_NEAR(l.normalForce, kBar * s.area * 1e-6, relEq * std::abs(l.normalForce));
	EXPECT_NEAR(l.shearForce.x(), -0.5 * kBar * s.area * 2e-6, relEq * l.shearForce.norm());
	EXPECT_NEAR(l.twistMoment, -0.5 * kBar * s.polar * 1e-3, relEq * std::abs(l.twistMoment));
	EXPECT_NEAR(l.bendingMoment.y(), -kBar * s.inertia * 3e-3, relEq * l.bendingMoment.norm());
	// A second identical increment doubles every load (linearity of the incremental update).
	Loads l2 = l;
	addIncrements(l2, d, s, k);
	EXPECT_NEAR(l2.normalForce, 2 * l.normalForce, relEq * std::abs(l2.normalForce));
	EXPECT_NEAR((l2.bendingMoment - 2 * l.bendingMoment).norm(), 0, relEq * l2.bendingMoment.norm());
}

TEST(Increments, SplitRotationIntoTwistAndBending)
{
	const Vec3 n = Vec3(1, 1, 0).normalized();
	double     tw;
	Vec3       b;
	splitRotation(Vec3(1, 0, 2), n, tw, b);
	EXPECT_NEAR(tw, 1 / std::sqrt(2.0), 1e-15);
	EXPECT_NEAR(b.dot(n), 0, 1e-15);
	EXPECT_NEAR((b + tw * n - Vec3(1, 0, 2)).norm(), 0, 1e-15);
}

TEST(Frame, CarryPreservesLengthAndFollowsRigidRotation)
{
	// A preloaded bond turned through 90 degrees about the y axis in 1000 steps: the carried
	// shear force and bending moment must equal the rotated originals (objectivity).
	const Vec3   n0(1, 0, 0);
	const Vec3   fs0(0, 3.0, 4.0), mb0(0, -1.0, 2.0);
	const int    steps = 1000;
	const double step  = (pi / 2) / steps;
	Vec3         n = n0, fs = fs0, mb = mb0;
	for (int i = 0; i < steps; ++i) {
		// normalised each step, as YADE's geometry functors do: (x2 - x1) / |x2 - x1|
		const Vec3 nNew = (Eigen::AngleAxisd(step, Vec3::UnitY()) * n).normalized();
		fs              = carryWithFrame(fs, n, nNew, 0.0);
		mb              = carryWithFrame(mb, n, nNew, 0.0);
		n               = nNew;
	}
	const Eigen::Matrix3d R = Eigen::AngleAxisd(pi / 2, Vec3::UnitY()).toRotationMatrix();
	// Each step is an exact rotation: error is rounding accumulated over 1000 steps.
	EXPECT_NEAR((n - R * n0).norm(), 0, 1e-12);
	EXPECT_NEAR((fs - R * fs0).norm(), 0, 1e-12 * fs0.norm());
	EXPECT_NEAR((mb - R * mb0).norm(), 0, 1e-12 * mb0.norm());
	EXPECT_NEAR(fs.norm(), fs0.norm(), 1e-13 * fs0.norm());
}

TEST(Frame, TwistRotatesAboutTheNormal)
{
	const Vec3 n(0, 0, 1);
	const Vec3 v = carryWithFrame(Vec3(1, 0, 0), n, n, pi / 2);
	EXPECT_NEAR((v - Vec3(0, 1, 0)).norm(), 0, 1e-15);
}

TEST(Strength, PeakStressesFormula)
{
	const Section s = sec();
	Loads         l;
	l.normalForce   = -2.0; // 2 N of tension
	l.bendingMoment = Vec3(0, 1e-4, 0);
	l.shearForce    = Vec3(0.5, 0, 0);
	l.twistMoment   = 2e-4;
	const PeakStresses p = peakStresses(l, s, 0.7);
	EXPECT_NEAR(p.sigma, 2.0 / s.area + 0.7 * 1e-4 * s.radius / s.inertia, relEq * p.sigma);
	EXPECT_NEAR(p.tau, 0.5 / s.area + 0.7 * 2e-4 * s.radius / s.polar, relEq * p.tau);
}

TEST(Strength, TensionFailsExactlyAtTensileStrength)
{
	const Section s = sec();
	Strength      st;
	st.tensile  = 297e6;
	st.cohesion = 1e20;
	Loads l;
	l.normalForce = -std::nextafter(297e6, 0.0) * s.area * (1 - 1e-9);
	EXPECT_EQ(checkFailure(l, s, st), Failure::none);
	l.normalForce = -297e6 * s.area;
	EXPECT_EQ(checkFailure(l, s, st), Failure::tension);
}

TEST(Strength, ShearStrengthWithoutAndWithFriction)
{
	const Section s = sec();
	Strength      st;
	st.tensile  = 1e20;
	st.cohesion = 100e6;
	Loads l;
	// phi = 0: constant strength c, whatever the normal force.
	l.normalForce   = 50.0; // compression
	l.shearForce.x() = 100e6 * s.area * (1 - 1e-9);
	EXPECT_EQ(checkFailure(l, s, st), Failure::none);
	l.shearForce.x() = 100e6 * s.area;
	EXPECT_EQ(checkFailure(l, s, st), Failure::shear);
	// phi = 30 deg: strength c + (Fn/A) tan(phi) under compression.
	st.frictionAngle     = pi / 6;
	const double sigmaC  = l.normalForce / s.area;
	const double tauStar = 100e6 + sigmaC * std::tan(pi / 6);
	EXPECT_NEAR(shearStrength(st, sigmaC), tauStar, relEq * tauStar);
	l.shearForce.x() = tauStar * s.area * (1 - 1e-9);
	EXPECT_EQ(checkFailure(l, s, st), Failure::none);
	l.shearForce.x() = tauStar * s.area * (1 + 1e-9);
	EXPECT_EQ(checkFailure(l, s, st), Failure::shear);
	// Tension lowers it.
	EXPECT_LT(shearStrength(st, -10e6), 100e6);
}

TEST(Strength, BendingFailureScalesWithMomentFactor)
{
	const Section s = sec();
	Strength      st;
	st.tensile      = 297e6;
	st.cohesion     = 1e20;
	st.momentFactor = 0.25;
	// Pure bending: sigma = beta M R / I reaches sigma_c at M* = sigma_c I / (beta R).
	const double Mstar = 297e6 * s.inertia / (0.25 * s.radius);
	Loads        l;
	l.bendingMoment = Vec3(0, Mstar * (1 - 1e-9), 0);
	EXPECT_EQ(checkFailure(l, s, st), Failure::none);
	l.bendingMoment = Vec3(0, Mstar * (1 + 1e-9), 0);
	EXPECT_EQ(checkFailure(l, s, st), Failure::tension);
	// beta = 0: moments never break the bond.
	st.momentFactor = 0;
	l.bendingMoment *= 1e6;
	EXPECT_EQ(checkFailure(l, s, st), Failure::none);
}

TEST(Strength, CheckFromLoadsDecidesAsThePeakStresses)
{
	// The law's division- and root-free check must take the decision that the peak stresses
	// of the documented formulas take, for loads of every sign and mix; cases within 1e-9
	// (relative) of a threshold, where rounding of the two forms may differ, are skipped.
	const Section s = sec();
	std::mt19937_64 rng(7);
	std::uniform_real_distribution<double> u(-1, 1);
	int compared = 0, broken[3] = { 0, 0, 0 };
	for (int k = 0; k < 20000; ++k) {
		Strength st;
		st.tensile       = 297e6 * (1 + u(rng));
		st.cohesion      = 297e6 * (1 + u(rng));
		st.frictionAngle = (k % 2) ? 0.6 * (1 + u(rng)) : 0.0;
		st.momentFactor  = 0.5 * (1 + u(rng));
		Loads l;
		const double F = 297e6 * s.area, M = F * s.radius;
		l.normalForce   = F * u(rng);
		l.shearForce    = F * Vec3(u(rng), u(rng), u(rng));
		l.twistMoment   = M * u(rng);
		l.bendingMoment = M * Vec3(u(rng), u(rng), u(rng));
		const PeakStresses p = peakStresses(l, s, st.momentFactor);
		const double tStrength = shearStrength(st, p.compressive);
		if (std::abs(p.sigma - st.tensile) < 1e-9 * st.tensile || std::abs(p.tau - tStrength) < 1e-9 * st.cohesion) continue;
		const Failure expected = checkFailure(p, st);
		EXPECT_EQ(checkFailure(l, s, st), expected) << "case " << k;
		++compared;
		++broken[int(expected)];
	}
	EXPECT_GT(compared, 19000);
	// all three outcomes occur, so each branch of the check was compared
	EXPECT_GT(broken[0], 1000);
	EXPECT_GT(broken[1], 1000);
	EXPECT_GT(broken[2], 1000);
}

TEST(Energy, QuadraticFormOfTheLoads)
{
	const Section   s = sec();
	const Stiffness k { kBar, kBar };
	Loads           l;
	Increments      d;
	d.normal = 1e-6;
	d.shear  = Vec3(0, 1e-6, 0);
	addIncrements(l, d, s, k);
	// E = 1/2 kA du^2 for each translational mode.
	const double expected = 0.5 * kBar * s.area * 2e-12;
	EXPECT_NEAR(elasticEnergy(l, s, k), expected, relEq * expected);
}

TEST(Energy, LeapfrogOscillatorConservesEnergy)
{
	// Two equal masses joined axially by the bond, integrated with the same central-difference
	// scheme as YADE's NewtonIntegrator. The discrete energy oscillates with relative amplitude
	// O((omega dt)^2) but does not drift; at omega dt = 0.05 the bound 2e-3 holds with margin.
	const Section   s = sec();
	const Stiffness k { kBar, kBar };
	const double    m = 1e-5, kk = kBar * s.area, mu = m / 2, omega = std::sqrt(kk / mu);
	const double    dt = 0.05 / omega;
	double          x = 0, v = 1e-3, fn = 0; // x: increase of overlap, v: approach velocity
	Loads           l;
	const double    e0 = 0.5 * mu * v * v;
	double          worst = 0;
	const int       steps = static_cast<int>(200 * 2 * pi / omega / dt); // 200 periods
	for (int i = 0; i < steps; ++i) {
		Increments d;
		d.normal = v * dt;
		x += d.normal;
		addIncrements(l, d, s, k);
		fn = l.normalForce;
		const double vHalfOld = v;
		v -= fn / mu * dt;
		const double vMid = 0.5 * (vHalfOld + v);
		const double e    = 0.5 * mu * vMid * vMid + elasticEnergy(l, s, k);
		worst             = std::max(worst, std::abs(e - e0) / e0);
	}
	EXPECT_LT(worst, 2e-3);
	EXPECT_NEAR(fn, kk * x, 1e-9 * kk * std::abs(x) + 1e-15);
}

TEST(Linear, SeriesNoTensionAndCoulombCap)
{
	EXPECT_DOUBLE_EQ(seriesStiffness(4.82e8, 4.82e8), 2.41e8);
	EXPECT_DOUBLE_EQ(seriesStiffness(0, 1e8), 0);
	EXPECT_DOUBLE_EQ(linearNormalForce(1e8, -1e-6), 0);
	EXPECT_DOUBLE_EQ(linearNormalForce(1e8, 1e-6), 100);
	Vec3 fs = Vec3::Zero();
	EXPECT_FALSE(updateLinearShear(fs, Vec3(1e-7, 0, 0), 1e8, 100, 0.5));
	EXPECT_NEAR(fs.x(), -10, 1e-12);
	EXPECT_TRUE(updateLinearShear(fs, Vec3(1e-6, 0, 0), 1e8, 100, 0.5));
	EXPECT_NEAR(fs.norm(), 50, 1e-12);
	EXPECT_LT(fs.x(), 0);
}

TEST(Parameters, RejectedWithTheirNameAndValue)
{
	MaterialParameters good;
	good.kn = good.ks = 5.91e6;
	good.pbKn = good.pbKs = kBar;
	good.radiusMultiplier = 0.5;
	good.tensile = good.cohesion = 297e6;
	good.frictionAngle           = std::atan(0.47);
	EXPECT_NO_THROW(checkMaterial(good, "M"));
	struct Case {
		const char* name;
		void (*spoil)(MaterialParameters&);
	};
	const Case cases[] = {
		{ "kn", [](MaterialParameters& m) { m.kn = -1; } },
		{ "pbKs", [](MaterialParameters& m) { m.pbKs = -1; } },
		{ "pbRadiusMultiplier", [](MaterialParameters& m) { m.radiusMultiplier = 0; } },
		{ "pbTensileStrength", [](MaterialParameters& m) { m.tensile = -5; } },
		{ "pbMomentFactor", [](MaterialParameters& m) { m.momentFactor = 1.5; } },
		{ "pbFrictionAngle", [](MaterialParameters& m) { m.pbFrictionAngle = pi / 2; } },
		{ "frictionAngle", [](MaterialParameters& m) { m.frictionAngle = -0.1; } },
	};
	for (const Case& c : cases) {
		MaterialParameters bad = good;
		c.spoil(bad);
		try {
			checkMaterial(bad, "M");
			ADD_FAILURE() << c.name << " was accepted";
		} catch (const std::invalid_argument& e) {
			EXPECT_NE(std::string(e.what()).find(std::string("M.") + c.name + " = "), std::string::npos) << e.what();
		}
	}
}

TEST(Kinematics, ShearIncrementExactForTranslationZeroForRigidRotation)
{
	// Two spheres 2.1 mm apart (a 0.1 mm gap), contact point in the middle of the gap.
	const Vec3   x1(0, 0, 0), x2(2.1e-3, 0, 0), c(1.05e-3, 0, 0), n(1, 0, 0);
	const double dt = 1e-6;
	// Translation of body 2 across the normal: the whole displacement is shear.
	Vec3 du = shearIncrement(Vec3::Zero(), Vec3::Zero(), x1, Vec3(0, 0.3, 0.4), Vec3::Zero(), x2, c, n, dt);
	EXPECT_NEAR((du - Vec3(0, 0.3e-6, 0.4e-6)).norm(), 0, 1e-20);
	// Rigid rotation about an arbitrary point: v = w x (x - p) for both bodies, same spin.
	const Vec3 w(1.0, -2.0, 3.0), p(0.4e-3, 0.2e-3, -0.7e-3);
	du = shearIncrement(w.cross(x1 - p), w, x1, w.cross(x2 - p), w, x2, c, n, dt);
	EXPECT_NEAR(du.norm(), 0, 1e-20);
	// Spin of body 2 alone about z slides its surface point at c by -w x (x2 - c) dt.
	du = shearIncrement(Vec3::Zero(), Vec3::Zero(), x1, Vec3::Zero(), Vec3(0, 0, 2.0), x2, c, n, dt);
	EXPECT_NEAR(du.y(), -2.0 * 1.05e-3 * dt, 1e-20);
}

TEST(Frame, SinCosMatchesLibmEverywhere)
{
	for (double t : { 0.0, 1e-12, 1e-6, 3e-4, 0.00999, 0.01, 0.5, -0.007, -2.0 }) {
		double s, c;
		sinCos(t, s, c);
		EXPECT_NEAR(s, std::sin(t), 2e-16 * std::max(1e-300, std::abs(std::sin(t))) + 1e-300) << t;
		EXPECT_NEAR(c, std::cos(t), 2.3e-16) << t;
	}
}

// ---- the dashpot of the linear part ----

namespace {
// Head-on impact of two bodies (masses m1, m2; body 2 at speed -v0 towards body 1 at rest) on
// a linear spring-dashpot contact, integrated as YADE does (leapfrog: velocities at half
// steps, the force from the overlap and the approach speed of the last half step). Returns
// the relative rebound speed over the impact speed.
double reboundRatio(double m1, double m2, double k, double zeta, double stepsPerPeriod)
{
	using namespace geogrid::pbond;
	const double m  = effectiveMass(m1, m2);
	const double cn = dashpotCoefficient(zeta, m, k);
	const double dt = 2 * pi * std::sqrt(m / k) / stepsPerPeriod;
	double       x1 = 0, x2 = 1e-3, v1 = 0, v2 = -1.0; // surfaces 1 mm apart, closing at 1 m/s
	for (int i = 0; i < 10 * stepsPerPeriod; ++i) {
		const double overlap = -(x2 - x1);
		double       f       = 0; // on body 2 along +x (repulsive)
		if (overlap > 0) f = linearNormalForce(k, overlap) + dashpotNormalForce(cn, v1 - v2);
		v1 -= f / m1 * dt;
		v2 += f / m2 * dt;
		x1 += v1 * dt;
		x2 += v2 * dt;
		if (overlap <= 0 && v2 - v1 > 0 && x2 - x1 > 1e-3) break; // separated, back at the start distance
	}
	return (v2 - v1) / 1.0;
}
} // namespace

TEST(Dashpot, RestitutionOfATwoBodyImpactEqualsTheSetting)
{
	// For e = 0.9, 0.5, 0.2 and unequal masses the rebound ratio equals e up to the time
	// discretisation: the contact ends between two steps, where the dashpot force is about
	// 2 zeta omega m e v0, so that one step of it misplaced changes the rebound speed by up to
	// 2 zeta (omega dt) e v0 = 4 pi zeta e v0 / N at N steps per period. The bound holds at
	// every N and falls as 1/N.
	using namespace geogrid::pbond;
	for (double e : { 0.9, 0.5, 0.2 }) {
		const double zeta = dampingRatio(e);
		EXPECT_NEAR(restitution(zeta), e, 1e-12);
		for (double n : { 400.0, 1600.0, 6400.0 })
			EXPECT_NEAR(reboundRatio(2.0, 0.5, 1e6, zeta, n) / e, 1.0, 4 * pi * zeta / n) << "e = " << e << ", " << n << " steps per period";
	}
	// undamped: the elastic rebound, to second order in dt
	EXPECT_NEAR(reboundRatio(2.0, 0.5, 1e6, 0.0, 400), 1.0, 1e-6);
	// a body of infinite mass (a wall) leaves the other's mass
	EXPECT_EQ(effectiveMass(std::numeric_limits<double>::infinity(), 3.0), 3.0);
	EXPECT_EQ(effectiveMass(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()), 0.0);
	EXPECT_NEAR(effectiveMass(2.0, 0.5), 0.4, 1e-15);
}

TEST(Dashpot, CriticalStepAndBadValues)
{
	using namespace geogrid::pbond;
	EXPECT_DOUBLE_EQ(criticalStepFactor(0), 1.0);
	EXPECT_NEAR(criticalStepFactor(0.1), 0.90499, 1e-5);
	EXPECT_THROW(dampingRatio(0.0), std::invalid_argument);
	EXPECT_THROW(dampingRatio(1.2), std::invalid_argument);
	EXPECT_THROW(restitution(-0.1), std::invalid_argument);
	try {
		dampingRatio(1.5);
	} catch (const std::invalid_argument& err) {
		EXPECT_NE(std::string(err.what()).find("restitution = 1.5 is invalid: expected a coefficient of restitution in (0, 1]"),
		          std::string::npos);
	}
	MaterialParameters m;
	m.normalDampingRatio = -0.05;
	EXPECT_THROW(checkMaterial(m, "ParallelBondMat"), std::invalid_argument);
	m.normalDampingRatio = 0.3;
	m.shearDampingRatio  = 1.5;
	EXPECT_THROW(checkMaterial(m, "ParallelBondMat"), std::invalid_argument);
}
