#include "Ig2_Sphere_Sphere_ScGeomNoIncrement.hpp"

#include <core/Interaction.hpp>
#include <pkg/dem/ScGeom.hpp>

namespace yade {

YADE_PLUGIN((Ig2_Sphere_Sphere_ScGeomNoIncrement));

bool Ig2_Sphere_Sphere_ScGeomNoIncrement::go(
        const shared_ptr<Shape>&       cm1,
        const shared_ptr<Shape>&       cm2,
        const State&                   state1,
        const State&                   state2,
        const Vector3r&                shift2,
        const bool&                    force,
        const shared_ptr<Interaction>& c)
{
	const Sphere *s1 = static_cast<Sphere*>(cm1.get()), *s2 = static_cast<Sphere*>(cm2.get());
	Vector3r      normal = (state2.se3.position + shift2) - state1.se3.position;
	if (!c->isReal() && !force) { // a potential pair: only whether it touches
		const Real reach = interactionDetectionFactor * (s1->radius + s2->radius);
		if (reach * reach - normal.squaredNorm() < 0) return false;
	}
	ScGeom* g;
	if (c->geom) g = static_cast<ScGeom*>(c->geom.get());
	else {
		auto scm = shared_ptr<ScGeom>(new ScGeom());
		c->geom  = scm;
		g        = scm.get();
	}
	// the same expressions as Ig2_Sphere_Sphere_ScGeom::go, in the same order
	const Real norm = normal.norm();
	normal /= norm;
	const Real penetrationDepth = s1->radius + s2->radius - norm;
	g->contactPoint             = state1.se3.position + (s1->radius - 0.5 * penetrationDepth) * normal;
	g->penetrationDepth         = penetrationDepth;
	g->radius1                  = s1->radius;
	g->radius2                  = s2->radius;
	g->normal                   = normal;
	return true;
}

} // namespace yade
