// YADE's InsertionSortCollider, keeping as interactions only the sphere pairs that may touch
// before it runs again. The criterion lives in kernels/VerletReach.hpp.
#pragma once

#include <pkg/common/InsertionSortCollider.hpp>

#include "kernels/VerletReach.hpp"

#include <vector>

namespace yade {

class VerletInsertionSortCollider : public InsertionSortCollider {
public:
	virtual ~VerletInsertionSortCollider() = default;
	void action() override;
	void invalidatePersistentData() override;

private:
	// per body, refreshed at every run: centre at the run, reach (kernels/VerletReach.hpp), box
	struct Reach {
		Vector3r pos   = Vector3r::Zero();
		Real     reach = 0;
		Vector3r lo = Vector3r::Zero(), hi = Vector3r::Zero();
		bool     sphere = false; // a Sphere with an Aabb: the criterion applies
	};
	std::vector<Reach>                     reaches;
	std::vector<geogrid::verlet::Pair>     deferred; // sphere pairs with overlapping boxes that cannot touch before the next run
	// held-back interactions kept for the pairs put back later (at most one per held-back
	// pair): freeing them would leave holes in the heap, in which the contacts' geometry and
	// physics are then allocated out of the order the interaction loop visits them
	std::vector<shared_ptr<Interaction>>   spare;
	shared_ptr<Interaction>                recycled(Body::id_t id1, Body::id_t id2);
	Body::id_t                             bodiesAtLastRun = -1;
	Real                                   detectionFactor();
	void                                   refreshReaches();
	bool                                   mayTouch(Body::id_t id1, Body::id_t id2) const;

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(VerletInsertionSortCollider, InsertionSortCollider,
		"An :yref:`InsertionSortCollider` whose interaction container holds only the sphere pairs that can come into contact "
		"before the collider runs again. YADE's collider keeps a (potential) interaction for every pair of overlapping bounding "
		"boxes, and :yref:`InteractionLoop` visits each of them every step; among clumps of overlapping spheres most such pairs "
		"are far from touching. This collider runs YADE's (same bounds, same stride logic: :yref:`verletDist<InsertionSortCollider.verletDist>`, "
		":yref:`targetInterv<InsertionSortCollider.targetInterv>`, bounding functors as usual), then holds back every potential "
		"interaction between two :yref:`Spheres<Sphere>` whose centres, at this run, are farther apart than "
		"R1 + R2 + √3 (s1 + s2), where R is the sphere's radius times the larger of :yref:`Bo1_Sphere_Aabb.aabbEnlargeFactor` and "
		"the sphere–sphere geometry functors' ``interactionDetectionFactor`` (at least 1) and s its bound's "
		":yref:`sweepLength<Bound.sweepLength>`. Until the next run no centre moves by s or more along any axis "
		"(:yref:`NewtonIntegrator` re-runs the collider as soon as one does), i.e. less than √3 s in distance, so such a "
		"pair cannot touch. Held-back pairs are checked again at every run and put back into the container when they come "
		"within reach, before the :yref:`InteractionLoop` of that step; pairs whose boxes separate are forgotten (YADE's "
		"collider finds them again when the boxes overlap anew). A held-back pair's interaction object is kept (at most one per "
		"held-back pair, fewer than YADE's collider keeps in its container) and given to the next pair put back: freed, they left "
		"holes in the heap in which the contacts' geometry and physics were then allocated out of the order in which the "
		"interaction loop visits them (1.3 times YADE's step on DEM2020's rotating drum, 1.06 times with them kept). The real interactions, and hence every force, are those of "
		":yref:`InsertionSortCollider`. Pairs involving other shapes (boxes, facets, walls) are kept as YADE keeps them. "
		"Periodic cells are not supported (an error is raised at the first run).",
		((bool, sortInteractions, false, Attr::noSave, "Reorder the interaction container by the bodies' ids at every run. Default False: the container keeps the order in which its interactions were made, the held-back pairs taken out without moving the others, which is also the order of the interactions in memory, so that the interaction loop walks them in memory order (on a dense packing of 14,500 spheres, sorting by ids made the step about 1.5 times slower; see benchmarks/results/interaction_order). The forces do not depend on the order, but their sums on a body are taken in another order (a round-off difference)."))
		((long, nDeferred, 0, Attr::readonly, "Sphere pairs held back at the last run (boxes overlap, spheres out of reach) [-]."))
		((long, nPromoted, 0, Attr::readonly, "Held-back pairs put back into the interaction container since this collider was created [-]."))
		((long, nHeldBack, 0, Attr::readonly, "Potential interactions taken out of the container since this collider was created [-]."))
		((Real, reachFactor, 1, Attr::readonly, "Factor on the sphere radii used at the last run: the larger of Bo1_Sphere_Aabb.aabbEnlargeFactor, the sphere–sphere Ig2 interactionDetectionFactor and 1 [-]."))
		,
		/* ctor */,
		/* py */
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(VerletInsertionSortCollider);

} // namespace yade
