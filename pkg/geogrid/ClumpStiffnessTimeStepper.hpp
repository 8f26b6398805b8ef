// YADE's GlobalStiffnessTimeStepper with each clump's rotation counted about the clump's centre
// (kernels/ClumpRotation.hpp) instead of about its members' centres.
#pragma once

#include <pkg/dem/GlobalStiffnessTimeStepper.hpp>

#include "kernels/ClumpRotation.hpp"

#include <vector>

namespace yade {

class ClumpStiffnessTimeStepper : public GlobalStiffnessTimeStepper {
public:
	virtual ~ClumpStiffnessTimeStepper() = default;
	void computeTimeStep(Scene*) override;

private:
	std::vector<geogrid::rotation::Mat3> stiffness; // per clump id: rotational stiffness about its centre, global frame
	Real                                 clumpRotationStep();

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(ClumpStiffnessTimeStepper, GlobalStiffnessTimeStepper,
		"A :yref:`GlobalStiffnessTimeStepper` that also bounds the time step by each clump's rotation about its own centre "
		"of mass. YADE's stepper sums a clump's rotational stiffness from its members' contacts about each member's centre "
		"(ks·r² per contact), where a contact's normal spring has no lever arm; about the clump's centre the same springs act "
		"at their lever arms d (contact point minus the clump's centre), and for elongated clumps the rotation is several "
		"times stiffer than YADE's estimate, so that its step may be beyond the stable one. Here every real contact that "
		"carries a normal force (as YADE's stepper counts them) and touches a clump member adds "
		"[d]×ᵀ (kn n nᵀ + ks (1 − n nᵀ)) [d]× (plus its moment springs, for a :yref:`RotStiffFrictPhys`) to its clump's "
		"rotational stiffness K; the clump's step is √2 · :yref:`timestepSafetyCoefficient<GlobalStiffnessTimeStepper.timestepSafetyCoefficient>` / ω "
		"with ω² the largest eigenvalue of J^-½ Rᵀ K R J^-½ (J its principal inertia, R its orientation), the convention of "
		"YADE's stepper. The step is YADE's stepper's (translation, rotation of standalone bodies, maxDt, the 5 % growth "
		"limit) or the smallest clump's, whichever is shorter. densityScaling and viscEl are not supported (an error at the "
		"first computation).",
		((Real, clumpRotationDt, 0, Attr::readonly, "The smallest clump rotation step of the last computation, with the safety factor [s] (0 without a clump in contact)."))
		((int, limitingClump, -1, Attr::readonly, "Id of the clump that gave clumpRotationDt (-1: none) [-]."))
		((bool, clumpLimited, false, Attr::readonly, "Whether the last step was set by a clump's rotation (shorter than YADE's stepper's) [-]."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ClumpStiffnessTimeStepper);

} // namespace yade
