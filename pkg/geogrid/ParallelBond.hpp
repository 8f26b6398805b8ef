// Parallel-bond contact law for bonded-sphere geogrids: material, interaction physics, the
// Ip2 functor that creates (and bonds) contacts and the Law2 functor that updates them.
// The maths lives in kernels/ParallelBondKernel.hpp; these classes are the YADE wrapping.
#pragma once

#include <core/Dispatching.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/ScGeom.hpp>

#include "kernels/ParallelBondKernel.hpp"

#include <limits>

namespace yade {

class ParallelBondMat : public FrictMat {
public:
	virtual ~ParallelBondMat() = default;
	void postLoad(ParallelBondMat&);
	Real getFrictionAngle() const { return frictionAngle; }
	void setFrictionAngle(Real a);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ParallelBondMat, FrictMat,
		"Material of the PFC-style linear + parallel-bond contact model (Potyondy & Cundall 2004; strength form of PFC 5's "
		"linear parallel bond). The linear part uses :yref:`kn<ParallelBondMat.kn>` and :yref:`ks<ParallelBondMat.ks>` "
		"(per body, combined in series) and friction tan(:yref:`frictionAngle<FrictMat.frictionAngle>`); ``young`` and "
		"``poisson`` are not used. The bond part is active only between two bodies whose ``pbKn`` is > 0. Walls, boxes and "
		"clump members use this material for their linear contacts (set ``pbKn=0``). Values are checked when set: "
		"a bad one raises ValueError naming it.",
		((Real, kn, 1e8, Attr::triggerPostLoad, "Linear normal stiffness of one body [N/m]; a contact's is the two bodies' values in series. Default 1e8 N/m."))
		((Real, ks, 1e8, Attr::triggerPostLoad, "Linear shear stiffness of one body [N/m]; a contact's is the two bodies' values in series. Default 1e8 N/m."))
		((Real, pbKn, 0, Attr::triggerPostLoad, "Parallel-bond normal stiffness per unit area k̄n [Pa/m]. 0 (default): this body never bonds."))
		((Real, pbKs, 0, Attr::triggerPostLoad, "Parallel-bond shear stiffness per unit area k̄s [Pa/m]. Default 0."))
		((Real, pbRadiusMultiplier, 1, Attr::triggerPostLoad, "Bond radius multiplier λ̄ > 0: bond radius R̄ = λ̄·min(R1, R2) [-]. Default 1."))
		((Real, pbTensileStrength, std::numeric_limits<Real>::infinity(), Attr::triggerPostLoad, "Bond tensile strength σ̄c [Pa] (≥ 0). Default +inf (unbreakable)."))
		((Real, pbCohesion, std::numeric_limits<Real>::infinity(), Attr::triggerPostLoad, "Bond cohesion c̄ [Pa] (≥ 0): shear strength is c̄ + σ tan φ̄ with σ = F̄n/Ā compressive. Default +inf."))
		((Real, pbFrictionAngle, 0, Attr::triggerPostLoad, "Bond friction angle φ̄ [rad] in [0, π/2). 0 (default) gives a constant shear strength c̄ (PFC 4 / 2004 form)."))
		((Real, pbMomentFactor, 1, Attr::triggerPostLoad, "Moment-contribution factor β̄ in [0, 1] of the peak bond stresses [-]. Default 1."))
		((Real, normalDampingRatio, 0, Attr::triggerPostLoad, "Critical-damping ratio ζn in [0, 1] of a viscous dashpot beside the linear normal spring (PFC's linear model, dp_nratio) [-]: F = 2 ζn √(m kn) v_n, m the contact's effective mass, v_n the approach speed; a head-on impact rebounds with restitution e = exp(−π ζn / √(1 − ζn²)) (materials.damping_ratio(e) gives ζn for e). A contact takes the smaller of its two bodies' values, as for the bond parameters: a wall or a grid without a dashpot keeps its contacts undamped (a dashpot between the servo-controlled plate and the grains would feed the plate's speed back into the stress the servo measures). The dashpot acts on the relative velocity of the bodies only, never on a body's absolute motion, and only while the linear part is in contact. Default 0 (none)."))
		((Real, shearDampingRatio, 0, Attr::triggerPostLoad, "Critical-damping ratio ζs in [0, 1] of a viscous dashpot beside the linear shear spring [-]: F = −2 ζs √(m ks) v_s, v_s the tangential relative velocity at the contact point; off while the contact slides (Coulomb's limit then caps the spring's force alone). A contact takes the smaller of its two bodies' values. m is the translational effective mass: the tangential motion at the contact point also turns the bodies, so on clumps the dashpot damps that motion several times more than ζs says, and the time step's dashpot factor (computed from ζs) does not cover it; a sheared quick sample of 6-sphere clumps diverged with ζs = 0.5 (ζn = 0.5). Default 0 (none)."))
		,
		createIndex();,
		.add_property("frictionAngle", &ParallelBondMat::getFrictionAngle, &ParallelBondMat::setFrictionAngle,
			"Friction angle of the linear part [rad] in [0, π/2), μ = tan(frictionAngle); checked when set. Default 0.5 (FrictMat's).")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(ParallelBondMat, FrictMat);
};
REGISTER_SERIALIZABLE(ParallelBondMat);

class ParallelBondPhys : public RotStiffFrictPhys {
public:
	virtual ~ParallelBondPhys() = default;
	enum { neverBonded = 0, brokenTension = 1, brokenShear = 2, bonded = 3 };
	bool isBonded() const { return pbState == bonded; }
	void breakBond(int why);
	// Derived from the stored radius and loads rather than stored: a bond per grid contact
	// is touched every step, and fewer bytes per interaction is less memory traffic.
	Real getArea() const;
	Real getSigmaMax() const;
	Real getTauMax() const;
	geogrid::pbond::PeakStresses peak() const; // of the current loads; zeros if never bonded
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ParallelBondPhys, RotStiffFrictPhys,
		"Interaction physics of the linear + parallel-bond model. :yref:`kn<NormPhys.kn>`, :yref:`ks<NormShearPhys.ks>` hold the "
		"contact's current tangent stiffness (linear part plus, while bonded, k̄n·Ā and k̄s·Ā) and "
		":yref:`kr<RotStiffFrictPhys.kr>`, :yref:`ktw<RotStiffFrictPhys.ktw>` the bond's bending and twisting stiffness "
		"(k̄n·Ī, k̄s·J̄) so that YADE's GlobalStiffnessTimeStepper and servos see them. :yref:`normalForce<NormPhys.normalForce>` "
		"and :yref:`shearForce<NormShearPhys.shearForce>` are the total force on body 2 (linear + bond) [N]. Forces and "
		"moments are those acting on body 2; the normal points from body 1 to body 2.",
		// (members in this order: what every contact's step reads and writes first, the bond's
		// own state after it, so that an unbonded contact touches as few cache lines as it can)
		((Real, linearKn, 0, , "Normal stiffness of the linear part [N/m] (the two bodies' kn in series)."))
		((Real, linearKs, 0, , "Shear stiffness of the linear part [N/m] (the two bodies' ks in series)."))
		((Vector3r, linearShearForce, Vector3r::Zero(), , "Shear force of the linear (frictional) part on body 2 [N]."))
		((Vector3r, frameNormal, Vector3r::Zero(), , "Contact normal at the last update; the stored shear forces and bending moment are carried from it to the current normal [-]."))
		((Real, prevOverlap, 0, , "Overlap (penetration depth) at the last update [m]; its increase drives the bond normal force."))
		((Real, linearRefOverlap, 0, , "Overlap at which the linear part carries no load [m]: the overlap of the pair when it was bonded (a bonded pair starts stress-free in both parts, as PFC's incremental linear mode; spheres of a grid may overlap by design), 0 for a pair never bonded. The linear normal force is k_n·max(overlap − linearRefOverlap, 0)."))
		((Real, normalDampingRatio, 0, , "Critical-damping ratio of the normal dashpot of the linear part [-] (the smaller of the two materials')."))
		((Real, shearDampingRatio, 0, , "Critical-damping ratio of the shear dashpot of the linear part [-] (the smaller of the two materials')."))
		((Real, effectiveMass, 0, , "Effective mass m1 m2 / (m1 + m2) of the contact for its dashpots [kg]: a clump member counts with its clump's mass, a body that is not dynamic or whose translations are all blocked as infinitely heavy. Set when the contact is created (bonds.refresh_effective_masses() sets it anew after masses change)."))
		((int, pbState, 0, , "Bond state, PFC's codes: 0 never bonded, 1 broken in tension, 2 broken in shear, 3 bonded."))
		((Real, pbRadius, 0, , "Bond radius R̄ = λ̄·min(R1, R2) [m]."))
		((Real, pbKn, 0, , "Bond normal stiffness per unit area k̄n [Pa/m] of this contact."))
		((Real, pbKs, 0, , "Bond shear stiffness per unit area k̄s [Pa/m] of this contact."))
		((Real, pbNormalForce, 0, , "Bond normal force F̄n [N], positive in compression."))
		((Vector3r, pbShearForce, Vector3r::Zero(), , "Bond shear force F̄s on body 2 [N] (global frame, in the contact plane)."))
		((Real, pbTwistMoment, 0, , "Bond twisting moment M̄t on body 2 about the normal [N·m]."))
		((Vector3r, pbBendingMoment, Vector3r::Zero(), , "Bond bending moment M̄b on body 2 [N·m] (global frame, in the contact plane)."))
		((Real, pbTensileStrength, std::numeric_limits<Real>::infinity(), , "Bond tensile strength σ̄c [Pa]."))
		((Real, pbCohesion, std::numeric_limits<Real>::infinity(), , "Bond cohesion c̄ [Pa]."))
		((Real, pbFrictionAngle, 0, , "Bond friction angle φ̄ [rad]."))
		((Real, pbMomentFactor, 1, , "Moment-contribution factor β̄ [-]."))
		,
		createIndex();,
		.add_property("pbArea", &ParallelBondPhys::getArea, "Bond cross-section area Ā = πR̄² [m²] (read-only, from pbRadius; 0 if never bonded).")
		.add_property("pbSigmaMax", &ParallelBondPhys::getSigmaMax, "Current peak normal stress of the bond σ̄ = −F̄n/Ā + β̄|M̄b|R̄/Ī [Pa], tension positive (read-only, from the current loads; 0 once broken or if never bonded).")
		.add_property("pbTauMax", &ParallelBondPhys::getTauMax, "Current peak shear stress of the bond τ̄ = |F̄s|/Ā + β̄|M̄t|R̄/J̄ [Pa] (read-only, from the current loads; 0 once broken or if never bonded).")
	);
	// clang-format on
	REGISTER_CLASS_INDEX(ParallelBondPhys, RotStiffFrictPhys);
};
REGISTER_SERIALIZABLE(ParallelBondPhys);

class Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& interaction) override;
	FUNCTOR2D(ParallelBondMat, ParallelBondMat);

private:
	// go() past its common case (a contact that has its physics, no bonding asked for): kept
	// out of go() so that the call made for every contact at every step stays a few instructions
	__attribute__((noinline)) void make(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& interaction);

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys, IPhysFunctor,
		"Create :yref:`ParallelBondPhys` from two :yref:`ParallelBondMat`. Linear stiffnesses are the bodies' values in series; "
		"friction is tan of the smaller frictionAngle. Bond parameters of a pair are the smaller of the two materials' values "
		"(identical for a grid of one material). With :yref:`setBondsNow<Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys.setBondsNow>`, "
		"every interaction it handles in that step between two bodies with pbKn > 0 is bonded in its current (stress-free) "
		"state, including pairs a small gap apart that the geometry functor detects (Ig2_Sphere_Sphere_ScGeom[6D].interactionDetectionFactor "
		"with a matching Bo1_Sphere_Aabb.aabbEnlargeFactor).",
		((bool, setBondsNow, false, , "Bond all bondable interactions handled in the current step; turns itself off at the next step. Default False."))
		((long, bondingIter, -1, Attr::readonly, "Iteration in which setBondsNow is acting (-1 when idle)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys);

class Law2_ScGeom6D_ParallelBondPhys_ParallelBond : public LawFunctor {
public:
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	// ScGeom: the law reads the normal, contact point and overlap only, which ScGeom6D (a
	// ScGeom) holds too; so both YADE's Ig2_*_ScGeom and Ig2_*_ScGeom6D functors feed it.
	FUNCTOR2D(ScGeom, ParallelBondPhys);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(Law2_ScGeom6D_ParallelBondPhys_ParallelBond, LawFunctor,
		"Linear + parallel-bond contact law (PFC3D 'linearpbond'; Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, "
		"1329-1364; strength form of PFC 5, with c̄ + σ tan φ̄ shear strength). Linear part: F_n = k_n·max(overlap − overlap at bonding, 0) (:yref:`linearRefOverlap<ParallelBondPhys.linearRefOverlap>`), "
		"incremental shear δF_s = −k_s δU_s capped by μF_n, no tension; optional viscous dashpots beside both springs "
		"(:yref:`normalDampingRatio<ParallelBondMat.normalDampingRatio>`, :yref:`shearDampingRatio<ParallelBondMat.shearDampingRatio>`). Bond part (while pbState = 3), incrementally: "
		"ΔF̄n = k̄nĀΔUn, ΔF̄s = −k̄sĀΔUs, ΔM̄t = −k̄sJ̄Δθt, ΔM̄b = −k̄nĪΔθb with Δθ = (ω2 − ω1)Δt; the stored shear force and "
		"bending moment are carried with the contact frame by exact rotations (objective under rigid-body motion). ΔUs is the "
		"relative tangential displacement at the contact point from the bodies' velocities, spins and actual branch vectors "
		"(PFC's definition; Ig2's avoidGranularRatcheting does not apply), exact across a gap. Failure: "
		"tension when σ̄ ≥ σ̄c, else shear when τ̄ ≥ c̄ + (F̄n/Ā) tan φ̄; the bond's loads and stiffness then vanish and the "
		"contact goes on as the linear part. An unbonded interaction is erased when the surfaces separate, a bonded one never. "
		"Use with YADE's Ig2_Sphere_Sphere_ScGeom, Ig2_Box_Sphere_ScGeom, Ig2_Facet_Sphere_ScGeom or their *_ScGeom6D "
		"variants: the law reads the contact's normal, point and overlap only (the plain ScGeom functors are the cheaper; "
		"this package's engine lists use them).",
		((long, brokenInTension, 0, , "Bonds broken in tension by this functor since it was created [-]."))
		((long, brokenInShear, 0, , "Bonds broken in shear by this functor since it was created [-]."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(Law2_ScGeom6D_ParallelBondPhys_ParallelBond);

} // namespace yade
