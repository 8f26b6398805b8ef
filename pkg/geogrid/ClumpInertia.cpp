#include "ClumpInertia.hpp"
#include "kernels/Checks.hpp"

#include <core/Clump.hpp>
#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>

namespace yade {

YADE_PLUGIN((ClumpInertia));

void ClumpInertia::set(long clumpId, const Vector3r& centroid, const Quaternionr& orientation, Real mass, const Vector3r& inertia)
{
	const auto scene = Omega::instance().getScene();
	if (clumpId < 0 || clumpId >= (long)scene->bodies->size() || !(*scene->bodies)[clumpId])
		geogrid::rejectValue("ClumpInertia.set", "clumpId", double(clumpId), "the id of a body of the scene");
	const shared_ptr<Body>& b = (*scene->bodies)[clumpId];
	if (!b->isClump()) geogrid::rejectValue("ClumpInertia.set", "clumpId", double(clumpId), "the id of a clump (this body is not one)");
	if (!(mass > 0)) geogrid::rejectValue("ClumpInertia.set", "mass", mass, "a mass > 0 [kg]");
	for (int i = 0; i < 3; ++i)
		if (!(inertia[i] > 0)) geogrid::rejectValue("ClumpInertia.set", "inertia[" + std::to_string(i) + "]", inertia[i], "a principal moment > 0 [kg m^2]");
	const Quaternionr q = orientation.normalized();
	State&            s = *b->state;
	s.pos               = centroid;
	s.ori               = q;
	s.mass              = mass;
	s.inertia           = inertia;
	auto clump          = YADE_PTR_CAST<Clump>(b->shape);
	for (auto& m : clump->members) {
		const State& ms      = *(*scene->bodies)[m.first]->state;
		m.second.position    = q.conjugate() * (ms.pos - centroid);
		m.second.orientation = q.conjugate() * ms.ori;
	}
}

} // namespace yade
