// Keeps the weight of mass-scaled bodies true: NewtonIntegrator's gravity pulls every body by
// its (scaled) mass; this engine adds (trueMass - mass) x gravity to each listed body.
#pragma once

#include <core/PartialEngine.hpp>

#include <vector>

namespace yade {

class TrueWeight : public PartialEngine {
public:
	virtual ~TrueWeight() = default;
	void action() override;
	void postLoad(TrueWeight&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(TrueWeight, PartialEngine,
		"Keeps the weight of mass-scaled bodies at its true value. Mass scaling raises a body's mass (and inertia) above its "
		"true value to lengthen the critical time step; :yref:`NewtonIntegrator.gravity` then pulls it by the scaled mass. For "
		"each body of :yref:`ids<PartialEngine.ids>` this engine adds the force (m_true − m)·g, with m the body's current "
		":yref:`mass<State.mass>`, m_true the matching entry of :yref:`trueMasses<TrueWeight.trueMasses>` and g "
		":yref:`gravity<TrueWeight.gravity>`, so that the weight is m_true·g while the inertia is m. A clump is listed by its "
		"own id. Place it after the InteractionLoop and before NewtonIntegrator.",
		((std::vector<Real>, trueMasses, , Attr::triggerPostLoad, "True mass of each body of ids, in the same order [kg] (> 0)."))
		((Vector3r, gravity, Vector3r::Zero(), , "Gravitational acceleration NewtonIntegrator applies [m/s²] (the package copies NewtonIntegrator.gravity)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(TrueWeight);

} // namespace yade
