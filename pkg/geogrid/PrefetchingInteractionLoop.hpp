// YADE's InteractionLoop, asking for each interaction's memory (the interaction, its bodies,
// their states, its geometry and physics) a few interactions before it is visited.
#pragma once

#include <core/InteractionLoop.hpp>

#include <string>

namespace yade {

class PrefetchingInteractionLoop : public InteractionLoop {
public:
	virtual ~PrefetchingInteractionLoop() = default;
	void action() override;

private:
	// interactions between two prefetch stages (see action())
	static constexpr long stride = 4; // the interaction 3 strides ahead, its bodies 2 (8 measured alike on the quick TG3 scene)
	// why this loop cannot run this step (empty: it can)
	std::string unsupported() const;

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(PrefetchingInteractionLoop, InteractionLoop,
		"YADE's :yref:`InteractionLoop` (the same functors, constructed the same way, the same attributes), which asks for "
		"the memory of the interactions it is about to visit before it visits them. The loop visits the interaction "
		"container in its order, but what each interaction points to (the Interaction object, its two bodies and their "
		"states, its geometry and physics) lies scattered in memory, and the loop waits for each load: on a grid's scene "
		"most of InteractionLoop's own time is spent on the loads of the interaction and of its two bodies. This engine "
		"asks for the interaction 12 interactions ahead and for its bodies, geometry and physics 8 ahead, so that the "
		"loads overlap the functors' arithmetic. Prefetching is a hint to the processor: the functors are called for the same interactions, in the "
		"same order, with the same arguments, and every force is InteractionLoop's to the last bit. Steps it does not "
		"cover are left to InteractionLoop itself: :yref:`callbacks<InteractionLoop.callbacks>`, "
		":yref:`loopOnSortedInteractions<InteractionLoop.loopOnSortedInteractions>`, a periodic cell, and a step "
		"after a run of a collider that leaves the removal of unseen interactions to the loop "
		"(:yref:`fastSteps<PrefetchingInteractionLoop.fastSteps>` counts the steps it took itself).",
		((long, fastSteps, 0, Attr::readonly, "Steps run by this engine's loop (the others by InteractionLoop's own) [-]."))
		,
		/* ctor */,
		/* py */
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(PrefetchingInteractionLoop);

} // namespace yade
