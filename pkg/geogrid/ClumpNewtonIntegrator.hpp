// YADE's NewtonIntegrator over a flat list of the bodies it moves and of each clump's members,
// in place of its pass over every body and its clumps' member maps (kernels/RigidMotion.hpp).
#pragma once

#include <core/Body.hpp>
#include <pkg/dem/NewtonIntegrator.hpp>

#include <vector>

namespace yade {

class Clump;

class ClumpNewtonIntegrator : public NewtonIntegrator {
public:
	virtual ~ClumpNewtonIntegrator() = default;
	void action() override;

private:
	// a body's bound as the collider's last run left it (Bound::refPos, sweepLength), read
	// for the collider's trigger: kept here between the collider's runs, so that a step
	// reads the movers' lists in order instead of every bound scattered in memory
	struct BoundCopy {
		Vector3r refPos      = Vector3r::Zero();
		Real     sweepLength = 0;
		bool     bounded     = false; // the body has a bound
	};
	struct Member {
		Body*       body;
		const Se3r* rel; // the member's place in its clump (Clump::members' entry)
		BoundCopy   bound;
	};
	struct Mover {
		Body*     body;
		Clump*    clump;     // null for a standalone body
		int       first = 0; // its members: members[first, first + count)
		int       count = 0;
		BoundCopy bound;
	};
	std::vector<Mover>  movers;
	std::vector<Member> members;
	std::vector<Body*>  seen;    // the container's bodies when the lists were made
	std::vector<long>   workEnd; // the movers' work summed up to each (in standalone steps)
	long                threadShare(int t, int nThreads) const; // first mover of thread t
	static constexpr long prefetchAhead = 4; // movers (2 to 16 measured alike on the quick scene)
	void                prefetchBodies(const Mover&) const;
	void                prefetchStates(const Mover&, bool bounds) const;
	// the collider's trigger for a body at pos (rigid::colliderTrigger; 0 without a bound):
	// from the copy of its bound, or from its bound, copied first
	static Real boundTrigger(bool fromCopy, const Body*, BoundCopy&, const Vector3r& pos);
	bool                listsValid();
	void                makeLists();
	// Bounds change only when a BoundDispatcher runs, and the engines' one is a collider's:
	// the copies hold while every collider of O.engines is an InsertionSortCollider whose
	// run count (numAction) is unchanged since they were taken.
	typedef std::vector<std::pair<const Engine*, long>> ColliderRuns;
	bool         colliderRuns(ColliderRuns&) const; // false: an engine that may update bounds unseen
	ColliderRuns boundsTaken;                       // the collider runs when the copies were taken
	bool         boundsCopied = false;
	// and a witness: one bounded body of the lists, whose bound any BoundDispatcher run stamps
	// with the step (Bound::lastUpdateIter), a run by hand between steps included
	const Body*  witness      = nullptr;
	const Bound* witnessBound = nullptr;
	long         witnessIter  = -1;
	void         takeWitness();
	bool         witnessUnchanged() const;
	// why the flat pass cannot run this step (empty: it can)
	std::string unsupported() const;

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(ClumpNewtonIntegrator, NewtonIntegrator,
		"YADE's :yref:`NewtonIntegrator` for scenes of many clumps: the same motion, to the last bit, at less cost. "
		"NewtonIntegrator visits every body of the container, clump members included (only to skip them), gathers each "
		"clump's forces and moves its members through the clump's member map and the body container. This engine keeps "
		"a flat list of the bodies it moves (standalone bodies and clumps) and, for each clump, of its members, made "
		"again whenever a body is inserted, erased or replaced or a clump's members change; each step then goes through "
		"that list alone. Its arithmetic is NewtonIntegrator's, operation for operation: local damping, gravity "
		"(:yref:`dampGravity<NewtonIntegrator.dampGravity>` either way), blocked DOFs, the delValle2023 rotation of "
		"aspherical bodies, the members' motion and the collider's trigger (:yref:`maxVelocitySq<NewtonIntegrator.maxVelocitySq>`). "
		"For that trigger it keeps a copy of each body's bound reference (:yref:`refPos<Bound.refPos>`, "
		":yref:`sweepLength<Bound.sweepLength>`), taken at the first step after each run of the collider, when every collider of "
		"O.engines is an :yref:`InsertionSortCollider` (or derived, counted by :yref:`numAction<InsertionSortCollider.numAction>`), "
		"and read while that count and the update stamp (:yref:`lastUpdateIter<Bound.lastUpdateIter>`) of one body's bound "
		"are unchanged (a BoundDispatcher run by hand between steps stamps it too); with another collider or a "
		"BoundDispatcher of its own in O.engines it reads the bounds at every step. "
		"Steps it does not cover are left to NewtonIntegrator itself, so that it can stand wherever NewtonIntegrator stands: "
		"a periodic cell, energy tracking, :yref:`mask<NewtonIntegrator.mask>`, density scaling, another "
		":yref:`rotAlgorithm<NewtonIntegrator.rotAlgorithm>` or :yref:`exactAsphericalRot<NewtonIntegrator.exactAsphericalRot>` "
		"off, and an MPI-distributed scene (:yref:`fastSteps<ClumpNewtonIntegrator.fastSteps>` counts the steps it took "
		"itself).",
		((long, fastSteps, 0, Attr::readonly, "Steps integrated by the flat list (the others by NewtonIntegrator's own pass) [-]."))
		((long, listBuilds, 0, Attr::readonly, "How often the flat list was made (at the first step, then after each change of the bodies) [-]."))
		((long, boundReads, 0, Attr::readonly, "Steps that read the bodies' bounds for the collider's trigger; between its collider's runs the others read the copies this engine keeps of them [-]."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ClumpNewtonIntegrator);

} // namespace yade
