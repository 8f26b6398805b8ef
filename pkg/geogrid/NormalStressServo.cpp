#include "NormalStressServo.hpp"
#include "kernels/ServoKernel.hpp"

#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/NormShearPhys.hpp>

#ifdef YADE_MPI
#include <mpi.h>
#endif

namespace yade {

YADE_PLUGIN((NormalStressServo));

namespace {
	geogrid::servo::Settings settingsOf(const NormalStressServo& s)
	{
		return geogrid::servo::Settings { s.targetStress, s.area, s.gain, s.maxVelocity };
	}
} // namespace

void NormalStressServo::postLoad(NormalStressServo&)
{
	// Only values already given are checked here (a servo may be set up attribute by
	// attribute); the full check runs before the first step.
	auto s = settingsOf(*this);
	if (std::isnan(s.targetStress)) s.targetStress = 1;
	if (std::isnan(s.area)) s.area = 1;
	geogrid::servo::checkSettings(s, "NormalStressServo");
	if (stiffnessInterval < 1) geogrid::rejectValue("NormalStressServo", "stiffnessInterval", stiffnessInterval, "an integer >= 1");
	if (!(integralSteps >= 0)) geogrid::rejectValue("NormalStressServo", "integralSteps", integralSteps, "a value >= 0 (0: no integral part)");
	if (!(integralWindow > 0)) geogrid::rejectValue("NormalStressServo", "integralWindow", integralWindow, "a fraction of the target > 0");
	if (!(stiffnessMemory >= 1)) geogrid::rejectValue("NormalStressServo", "stiffnessMemory", stiffnessMemory, "a value >= 1");
	if (!(axis.norm() > 0)) geogrid::rejectValue("NormalStressServo", "axis.norm()", axis.norm(), "a non-zero direction");
	axis.normalize();
}

void NormalStressServo::checkPlate()
{
	geogrid::servo::checkSettings(settingsOf(*this), "NormalStressServo");
	if (ids.empty()) throw std::invalid_argument("NormalStressServo.ids is empty: expected the ids of the plate bodies");
	for (int id : ids) {
		if (id < 0 || id >= (int)scene->bodies->size() || !Body::byId(id, scene))
			throw std::invalid_argument("NormalStressServo.ids contains " + std::to_string(id) + ", which is not a body of the scene");
		const unsigned dofs = Body::byId(id, scene)->state->blockedDOFs;
		if ((dofs & State::DOF_XYZ) != State::DOF_XYZ)
			throw std::invalid_argument(
			        "NormalStressServo: plate body #" + std::to_string(id)
			        + " must have its translations blocked (blockedDOFs containing 'xyz'): the servo prescribes its velocity");
	}
}

Real NormalStressServo::plateForceAlongPush()
{
	Vector3r f = Vector3r::Zero();
	for (int id : ids)
		f += scene->forces.getForce(id);
	return -f.dot(axis);
}

Real NormalStressServo::sumContactStiffness()
{
	Real k = 0;
	for (int id : ids) {
		for (const auto& mi : Body::byId(id, scene)->intrs) {
			const shared_ptr<Interaction>& I = mi.second;
			if (!I->isReal()) continue;
			if (const auto* p = dynamic_cast<const NormPhys*>(I->phys.get())) k += p->kn;
		}
	}
	return k;
}

Real NormalStressServo::overRanks(Real local)
{
	if (!parallelMode) return local;
#ifdef YADE_MPI
	double mine = static_cast<double>(local), all = 0;
	MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, scene->getComm());
	return static_cast<Real>(all);
#else
	geogrid::rejectParallelModeWithoutMpi("NormalStressServo");
#endif
}

void NormalStressServo::action()
{
	if (std::isnan(startPosition[0])) {
		checkPlate();
		startPosition = Body::byId(ids[0], scene)->state->pos;
	}
	scene->forces.sync();
	measuredStress = overRanks(plateForceAlongPush()) / area;
	if (stiffnessIter < 0 || scene->iter - stiffnessIter >= stiffnessInterval) {
		const Real now   = overRanks(sumContactStiffness());
		touching         = now > 0;
		contactStiffness = geogrid::servo::smoothedStiffness(contactStiffness, now, stiffnessMemory);
		stiffnessIter    = scene->iter;
	}
	velocity = geogrid::servo::plateSpeedPI(measuredStress, targetStress, gain, area, contactStiffness, scene->dt, maxVelocity, integralSteps, touching, errorSum, integralWindow);
	for (int id : ids)
		Body::byId(id, scene)->state->vel = velocity * axis;
	displacement = (Body::byId(ids[0], scene)->state->pos - startPosition).dot(axis);
}

} // namespace yade
