// Constant-normal-stress servo for a loading plate (e.g. the top plate of a direct shear box).
#pragma once

#include <core/PartialEngine.hpp>

#include <limits>

namespace yade {

class NormalStressServo : public PartialEngine {
public:
	virtual ~NormalStressServo() = default;
	void action() override;
	void postLoad(NormalStressServo&);

private:
	void checkPlate();
	Real plateForceAlongPush(); // force the sample exerts on the plate, against the push [N]
	Real overRanks(Real local); // the sum over the MPI ranks with parallelMode, else `local`
	Real sumContactStiffness();

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(NormalStressServo, PartialEngine,
		"Holds a constant normal stress on a loading plate made of the bodies :yref:`ids<PartialEngine.ids>` by setting their "
		"velocity every step with the servo form of PFC: v = G (σ_target − σ_measured), G = α·A / (Σkn·Δt), where Σkn is the "
		"sum of the normal stiffnesses of the plate's current contacts (any law whose physics is a NormPhys), refreshed every "
		":yref:`stiffnessInterval<NormalStressServo.stiffnessInterval>` steps and smoothed over "
		":yref:`stiffnessMemory<NormalStressServo.stiffnessMemory>` updates, and α = :yref:`gain<NormalStressServo.gain>`. "
		"The speed is capped by :yref:`maxVelocity<NormalStressServo.maxVelocity>`. Without contact the plate approaches at the "
		"cap, except with stiffnessMemory > 1 after it has touched the sample: it then keeps its last Σkn, and comes back at the "
		"speed at which its old contacts, closing at once, would raise the stress by α of the error in one step. Place it after InteractionLoop and before NewtonIntegrator. The plate bodies must have their translations "
		"blocked (blockedDOFs containing 'xyz'): the servo prescribes their velocity. Stresses are compression-positive.",
		((Real, targetStress, std::numeric_limits<Real>::quiet_NaN(), Attr::triggerPostLoad, "Target normal stress σ_target [Pa], > 0 (compression). Required."))
		((Real, area, std::numeric_limits<Real>::quiet_NaN(), Attr::triggerPostLoad, "Area A over which the plate force is averaged [m²], > 0. Required."))
		((Vector3r, axis, Vector3r(0, 0, -1), Attr::triggerPostLoad, "Direction in which the plate pushes on the sample (normalised when set) [-]. Default (0, 0, −1): plate above the sample, pressing down."))
		((Real, gain, 0.5, Attr::triggerPostLoad, "Gain factor α in (0, 1] [-]: the fraction of the stress error corrected per step in the quasi-static limit. Default 0.5."))
		((Real, maxVelocity, 0.01, Attr::triggerPostLoad, "Cap of the plate speed [m/s]. Default 0.01 m/s."))
		((int, stiffnessInterval, 10, Attr::triggerPostLoad, "Steps between updates of Σkn [-] (≥ 1). Default 10."))
		((Real, stiffnessMemory, 1, Attr::triggerPostLoad, "Σkn used in the gain is a running mean over about this many updates [-] (≥ 1), following any increase at once (a stiffer plate never gets a too-large gain) and decreases gradually: with few plate contacts the instantaneous Σkn fluctuates with the contact forces, and a gain that follows it biases the mean stress upwards. 1 (default): instantaneous Σkn, as in PFC."))
		((Real, integralSteps, 0, Attr::triggerPostLoad, "Integral part: v = G (e + S/N) with e = σ_target − σ_measured, S the sum of e over past steps and N = integralSteps [-] (≥ 0). 0 (default): none, PFC's proportional form, which lags by e = v/G while the sample deforms at plate speed v. S accumulates only while the plate touches the sample, the error is within :yref:`integralWindow<NormalStressServo.integralWindow>` of the target and the speed is not capped (no wind-up); S is reset to 0 whenever the plate has no contact (a lag learnt on a sample the plate has left would otherwise carry it away for good)."))
		((Real, integralWindow, 0.1, Attr::triggerPostLoad, "Errors within this fraction of the target feed the integral part [-] (> 0). Default 0.1. A sample sheared so fast that the proportional lag exceeds it needs a wider window (the shear box uses 10 while shearing)."))
		((Real, errorSum, 0, Attr::readonly, "Sum S of the stress errors of past steps [Pa] (integral part)."))
		((Real, measuredStress, 0, Attr::readonly, "Normal stress the sample exerts on the plate in the last step [Pa], compression positive."))
		((Real, contactStiffness, 0, Attr::readonly, "Σkn used in the gain [N/m] (see stiffnessMemory)."))
		((bool, touching, false, Attr::readonly, "Whether the plate had any contact at the last Σkn update."))
		((Real, velocity, 0, Attr::readonly, "Plate speed set in the last step along :yref:`axis<NormalStressServo.axis>` [m/s] (positive: towards the sample)."))
		((Real, displacement, 0, Attr::readonly, "Plate displacement since the servo's first step along :yref:`axis<NormalStressServo.axis>` [m] (positive: towards the sample, i.e. compression; negative: the sample dilates)."))
		((Vector3r, startPosition, Vector3r(std::numeric_limits<Real>::quiet_NaN(), 0, 0), Attr::readonly, "Position of the first plate body at the servo's first step [m]."))
		((bool, parallelMode, false, , "Under yade.mpy (a YADE built with MPI): the plate's force and Σkn are the sums over the ranks (MPI_Allreduce), each rank holding the contacts of its own subdomain's bodies with the plate; every rank runs the servo at the same step. The plate lives on the master (subdomain 0), and yade.mpy sends it to the workers only with ``mpy.MASTER_UPDATE_STATES = True``. True without MPI is an error at the first step. Default False."))
		((long, stiffnessIter, -1, (Attr::readonly | Attr::noSave), "Iteration of the last Σkn update."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(NormalStressServo);

} // namespace yade
