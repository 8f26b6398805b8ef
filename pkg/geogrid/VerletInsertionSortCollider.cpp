#include "VerletInsertionSortCollider.hpp"

#include <core/InteractionContainer.hpp>
#include <core/InteractionLoop.hpp>
#include <core/Scene.hpp>
#include <pkg/common/Bo1_Aabb.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/Ig2_Sphere_Sphere_ScGeom.hpp>

#include <algorithm>

namespace yade {

YADE_PLUGIN((VerletInsertionSortCollider));
CREATE_LOGGER(VerletInsertionSortCollider);

namespace vr = geogrid::verlet;

void VerletInsertionSortCollider::invalidatePersistentData()
{
	InsertionSortCollider::invalidatePersistentData();
	deferred.clear();
	spare.clear();
}

shared_ptr<Interaction> VerletInsertionSortCollider::recycled(Body::id_t id1, Body::id_t id2)
{
	if (spare.empty()) return shared_ptr<Interaction>(new Interaction(id1, id2));
	shared_ptr<Interaction> I = std::move(spare.back());
	spare.pop_back();
	// as Interaction(id1, id2) leaves a new one (InteractionContainer::insert sets linIx and iterBorn)
	I->id1          = id1;
	I->id2          = id2;
	I->cellDist     = Vector3i::Zero();
	I->iterLastSeen = -1;
	I->linIx        = -1;
	I->iterBorn     = -1;
	I->reset(); // geom, phys and the functor cache; iterMadeReal, isActive
	return I;
}

Real VerletInsertionSortCollider::detectionFactor()
{
	// the sphere's detection radius: the bound functor's box and the geometry functor's
	// detection range, whichever is larger (each <= 0 or < 1 means the plain radius)
	Real f = 1;
	for (const auto& bf : boundDispatcher->functors)
		if (const auto* b = dynamic_cast<const Bo1_Sphere_Aabb*>(bf.get())) f = std::max(f, b->aabbEnlargeFactor);
	for (const auto& e : scene->engines) {
		const auto* loop = dynamic_cast<const InteractionLoop*>(e.get());
		if (!loop) continue;
		for (const auto& gf : loop->geomDispatcher->functors)
			if (const auto* g = dynamic_cast<const Ig2_Sphere_Sphere_ScGeom*>(gf.get())) f = std::max(f, g->interactionDetectionFactor);
	}
	return f;
}

void VerletInsertionSortCollider::refreshReaches()
{
	const long n = (long)scene->bodies->size();
	reaches.resize(n);
	reachFactor        = detectionFactor();
	const int sphereIx = Sphere::getClassIndexStatic();
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long id = 0; id < n; ++id) {
		Reach&                  r = reaches[id];
		const shared_ptr<Body>& b = (*scene->bodies)[id];
		r.sphere                  = false;
		if (!b || !b->bound || !b->shape) continue;
		r.lo = b->bound->min;
		r.hi = b->bound->max;
		if (b->shape->getClassIndex() != sphereIx) continue;
		r.sphere = true;
		r.pos    = b->bound->refPos;
		r.reach  = vr::reach(reachFactor * static_cast<const Sphere*>(b->shape.get())->radius, b->bound->sweepLength);
	}
}

bool VerletInsertionSortCollider::mayTouch(Body::id_t id1, Body::id_t id2) const
{
	const Reach &a = reaches[id1], &b = reaches[id2];
	return !(a.sphere && b.sphere) || vr::mayTouch(a.pos, a.reach, b.pos, b.reach);
}

void VerletInsertionSortCollider::action()
{
	if (scene->isPeriodic)
		throw std::runtime_error(
		        "VerletInsertionSortCollider: the scene is periodic (O.periodic is True), which this collider does not support: "
		        "expected an aperiodic scene (use InsertionSortCollider for periodic cells)");
	const int reinit0 = numReinit;
	InsertionSortCollider::action();
	InteractionContainer* ic = scene->interactions.get();
	const Body::id_t      nb = (Body::id_t)scene->bodies->size();
	// A full re-initialisation makes a potential interaction of every overlapping pair again,
	// held-back ones included: start afresh from the container.
	if (numReinit != reinit0) deferred.clear();
	// Bodies erased or appended: ids may have been reused, and a pair may now be listed twice.
	else if (nb != bodiesAtLastRun) {
		std::sort(deferred.begin(), deferred.end());
		deferred.erase(std::unique(deferred.begin(), deferred.end()), deferred.end());
	}
	bodiesAtLastRun = nb;
	refreshReaches();

	// 1. pairs held back at earlier runs: forgotten once their boxes separate (the box
	//    collider will find them again), back into the container once within reach
	const auto overlap = [&](Body::id_t i, Body::id_t j) {
		if (i >= nb || j >= nb || !reaches[i].sphere || !reaches[j].sphere) return false; // erased or changed
		return vr::boxesOverlap(reaches[i].lo, reaches[i].hi, reaches[j].lo, reaches[j].hi);
	};
	const auto touch   = [&](Body::id_t i, Body::id_t j) { return mayTouch(i, j); };
	const auto promote = [&](Body::id_t i, Body::id_t j) {
#ifdef YADE_MPI // a YADE built with MPI asks which subdomain the pair is seen from
		if (!Collider::mayCollide(Body::byId(i, scene).get(), Body::byId(j, scene).get(), scene->subdomain) || ic->found(i, j))
			return;
#else
		if (!Collider::mayCollide(Body::byId(i, scene).get(), Body::byId(j, scene).get()) || ic->found(i, j)) return;
#endif
		ic->insert(recycled(i, j));
	};
	nPromoted += (long)vr::sweepDeferred(deferred, overlap, touch, promote);

	// 2. potential interactions of sphere pairs out of reach leave the container (new ones
	//    from this run's sort, and older ones whose spheres have moved apart); the others keep
	//    their order (the container's erase moves its last interaction into the hole, so the
	//    order is put back afterwards): the order in which they were made, which is that of
	//    their memory, so that the interaction loop walks memory in order
	std::vector<shared_ptr<Interaction>> kept;
	kept.reserve(ic->size());
	std::vector<shared_ptr<Interaction>> out;
	for (size_t linPos = 0; linPos < ic->size(); ++linPos) {
		const shared_ptr<Interaction>& I   = (*ic)[linPos];
		const Body::id_t               id1 = I->getId1(), id2 = I->getId2();
		if (!I->isReal() && id1 < nb && id2 < nb && !mayTouch(id1, id2)) out.push_back(I);
		else
			kept.push_back(I);
	}
	for (auto& I : out) {
		const Body::id_t id1 = I->getId1(), id2 = I->getId2();
		deferred.emplace_back(std::min(id1, id2), std::max(id1, id2));
		ic->erase(id1, id2, I->linIx);
		if (I.use_count() == 1) spare.push_back(std::move(I)); // held nowhere else (not from Python, say)
	}
	if (spare.size() > deferred.size()) spare.resize(deferred.size());
	assert(ic->size() == kept.size());
	nHeldBack += (long)out.size();
	nDeferred = (long)deferred.size();

	// 3. the container's order: as made (above), or by the bodies' ids
	if (sortInteractions)
		std::sort(kept.begin(), kept.end(), [](const shared_ptr<Interaction>& a, const shared_ptr<Interaction>& b) {
			return a->getId1() < b->getId1() || (a->getId1() == b->getId1() && a->getId2() < b->getId2());
		});
	if (!out.empty() || sortInteractions)
		for (size_t k = 0; k < kept.size(); ++k) {
			(*ic)[k]         = kept[k];
			(*ic)[k]->linIx = (int)k;
		}
}

} // namespace yade
