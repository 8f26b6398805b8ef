#include "ClumpNewtonIntegrator.hpp"
#include "kernels/RigidMotion.hpp"

#include <core/Clump.hpp>
#include <core/Dispatching.hpp>
#include <core/Scene.hpp>
#include <pkg/common/InsertionSortCollider.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace yade {

YADE_PLUGIN((ClumpNewtonIntegrator));

std::string ClumpNewtonIntegrator::unsupported() const
{
	if (scene->isPeriodic) return "a periodic cell";
	if (scene->trackEnergy) return "energy tracking";
	if (mask > 0) return "mask";
	if (densityScaling) return "density scaling";
	if (!exactAsphericalRot) return "exactAsphericalRot off";
	if (rotAlgorithm != RotAlgorithm::delValle2023) return "another rotAlgorithm";
#ifdef YADE_MPI
	if (scene->bodies->useRedirection) return "a distributed or sparse body container";
#endif
#ifdef YADE_BODY_CALLBACK
	if (!callbacks.empty()) return "body callbacks";
#endif
	return "";
}

bool ClumpNewtonIntegrator::listsValid()
{
	const BodyContainer& bodies = *scene->bodies;
	if (bodies.size() != seen.size()) return false;
	for (size_t i = 0; i < seen.size(); i++)
		if (bodies[i].get() != seen[i]) return false;
	// the bodies are those of the lists, so alive: their shapes can be read
	for (const Mover& mv : movers)
		if (mv.clump && (mv.body->shape.get() != mv.clump || (int)mv.clump->members.size() != mv.count)) return false;
	return true;
}

void ClumpNewtonIntegrator::makeLists()
{
	movers.clear();
	members.clear();
	seen.clear();
	workEnd.clear();
	const BodyContainer& bodies = *scene->bodies;
	seen.reserve(bodies.size());
	for (size_t i = 0; i < bodies.size(); i++) {
		Body* b = bodies[i].get();
		seen.push_back(b);
		if (!b || b->isClumpMember()) continue; // members move with their clump
		Mover mv;
		mv.body  = b;
		mv.clump = nullptr;
		if (b->isClump()) {
			mv.clump = dynamic_cast<Clump*>(b->shape.get());
			if (!mv.clump)
				throw std::runtime_error(
				        "ClumpNewtonIntegrator: body #" + std::to_string(b->id) + " is a clump (clumpId = its id) without a Clump shape");
			mv.first = (int)members.size();
			for (const auto& mm : mv.clump->members) { // in the map's order, the order of NewtonIntegrator's sums
				const shared_ptr<Body>& m = Body::byId(mm.first, scene);
				if (!m)
					throw std::runtime_error(
					        "ClumpNewtonIntegrator: clump #" + std::to_string(b->id) + " lists member #" + std::to_string(mm.first)
					        + ", which is not in O.bodies");
				members.push_back(Member { m.get(), &mm.second });
			}
			mv.count = (int)members.size() - mv.first;
		}
		movers.push_back(mv);
		// a clump's gathering of forces, its rotation and its members' motion, against a
		// standalone body's step: about 4 + members standalone steps
		workEnd.push_back((workEnd.empty() ? 0 : workEnd.back()) + (mv.clump ? 4 + mv.count : 1));
	}
	listBuilds++;
	boundsCopied = false;
}

void ClumpNewtonIntegrator::takeWitness()
{
	witness = nullptr;
	for (const Mover& mv : movers) {
		const Body* b = mv.body->bound ? mv.body : nullptr;
		for (int j = mv.first; !b && j < mv.first + mv.count; j++)
			if (members[j].body->bound) b = members[j].body;
		if (b) {
			witness      = b;
			witnessBound = b->bound.get();
			witnessIter  = b->bound->lastUpdateIter;
			return;
		}
	}
}

bool ClumpNewtonIntegrator::witnessUnchanged() const
{
	// the witness is a body of the lists, so alive while they hold (listsValid)
	return witness && witness->bound.get() == witnessBound && witnessBound->lastUpdateIter == witnessIter;
}

bool ClumpNewtonIntegrator::colliderRuns(ColliderRuns& runs) const
{
	runs.clear();
	for (const auto& e : scene->engines) {
		if (const auto* isc = dynamic_cast<const InsertionSortCollider*>(e.get())) runs.emplace_back(isc, isc->numAction);
		else if (dynamic_cast<const Collider*>(e.get()) || dynamic_cast<const BoundDispatcher*>(e.get()))
			return false;
	}
	return true;
}

long ClumpNewtonIntegrator::threadShare(int t, int nThreads) const
{
	if (t <= 0 || movers.empty()) return 0;
	if (t >= nThreads) return (long)movers.size();
	const long target = workEnd.back() * t / nThreads;
	return (long)(std::lower_bound(workEnd.begin(), workEnd.end(), target) - workEnd.begin());
}

void ClumpNewtonIntegrator::prefetchBodies(const Mover& mv) const
{
	__builtin_prefetch(mv.body);
	for (int j = mv.first; j < mv.first + mv.count; j++)
		__builtin_prefetch(members[j].body);
}

void ClumpNewtonIntegrator::prefetchStates(const Mover& mv, bool bounds) const
{
	__builtin_prefetch(mv.body->state.get(), 1);
	for (int j = mv.first; j < mv.first + mv.count; j++) {
		const Body* b = members[j].body;
		__builtin_prefetch(b->state.get(), 1);
		if (bounds && b->bound) __builtin_prefetch(b->bound.get());
		__builtin_prefetch(members[j].rel);
	}
}

Real ClumpNewtonIntegrator::boundTrigger(bool fromCopy, const Body* b, BoundCopy& copy, const Vector3r& pos)
{
	if (!fromCopy) {
		copy.bounded = (bool)b->bound;
		if (copy.bounded) {
			copy.refPos      = b->bound->refPos;
			copy.sweepLength = b->bound->sweepLength;
		}
	}
	return copy.bounded ? geogrid::rigid::colliderTrigger(pos, copy.refPos, copy.sweepLength) : 0;
}

void ClumpNewtonIntegrator::action()
{
	if (!unsupported().empty()) {
		boundsCopied = false; // the bounds may change meanwhile
		NewtonIntegrator::action();
		return;
	}
	if (!listsValid()) makeLists();
	ColliderRuns runs;
	const bool   canCopy = colliderRuns(runs);
	// the copies of the bounds are those the collider's last run left: read them, else read
	// the bounds (and copy them when the collider's runs can be followed)
	const bool fromCopies = canCopy && boundsCopied && runs == boundsTaken && witnessUnchanged();
	if (!fromCopies) boundReads++;
	timingDeltas->start();
	scene->forces.sync();
	timingDeltas->checkpoint("forces sync");
	if (warnNoForceReset && scene->forces.lastReset < scene->iter)
		LOG_WARN(
		        "O.forces last reset in step " << scene->forces.lastReset << ", while the current step is " << scene->iter
		                                       << ". Did you forget to include ForceResetter in O.engines?");
	// as NewtonIntegrator: a velocity gradient set by the user takes effect here (it moves no
	// body outside a periodic cell)
	if (scene->cell->velGradChanged || scene->cell->nextVelGrad != Matrix3r::Zero()) {
		scene->cell->velGrad        = scene->cell->nextVelGrad;
		scene->cell->velGradChanged = 0;
		scene->cell->nextVelGrad    = Matrix3r::Zero();
	}
	namespace rm = geogrid::rigid;
	const Real     dt        = scene->dt;
	const bool     normalize = scene->iter % normalizeEvery == 0;
	ForceContainer& forces   = scene->forces;
	Real            trigger  = 0; // the collider's trigger, see rigid::colliderTrigger
#ifdef YADE_OPENMP
#pragma omp parallel reduction(max : trigger)
#endif
	{
#ifdef YADE_OPENMP
	// each thread takes one run of movers of about equal work (threadShare): clumps and
	// standalone bodies lie in long runs of ids (a grid's spheres, then the grains), which
	// equal counts would share unevenly, and one run each keeps each thread's reads in order
	const long lo = threadShare(omp_get_thread_num(), omp_get_num_threads()), hi = threadShare(omp_get_thread_num() + 1, omp_get_num_threads());
#else
	const long lo = 0, hi = (long)movers.size();
#endif
	for (long k = lo; k < hi; k++) {
		// The bodies are scattered in memory and each step visits them once: ask for those of
		// later movers early (their Body objects two stages ahead, then what they point to),
		// so that their loads overlap this one's arithmetic. Hints only: no effect on results.
		if (k + 2 * prefetchAhead < hi) prefetchBodies(movers[k + 2 * prefetchAhead]);
		if (k + prefetchAhead < hi) prefetchStates(movers[k + prefetchAhead], !fromCopies);
		Mover&           mv = movers[k];
		Body*             b  = mv.body;
		State*            st = b->state.get();
		const Body::id_t  id = b->id;
		if (mv.clump) {
			Vector3r f = Vector3r::Zero(), m = Vector3r::Zero();
			for (int j = mv.first; j < mv.first + mv.count; j++) {
				const Body*     mb = members[j].body;
				const Vector3r& mf = forces.getForce(mb->id);
				const Vector3r& mt = forces.getTorque(mb->id);
				f += mf;
				m += mt + (mb->state->pos - st->pos).cross(mf);
			}
#ifdef YADE_OPENMP
			forces.addTorqueUnsynced(id, m); // only this thread writes this clump's entry
			forces.addForceUnsynced(id, f);
#else
			forces.addTorque(id, m);
			forces.addForce(id, f);
#endif
		}
		const Vector3r f = forces.getForce(id);
		Vector3r       m = forces.getTorque(id);
		const unsigned blocked       = st->blockedDOFs;
		const bool     useAspherical = exactAsphericalRot && b->isAspherical() && (blocked & State::DOF_RXRYRZ) == State::DOF_NONE;
		if (blocked != State::DOF_ALL) {
			// gravity damped with the other forces, or (dampGravity false) added after the damping
			Vector3r a = rm::linearAcceleration(f, st->mass, gravity, blocked, dampGravity);
			if (st->isDamped) rm::dampAcceleration(damping, dt, st->vel, a);
			if (!dampGravity) a += rm::gravityOnFree(gravity, blocked);
			st->vel += dt * a;
			if (!useAspherical) {
				Vector3r aa = rm::angularAcceleration(m, st->inertia, blocked);
				if (st->isDamped) rm::dampAcceleration(damping, dt, st->angVel, aa);
				st->angVel += dt * aa;
			} else {
				for (int i = 0; i < 3; i++)
					if (blocked & State::axisDOF(i, true)) m[i] = 0;
				if (st->isDamped) rm::dampTorque(damping, m, st->angVel);
			}
		}
		st->pos += st->vel * dt;
		if (!useAspherical) rm::rotateSpherical(st->ori, st->angVel, dt);
		else
			rm::rotateAspherical(st->ori, st->angVel, st->angMom, st->inertia, m, dt, normalize);
		trigger = std::max(trigger, boundTrigger(fromCopies, b, mv.bound, st->pos));
		for (int j = mv.first; j < mv.first + mv.count; j++) {
			Body*                  mb  = members[j].body;
			State*                 ms  = mb->state.get();
			const rm::MemberMotion mm  = rm::followClump(st->pos, st->ori, st->vel, st->angVel, members[j].rel->position, members[j].rel->orientation);
			ms->pos                    = mm.pos;
			ms->ori                    = mm.ori;
			ms->vel                    = mm.vel;
			ms->angVel                 = st->angVel;
			trigger = std::max(trigger, boundTrigger(fromCopies, mb, members[j].bound, ms->pos));
		}
	}
	}
	timingDeltas->checkpoint("motion integration");
	maxVelocitySq = trigger;
	boundsCopied  = canCopy;
	boundsTaken.swap(runs);
	if (!fromCopies) takeWitness();
	fastSteps++;
	timingDeltas->checkpoint("sync max vel");
}

} // namespace yade
