#include "ParallelBond.hpp"
#include "BodyAccess.hpp"
#include "kernels/ParallelBondKernel.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((ParallelBondMat)(ParallelBondPhys)(Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys)(Law2_ScGeom6D_ParallelBondPhys_ParallelBond));

namespace pb = geogrid::pbond;

namespace {
	pb::MaterialParameters parametersOf(const ParallelBondMat& m)
	{
		pb::MaterialParameters p;
		p.kn               = m.kn;
		p.ks               = m.ks;
		p.frictionAngle    = m.frictionAngle;
		p.pbKn             = m.pbKn;
		p.pbKs             = m.pbKs;
		p.radiusMultiplier = m.pbRadiusMultiplier;
		p.tensile          = m.pbTensileStrength;
		p.cohesion         = m.pbCohesion;
		p.pbFrictionAngle  = m.pbFrictionAngle;
		p.momentFactor     = m.pbMomentFactor;
		p.normalDampingRatio = m.normalDampingRatio;
		p.shearDampingRatio  = m.shearDampingRatio;
		return p;
	}

	// The mass with which a body resists a contact force [kg]: its clump's for a clump
	// member; infinite for a body that is not dynamic or whose translations are blocked.
	Real inertialMass(const Body* b, const Scene* scene)
	{
		if (b->isClumpMember()) b = Body::byId(b->clumpId, const_cast<Scene*>(scene)).get();
		if (!b->isDynamic() || (b->state->blockedDOFs & State::DOF_XYZ) == State::DOF_XYZ) return std::numeric_limits<Real>::infinity();
		return b->state->mass;
	}


	pb::Loads loadsOf(const ParallelBondPhys& p)
	{
		pb::Loads l;
		l.normalForce   = p.pbNormalForce;
		l.shearForce    = p.pbShearForce;
		l.twistMoment   = p.pbTwistMoment;
		l.bendingMoment = p.pbBendingMoment;
		return l;
	}

	// Bond the interaction in its current state: loads start from zero at the present geometry.
	void bond(ParallelBondPhys& p, const ParallelBondMat& m1, const ParallelBondMat& m2, const ScGeom& g)
	{
		const pb::Section s = pb::section(std::min(m1.pbRadiusMultiplier, m2.pbRadiusMultiplier), g.radius1, g.radius2);
		p.pbState           = ParallelBondPhys::bonded;
		p.pbRadius          = s.radius;
		p.pbKn              = std::min(m1.pbKn, m2.pbKn);
		p.pbKs              = std::min(m1.pbKs, m2.pbKs);
		p.pbTensileStrength = std::min(m1.pbTensileStrength, m2.pbTensileStrength);
		p.pbCohesion        = std::min(m1.pbCohesion, m2.pbCohesion);
		p.pbFrictionAngle   = std::min(m1.pbFrictionAngle, m2.pbFrictionAngle);
		p.pbMomentFactor    = std::min(m1.pbMomentFactor, m2.pbMomentFactor);
		p.pbNormalForce     = 0;
		p.pbShearForce      = Vector3r::Zero();
		p.pbTwistMoment     = 0;
		p.pbBendingMoment   = Vector3r::Zero();
		p.kn                      = p.linearKn + p.pbKn * s.area;
		p.ks                      = p.linearKs + p.pbKs * s.area;
		p.kr                      = p.pbKn * s.inertia;
		p.ktw                     = p.pbKs * s.polar;
		p.frameNormal             = g.normal;
		p.prevOverlap             = g.penetrationDepth;
		p.linearRefOverlap        = std::max(g.penetrationDepth, Real(0));
	}
} // namespace

void ParallelBondMat::postLoad(ParallelBondMat&) { pb::checkMaterial(parametersOf(*this), "ParallelBondMat"); }

void ParallelBondMat::setFrictionAngle(Real a)
{
	pb::MaterialParameters p = parametersOf(*this);
	p.frictionAngle          = a;
	pb::checkMaterial(p, "ParallelBondMat");
	frictionAngle = a;
}

Real ParallelBondPhys::getArea() const { return pb::sectionFromRadius(pbRadius).area; }

pb::PeakStresses ParallelBondPhys::peak() const
{
	return pbRadius > 0 ? pb::peakStresses(loadsOf(*this), pb::sectionFromRadius(pbRadius), pbMomentFactor) : pb::PeakStresses {};
}

Real ParallelBondPhys::getSigmaMax() const { return peak().sigma; }

Real ParallelBondPhys::getTauMax() const { return peak().tau; }

void ParallelBondPhys::breakBond(int why)
{
	pbState         = why;
	pbNormalForce   = 0;
	pbShearForce    = Vector3r::Zero();
	pbTwistMoment   = 0;
	pbBendingMoment = Vector3r::Zero();
	kn              = linearKn;
	ks              = linearKs;
	kr = ktw = 0;
}

void Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys::go(
        const shared_ptr<Material>& b1, const shared_ptr<Material>& b2, const shared_ptr<Interaction>& interaction)
{
	if (!setBondsNow && interaction->phys) { // the common case, every step for every contact
		if (bondingIter != -1) bondingIter = -1; // (see below)
		return;
	}
	make(b1, b2, interaction);
}

void Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys::make(
        const shared_ptr<Material>& b1, const shared_ptr<Material>& b2, const shared_ptr<Interaction>& interaction)
{
	if (!setBondsNow) {
		// turned off by hand during its iteration: forget it (a store only then, as the
		// threads share this functor)
		if (bondingIter != -1) bondingIter = -1;
		if (interaction->phys) return;
	} else if (bondingIter == -1) {
		bondingIter = scene->iter; // setBondsNow acts during exactly one iteration, the first in which it is seen
	} else if (bondingIter != scene->iter) {
		bondingIter = -1;
		setBondsNow = false;
		if (interaction->phys) return;
	}
	const ParallelBondMat* m1   = YADE_CAST<ParallelBondMat*>(b1.get());
	const ParallelBondMat* m2   = YADE_CAST<ParallelBondMat*>(b2.get());
	const ScGeom*          geom = dynamic_cast<ScGeom*>(interaction->geom.get());
	if (!geom)
		throw std::runtime_error(
		        "Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys: interaction #" + std::to_string(interaction->getId1()) + "+#"
		        + std::to_string(interaction->getId2()) + " has geometry " + interaction->geom->getClassName()
		        + ", expected ScGeom or ScGeom6D (use YADE's Ig2_*_ScGeom or Ig2_*_ScGeom6D geometry functors)");
	const bool bondable = setBondsNow && m1->pbKn > 0 && m2->pbKn > 0;
	if (interaction->phys) {
		if (bondable) {
			auto* p = YADE_CAST<ParallelBondPhys*>(interaction->phys.get());
			if (!p->isBonded()) bond(*p, *m1, *m2, *geom);
		}
		return;
	}
	// Material values were checked when set (ParallelBondMat::postLoad, setFrictionAngle).
	auto p                    = shared_ptr<ParallelBondPhys>(new ParallelBondPhys());
	p->linearKn               = pb::seriesStiffness(m1->kn, m2->kn);
	p->linearKs               = pb::seriesStiffness(m1->ks, m2->ks);
	p->kn                     = p->linearKn;
	p->ks                     = p->linearKs;
	p->tangensOfFrictionAngle = std::tan(std::min(m1->frictionAngle, m2->frictionAngle));
	p->frameNormal            = geom->normal;
	p->prevOverlap            = geom->penetrationDepth;
	p->normalDampingRatio     = std::min(m1->normalDampingRatio, m2->normalDampingRatio);
	p->shearDampingRatio      = std::min(m1->shearDampingRatio, m2->shearDampingRatio);
	if (p->normalDampingRatio > 0 || p->shearDampingRatio > 0)
		p->effectiveMass = pb::effectiveMass(
		        inertialMass(Body::byId(interaction->getId1(), scene).get(), scene),
		        inertialMass(Body::byId(interaction->getId2(), scene).get(), scene));
	if (bondable) bond(*p, *m1, *m2, *geom);
	interaction->phys = p;
}

bool Law2_ScGeom6D_ParallelBondPhys_ParallelBond::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	ScGeom*           geom = YADE_CAST<ScGeom*>(ig.get());
	ParallelBondPhys* phys = YADE_CAST<ParallelBondPhys*>(ip.get());
	const Body::id_t  id1 = I->getId1(), id2 = I->getId2();
	const State*      s1 = geogrid_access::body(scene, id1)->state.get();
	const State*      s2 = geogrid_access::body(scene, id2)->state.get();
	const Real        dt = scene->dt;
	const Vector3r&   n  = geom->normal;
	const Real        overlap = geom->penetrationDepth;

	if (!phys->isBonded() && overlap < 0) return false; // separated, nothing holds it: erase

	// Carry stored tangent quantities with the contact frame (rotation of the normal + mean spin about it).
	const pb::FrameRotation carry(phys->frameNormal, n, 0.5 * dt * n.dot(s1->angVel + s2->angVel));
	if (!carry.identity()) {
		if (phys->linearShearForce != Vector3r::Zero()) phys->linearShearForce = carry(phys->linearShearForce);
		if (phys->isBonded()) {
			phys->pbShearForce    = carry(phys->pbShearForce);
			phys->pbBendingMoment = carry(phys->pbBendingMoment);
		}
		phys->frameNormal = n;
	}
	const Real dOverlap = overlap - phys->prevOverlap;
	phys->prevOverlap   = overlap;
	// Shear increment at the contact point from the actual branch vectors (not ScGeom's
	// radius-based one, which scales translations by (R1+R2)/distance across a gap).
	const bool     periodic  = scene->isPeriodic;
	const Vector3r pos2Shift = periodic ? scene->cell->intrShiftPos(I->cellDist) : Vector3r::Zero();
	const Vector3r vel2Shift = periodic ? scene->cell->intrShiftVel(I->cellDist) : Vector3r::Zero();
	const Vector3r relVel    = pb::relativeVelocity(
                s1->vel, s1->angVel, s1->pos, s2->vel + vel2Shift, s2->angVel, s2->pos + pos2Shift, geom->contactPoint);
	const Vector3r dUs = pb::shearIncrement(relVel, n, dt);

	// Linear part: no tension, Coulomb-capped incremental shear; dashpots beside the springs.
	const Real linearOverlap = overlap - phys->linearRefOverlap;
	const Real linearFn      = pb::linearNormalForce(phys->linearKn, linearOverlap);
	Real       dashpotFn     = 0;
	Vector3r   dashpotFs     = Vector3r::Zero();
	if (linearOverlap > 0) {
		const bool sliding = pb::updateLinearShear(phys->linearShearForce, dUs, phys->linearKs, linearFn, phys->tangensOfFrictionAngle);
		if (phys->normalDampingRatio > 0)
			dashpotFn = pb::dashpotNormalForce(pb::dashpotCoefficient(phys->normalDampingRatio, phys->effectiveMass, phys->linearKn), -n.dot(relVel));
		if (phys->shearDampingRatio > 0 && !sliding)
			dashpotFs = -pb::dashpotCoefficient(phys->shearDampingRatio, phys->effectiveMass, phys->linearKs) * (dUs / dt);
	} else
		phys->linearShearForce = Vector3r::Zero();

	// Bond part.
	if (phys->isBonded()) {
		pb::Increments d;
		d.normal = dOverlap;
		d.shear  = dUs;
		pb::splitRotation((s2->angVel - s1->angVel) * dt, n, d.twist, d.bending);
		pb::Loads         loads = loadsOf(*phys);
		const pb::Section sec   = pb::sectionFromRadius(phys->pbRadius);
		pb::addIncrements(loads, d, sec, pb::Stiffness { phys->pbKn, phys->pbKs });
		const pb::Strength strength { phys->pbTensileStrength, phys->pbCohesion, phys->pbFrictionAngle, phys->pbMomentFactor };
		const pb::Failure  f        = pb::checkFailure(loads, sec, strength);
		if (f == pb::Failure::none) {
			phys->pbNormalForce   = loads.normalForce;
			phys->pbShearForce    = loads.shearForce;
			phys->pbTwistMoment   = loads.twistMoment;
			phys->pbBendingMoment = loads.bendingMoment;
		} else {
			phys->breakBond(f == pb::Failure::tension ? ParallelBondPhys::brokenTension : ParallelBondPhys::brokenShear);
			if (f == pb::Failure::tension) {
#pragma omp atomic
				++brokenInTension;
			} else {
#pragma omp atomic
				++brokenInShear;
			}
			if (overlap < 0) return false;
		}
	}

	// (a bond's loads are read only while it holds: they are zero otherwise, and an unbonded
	// contact then leaves their cache line alone)
	const bool bonded     = phys->isBonded();
	phys->normalForce     = (linearFn + dashpotFn + (bonded ? phys->pbNormalForce : Real(0))) * n;
	phys->shearForce      = phys->linearShearForce + dashpotFs;
	if (bonded) phys->shearForce += phys->pbShearForce;
	const Vector3r force2 = phys->normalForce + phys->shearForce; // on body 2
	// Torques: the force acts at the contact point; the bond moment acts on body 2 and its
	// opposite on body 1. One addTorque per body.
	const Vector3r& c       = geom->contactPoint;
	Vector3r        torque2 = (c - (s2->pos + pos2Shift)).cross(force2);
	Vector3r        torque1 = (c - s1->pos).cross(-force2);
	if (bonded) {
		const Vector3r moment2 = phys->pbTwistMoment * n + phys->pbBendingMoment;
		torque2 += moment2;
		torque1 -= moment2;
	}
	scene->forces.addForce(id1, -force2);
	scene->forces.addForce(id2, force2);
	scene->forces.addTorque(id1, torque1);
	scene->forces.addTorque(id2, torque2);
	return true;
}

} // namespace yade
