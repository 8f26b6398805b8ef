// Exact mass properties for clumps of overlapping spheres: YADE's Clump::updateProperties
// either sums the members (double counting overlaps) or integrates on a coarse grid; this
// helper sets the clump's centre of mass, principal frame, mass and principal inertia to
// values computed elsewhere (yade_geogrid.geometry.clumps integrates the union of spheres) and
// re-expresses the members' local positions and orientations in that frame.
#pragma once

#include <lib/serialization/Serializable.hpp>

namespace yade {

class ClumpInertia : public Serializable {
public:
	virtual ~ClumpInertia() = default;
	static void set(long clumpId, const Vector3r& centroid, const Quaternionr& orientation, Real mass, const Vector3r& inertia);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ClumpInertia, Serializable,
		"Sets a clump's mass properties to given values without moving its members: "
		"``ClumpInertia.set(clumpId, centroid, orientation, mass, inertia)`` with the centre of mass [m], the orientation of "
		"the principal frame (Quaternion), the mass [kg] (> 0) and the principal moments of inertia [kg·m²] (> 0) in that frame. "
		"The members' positions and orientations relative to the clump are recomputed from their current global ones. "
		"Use it right after ``O.bodies.appendClumped(..., discretization=0)``, before the clump has moved.",
		/*attrs*/,
		/*ctor*/,
		.def("set", &ClumpInertia::set, (boost::python::arg("clumpId"), boost::python::arg("centroid"), boost::python::arg("orientation"),
		                                 boost::python::arg("mass"), boost::python::arg("inertia")),
		     "Set the clump's centre of mass [m], principal frame, mass [kg] and principal inertia [kg·m²] (see the class doc).")
		.staticmethod("set")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ClumpInertia);

} // namespace yade
