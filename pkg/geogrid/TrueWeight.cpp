#include "TrueWeight.hpp"
#include "BodyAccess.hpp"
#include "kernels/Checks.hpp"

#include <core/Scene.hpp>

namespace yade {

YADE_PLUGIN((TrueWeight));

void TrueWeight::postLoad(TrueWeight&)
{
	for (size_t k = 0; k < trueMasses.size(); ++k)
		if (!(trueMasses[k] > 0)) geogrid::rejectValue("TrueWeight", "trueMasses[" + std::to_string(k) + "]", trueMasses[k], "a mass > 0 [kg]");
}

void TrueWeight::action()
{
	if (trueMasses.size() != ids.size())
		throw std::invalid_argument(
		        "TrueWeight: " + std::to_string(trueMasses.size()) + " trueMasses for " + std::to_string(ids.size())
		        + " ids: expected one true mass per body");
	const long n = (long)ids.size();
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long k = 0; k < n; ++k) {
		const shared_ptr<Body>& b = geogrid_access::body(scene, ids[k]);
		if (!b) continue;
		scene->forces.addForce(ids[k], (trueMasses[k] - b->state->mass) * gravity);
	}
}

} // namespace yade
