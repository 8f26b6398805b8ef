#include "PrefetchingInteractionLoop.hpp"
#include "BodyAccess.hpp"

#include <core/Scene.hpp>

#include <algorithm>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((PrefetchingInteractionLoop));

std::string PrefetchingInteractionLoop::unsupported() const
{
	if (!callbacks.empty()) return "callbacks";
	if (loopOnSortedInteractions) return "loopOnSortedInteractions";
	if (scene->isPeriodic) return "a periodic cell";
	// colliders that leave the erasure of unseen interactions to the loop (InsertionSortCollider does not)
	if (scene->interactions->iterColliderLastRun >= 0 && scene->interactions->iterColliderLastRun == scene->iter)
		return "a collider's unseen interactions";
	return "";
}

namespace {
	// the loop's errors, out of its way
	[[noreturn]] __attribute__((noinline, cold)) void noPhysFunctor(const Body& b1, const Body& b2)
	{
		throw std::runtime_error(
		        "Undefined or ambiguous IPhys dispatch for types " + b1.material->getClassName() + " and " + b2.material->getClassName() + ".");
	}

	[[noreturn]] __attribute__((noinline, cold)) void noLawFunctor(const Interaction& I)
	{
		throw std::runtime_error(
		        "PrefetchingInteractionLoop: none of the Law2 functors can handle interaction #" + std::to_string(I.getId1()) + "+"
		        + std::to_string(I.getId2()) + " (geom " + I.geom->getClassName() + ", phys " + I.phys->getClassName() + ")");
	}

	// the memory one interaction's visit reads first, in two stages (the second reads only
	// what the first asked for); the states and shapes, asked for in a third stage, measured
	// 4 % slower on the quick TG3 scene
	inline void prefetchInteraction(const shared_ptr<Interaction>& I) { __builtin_prefetch(I.get()); }

	inline void prefetchBodies(const shared_ptr<Interaction>& I, Scene* scene)
	{
		__builtin_prefetch(geogrid_access::body(scene, I->getId1()).get());
		__builtin_prefetch(geogrid_access::body(scene, I->getId2()).get());
		__builtin_prefetch(I->geom.get(), 1);
		__builtin_prefetch(I->phys.get(), 1);
	}
}

void PrefetchingInteractionLoop::action()
{
	if (!unsupported().empty()) {
		InteractionLoop::action();
		return;
	}
	// from here on, InteractionLoop::action() with its branches for the cases above left out
	// and the prefetching added; the functors are called as there
	lawDispatcher->scene  = scene;
	physDispatcher->scene = scene;
	geomDispatcher->scene = scene;
	geomDispatcher->updateScenePtr();
	physDispatcher->updateScenePtr();
	lawDispatcher->updateScenePtr();
#ifdef YADE_MPI
	const Body::id_t& subDIdx = scene->subdomain;
#endif
	const long                             size         = scene->interactions->size();
	const InteractionContainer&            interactions = *scene->interactions;
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(guided) num_threads(ompThreads > 0 ? std::min(ompThreads, omp_get_max_threads()) : omp_get_max_threads())
#endif
	for (long i = 0; i < size; i++) {
		// (a thread's chunk of the guided schedule is a run of consecutive interactions: the
		// interactions ahead are, but for the chunk's last few, this thread's next ones)
		if (i + 3 * stride < size) prefetchInteraction(interactions[i + 3 * stride]);
		if (i + 2 * stride < size) prefetchBodies(interactions[i + 2 * stride], scene);

		const shared_ptr<Interaction>& I   = interactions[i];
		const shared_ptr<Body>&        b1_ = geogrid_access::body(scene, I->getId1());
		const shared_ptr<Body>&        b2_ = geogrid_access::body(scene, I->getId2());
		if (!b1_ || !b2_) {
			scene->interactions->requestErase(I);
			continue;
		}
#ifdef YADE_MPI
		if (subDIdx != b1_->subdomain and subDIdx != b2_->subdomain) {
			scene->interactions->requestErase(I->getId1(), I->getId2());
			continue;
		}
#endif
		if (b1_->isClump() || b2_->isClump()) continue;
		if (!I->functorCache.geomExists) continue;
		if (!b1_->shape || !b2_->shape) continue;
		bool swap = false;
		if (!I->functorCache.geom) {
			I->functorCache.geom = geomDispatcher->getFunctor2D(b1_->shape, b2_->shape, swap);
			if (!I->functorCache.geom) {
				I->functorCache.geomExists = false;
				continue;
			}
		}
		if (swap) I->swapOrder();
		const shared_ptr<Body>& b1 = swap ? b2_ : b1_;
		const shared_ptr<Body>& b2 = swap ? b1_ : b2_;

		const bool wasReal     = I->isReal();
		const bool geomCreated = I->functorCache.geom->go(b1->shape, b2->shape, *b1->state, *b2->state, Vector3r::Zero(), /*force*/ false, I);
		if (!geomCreated) {
			if (wasReal) {
				LOG_WARN("IGeomFunctor returned false on existing interaction!");
				scene->interactions->requestErase(I);
			}
			continue;
		}
		if (!I->functorCache.phys) I->functorCache.phys = physDispatcher->getFunctor2D(b1->material, b2->material, swap);
		if (!I->functorCache.phys) noPhysFunctor(*b1, *b2);
		I->functorCache.phys->go(b1->material, b2->material, I);
		if (!wasReal) I->iterMadeReal = scene->iter;
		if (!I->functorCache.constLaw) {
			I->functorCache.constLaw = lawDispatcher->getFunctor2D(I->geom, I->phys, swap);
			if (!I->functorCache.constLaw) noLawFunctor(*I);
		}
		if (!I->functorCache.constLaw->go(I->geom, I->phys, I.get())) scene->interactions->requestErase(I);
	}
	fastSteps++;
}

} // namespace yade
