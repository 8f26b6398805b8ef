// Sphere-sphere contact geometry for laws that read only the normal, the contact point, the
// overlap and the radii (the parallel-bond law): YADE's Ig2_Sphere_Sphere_ScGeom without the
// shear increment and the frame-rotation data that ScGeom::precompute adds every step.
#pragma once

#include <pkg/dem/Ig2_Sphere_Sphere_ScGeom.hpp>

namespace yade {

class Ig2_Sphere_Sphere_ScGeomNoIncrement : public Ig2_Sphere_Sphere_ScGeom {
public:
	bool go(const shared_ptr<Shape>&       cm1,
	        const shared_ptr<Shape>&       cm2,
	        const State&                   state1,
	        const State&                   state2,
	        const Vector3r&                shift2,
	        const bool&                    force,
	        const shared_ptr<Interaction>& c) override;
	// goReverse is the base class's: it calls go (this one) with the bodies swapped
	// clang-format off
	YADE_CLASS_BASE_DOC(Ig2_Sphere_Sphere_ScGeomNoIncrement, Ig2_Sphere_Sphere_ScGeom,
		"The :yref:`ScGeom` of two :yref:`Spheres<Sphere>` as :yref:`Ig2_Sphere_Sphere_ScGeom` makes it - normal, contact point, "
		"penetration depth and radii, the same values to the last bit - without what ScGeom::precompute adds every step for the "
		"laws that take their shear from the geometry: :yref:`shearInc<ScGeom.shearInc>` stays zero and the frame-rotation data "
		"used by ScGeom::rotate are not kept. For laws that read the normal, point, overlap and radii only, such as "
		":yref:`Law2_ScGeom6D_ParallelBondPhys_ParallelBond` (which takes its shear from the bodies' motion); a law that calls "
		"ScGeom::shearIncrement or ScGeom::rotate (Cundall-Strack and most of YADE's) needs :yref:`Ig2_Sphere_Sphere_ScGeom`. "
		":yref:`interactionDetectionFactor<Ig2_Sphere_Sphere_ScGeom.interactionDetectionFactor>` acts as there.");
	// clang-format on
	FUNCTOR2D(Sphere, Sphere);
	DEFINE_FUNCTOR_ORDER_2D(Sphere, Sphere);
};
REGISTER_SERIALIZABLE(Ig2_Sphere_Sphere_ScGeomNoIncrement);

} // namespace yade
