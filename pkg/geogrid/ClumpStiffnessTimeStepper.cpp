#include "ClumpStiffnessTimeStepper.hpp"

#include <core/Clump.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/NormShearPhys.hpp>
#include <pkg/dem/DemXDofGeom.hpp>
#include <pkg/dem/FrictPhys.hpp>

#include <cmath>
#include <stdexcept>

#ifdef YADE_MPI
#include <mpi.h>
#endif

namespace yade {

YADE_PLUGIN((ClumpStiffnessTimeStepper));

Real ClumpStiffnessTimeStepper::clumpRotationStep()
{
	namespace rot     = geogrid::rotation;
	auto&       bodies = *scene->bodies;
	stiffness.assign(bodies.size(), rot::Mat3::Zero());
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const auto* phys = dynamic_cast<const NormShearPhys*>(I->phys.get());
		const auto* geom = dynamic_cast<const GenericSpheresContact*>(I->geom.get());
		if (!phys || !geom || phys->normalForce.squaredNorm() == 0) continue; // as YADE's stepper counts contacts
		const auto* moments = dynamic_cast<const RotStiffFrictPhys*>(phys);
		const rot::Vec3 n   = geom->normal.cast<double>();
		for (const Body::id_t id : { I->getId1(), I->getId2() }) {
			const Body* b = bodies[id].get();
			if (!b || !b->isClumpMember()) continue;
			const Body* c = bodies[b->clumpId].get();
			if (!c || !c->isDynamic()) continue;
			const rot::Vec3 d = (geom->contactPoint - c->state->pos).cast<double>();
			stiffness[b->clumpId] += rot::contactStiffness(d, n, double(phys->kn), double(phys->ks));
			if (moments) stiffness[b->clumpId] += rot::momentStiffness(n, double(moments->ktw), double(moments->kr));
		}
	}
	Real best     = 0;
	limitingClump = -1;
	for (const auto& c : bodies) {
		if (!c || !c->isClump() || !c->isDynamic()) continue;
		const rot::Mat3& K = stiffness[c->getId()];
		if (K.isZero(0)) continue;
		const Real w2 = rot::largestOmega2(K, c->state->inertia.cast<double>(), c->state->ori.toRotationMatrix().cast<double>());
		if (!(w2 > 0)) continue;
		const Real dt = 1.41044 * timestepSafetyCoefficient / std::sqrt(w2); // YADE's stepper's convention
		if (limitingClump < 0 || dt < best) {
			best          = dt;
			limitingClump = c->getId();
		}
	}
	return best;
}

void ClumpStiffnessTimeStepper::computeTimeStep(Scene* s)
{
	if (densityScaling || viscEl)
		throw std::runtime_error("ClumpStiffnessTimeStepper: densityScaling = " + std::to_string(densityScaling) + ", viscEl = "
		                         + std::to_string(viscEl) + " are not supported: expected both False (use GlobalStiffnessTimeStepper)");
	GlobalStiffnessTimeStepper::computeTimeStep(s);
	clumpRotationDt = clumpRotationStep();
	clumpLimited    = limitingClump >= 0 && clumpRotationDt < scene->dt;
	if (clumpLimited) {
		scene->dt  = clumpRotationDt;
		previousDt = clumpRotationDt;
	}
#ifdef YADE_MPI
	if (parallelMode) { // every subdomain at the smallest step, as YADE's stepper does
		double mine = double(scene->dt), all = mine;
		MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_MIN, scene->getComm());
		scene->dt = Real(all);
	}
#endif
}

} // namespace yade
