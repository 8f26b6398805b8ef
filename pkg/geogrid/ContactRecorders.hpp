// Recorders of contact fabric: the fabric tensor and polar histograms of contact normals
// with their Fourier fit. Both select contacts the same way (ContactRecorder) and append to
// a CSV file at each call; the maths lives in kernels/FabricKernel.hpp.
#pragma once

#include <core/Interaction.hpp>
#include <pkg/common/PeriodicEngines.hpp>

#include <limits>
#include <string>
#include <vector>

namespace yade {

class ContactRecorder : public PeriodicEngine {
public:
	virtual ~ContactRecorder() = default;
	void postLoad(ContactRecorder&);
	// One selected contact: unit normal (body 1 -> body 2), contact point, |normal force| and
	// |normal + shear force| [N].
	struct Sample {
		Vector3r normal, point;
		Real     normalForce, force;
	};
	// Contacts selected by class and region, in the current scene; with parallelMode, this
	// rank's own (ownedHere) gathered with every other rank's, on every rank (collective).
	std::vector<Sample> selectContacts();
	// This rank's contacts (all of them without parallelMode).
	std::vector<Sample> ownContacts();
	// Shear strain from the strain body's displacement (NaN without a strain body).
	Real currentShearStrain();
	// The selection as Python lists: {'normal', 'point', 'normalForce', 'force'}.
	boost::python::dict pySelectedContacts();

protected:
	enum class Classes { grainGrain, grainGrid, all };
	Classes classes() const;
	bool    isGrid(const Body& b) const { return (b.groupMask & gridMask) != 0; }
	void    useCurrentScene(); // scene = Omega's current scene (calls from Python have none)
	// With parallelMode: whether this rank counts the contact of b1 and b2, so that each is
	// counted once over the ranks (true without parallelMode).
	bool ownedHere(const Body& b1, const Body& b2) const;
	// With parallelMode: `mine` followed by every other rank's samples, in the order of the
	// ranks (MPI_Allgatherv); `mine` itself without it.
	std::vector<Sample> gathered(std::vector<Sample> mine) const;
	bool                writesFiles() const; // rank 0 only, with parallelMode
	void                checkParallelMode() const; // parallelMode without MPI, or with real/virtual periods: an error
	// Appends `row` to `file`, writing `header` first when the file is new or empty; the file
	// is closed after each call so that an interrupted run keeps every row written.
	void appendRows(const std::string& header, const std::string& rows) const;

public:
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ContactRecorder, PeriodicEngine,
		"Base of the contact-fabric recorders: selects the real contacts that carry force (non-zero normal force of a "
		":yref:`NormPhys`, with a geometry that has a contact normal and point) by class and by an axis-aligned region "
		"containing the contact point. Grains are sphere bodies not in the grid; grid bodies are those with "
		"(groupMask & :yref:`gridMask<ContactRecorder.gridMask>`) ≠ 0; contacts with any other shape (walls, boxes, facets) and "
		"contacts between two members of one clump never count. Optionally derives the shear strain of a test from the "
		"displacement of one body (e.g. the moving half of a shear box).",
		((std::string, file, "", , "CSV file the rows are appended to (created with a header line when new or empty). Empty (default): nothing written, the values are only kept in the attributes."))
		((std::string, contacts, "all", Attr::triggerPostLoad, "Contact classes counted: 'grainGrain', 'grainGrid' or 'all' (default: grain–grain and grain–grid; grid–grid too with :yref:`gridGrid<ContactRecorder.gridGrid>`)."))
		((bool, gridGrid, false, , "With contacts='all', count grid–grid contacts (the bonds of the grid) too. Default False."))
		((int, gridMask, 4, Attr::triggerPostLoad, "Bits of Body.groupMask that mark geogrid bodies [-] (> 0). Default 4, the bit set by yade_geogrid's grid builders."))
		((Vector3r, regionMin, Vector3r::Constant(-std::numeric_limits<Real>::infinity()), Attr::triggerPostLoad, "Lower corner of the region the contact point must lie in [m]. Default −inf (no limit)."))
		((Vector3r, regionMax, Vector3r::Constant(std::numeric_limits<Real>::infinity()), Attr::triggerPostLoad, "Upper corner of the region [m]. Default +inf."))
		((int, strainBody, -1, , "Id of the body whose displacement along :yref:`strainAxis<ContactRecorder.strainAxis>` divided by :yref:`strainLength<ContactRecorder.strainLength>` is the shear strain written with each row. −1 (default): none, the shear strain is NaN."))
		((Vector3r, strainAxis, Vector3r(1, 0, 0), , "Direction of the shear displacement [-] (normalised when used). Default (1, 0, 0)."))
		((Real, strainLength, std::numeric_limits<Real>::quiet_NaN(), , "Length the shear displacement is divided by [m] (> 0 when strainBody is set), e.g. the box length."))
		((Vector3r, strainOrigin, Vector3r::Constant(std::numeric_limits<Real>::quiet_NaN()), , "Position of the strain body at zero shear strain [m]. NaN (default): its position at the recorder's first call."))
		((Real, shearStrain, std::numeric_limits<Real>::quiet_NaN(), Attr::readonly, "Shear strain at the last call [-] (NaN without strain body)."))
		((int, nContacts, 0, Attr::readonly, "Number of contacts counted at the last call [-]."))
		((bool, parallelMode, false, , "Under yade.mpy (a YADE built with MPI): every rank runs the recorder at the same step; each counts the contacts whose two bodies' subdomains make it their owner (the lower worker's subdomain, or the worker's for a contact with a master's body), the ranks' contacts are gathered (MPI_Allgatherv) and every rank computes the figures of all of them; only the master (subdomain 0) writes :yref:`file<ContactRecorder.file>`. The call is collective: the recorder must run on every rank at the same steps (iterPeriod; realPeriod and virtPeriod are refused). ``selectedContacts()`` from Python stays the calling rank's own. True without MPI is an error at the first call. Default False."))
		,
		/*ctor*/,
		.def("selectedContacts", &ContactRecorder::pySelectedContacts, "The contacts this recorder counts in the current scene, as a dict of lists: 'normal' (unit, body 1 → body 2), 'point' (contact point [m]), 'normalForce' (|F_n| [N]) and 'force' (|F_n + F_s| [N]).")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ContactRecorder);

class FabricTensorRecorder : public ContactRecorder {
public:
	virtual ~FabricTensorRecorder() = default;
	void action() override;
	void compute(); // update the attributes from the current scene, no file output
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(FabricTensorRecorder, ContactRecorder,
		"Fabric tensor F_ij = (1/N_c) Σ n_i n_j of the selected contacts (Satake 1982; symmetric, trace 1), its principal "
		"values and directions. Each call appends a row to :yref:`file<ContactRecorder.file>`: time_s, iteration, shear_strain, "
		"n_contacts, F11, F22, F33 (principal values, decreasing), Fxx, Fyy, Fzz, Fxy, Fxz, Fyz. ``compute()`` updates the "
		"attributes from the current scene without writing.",
		((Matrix3r, fabric, Matrix3r::Zero(), Attr::readonly, "Fabric tensor F at the last call [-] (zero when no contact)."))
		((Vector3r, principalValues, Vector3r::Zero(), Attr::readonly, "Principal values of F in decreasing order (F11 ≥ F22 ≥ F33) [-]."))
		((Matrix3r, principalDirections, Matrix3r::Zero(), Attr::readonly, "Unit principal directions of F, as columns in the order of principalValues [-]."))
		,
		/*ctor*/,
		.def("compute", &FabricTensorRecorder::compute, "Update the attributes from the current scene (nothing is written).")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(FabricTensorRecorder);

class PolarHistogramRecorder : public ContactRecorder {
public:
	virtual ~PolarHistogramRecorder() = default;
	void action() override;
	void compute();
	void postLoad(PolarHistogramRecorder&);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(PolarHistogramRecorder, ContactRecorder,
		"Polar histogram of the selected contact normals projected on a vertical plane, spanned by "
		":yref:`vertical<PolarHistogramRecorder.vertical>` and :yref:`horizontal<PolarHistogramRecorder.horizontal>` (default "
		"the xz plane, x the shear direction). θ is measured in that plane from the vertical towards the horizontal direction "
		"[deg], over the full circle in bins of :yref:`binWidth<PolarHistogramRecorder.binWidth>`; each normal is counted in both "
		"directions (θ and θ + 180°). The least-squares Fourier fit E(θ) = (1/2π)[1 + a cos 2(θ − θr)] (Rothenburg & Bathurst "
		"1989), made with the bin integrals of E so that the bin width does not bias a, gives "
		":yref:`anisotropy<PolarHistogramRecorder.anisotropy>` and :yref:`principalDirection<PolarHistogramRecorder.principalDirection>`; "
		"the same fit of the histogram weighted by each contact's normal force gives the force-weighted pair. Each call appends "
		"one row per bin to :yref:`file<ContactRecorder.file>`: time_s, iteration, shear_strain, n_contacts, theta_min_deg, "
		"theta_max_deg, count, mean_normal_force_N, anisotropy, principal_direction_deg, force_anisotropy, "
		"force_principal_direction_deg.",
		((Vector3r, vertical, Vector3r(0, 0, 1), Attr::triggerPostLoad, "Direction θ = 0 of the plane [-] (normalised). Default (0, 0, 1)."))
		((Vector3r, horizontal, Vector3r(1, 0, 0), Attr::triggerPostLoad, "Direction θ = 90° of the plane [-], orthogonal to vertical (normalised). Default (1, 0, 0)."))
		((Real, binWidth, 10, Attr::triggerPostLoad, "Bin width [deg], dividing 360. Default 10."))
		((std::vector<Real>, counts, , Attr::readonly, "Number of normals per bin at the last call, bin k covering [k·binWidth, (k + 1)·binWidth) [-]."))
		((std::vector<Real>, meanNormalForce, , Attr::readonly, "Mean normal force of the contacts in each bin [N] (0 for an empty bin)."))
		((Real, anisotropy, 0, Attr::readonly, "Fourier anisotropy coefficient a of the contact-normal distribution [-]."))
		((Real, principalDirection, 0, Attr::readonly, "Principal direction θr of the fit [deg], in [0, 180)."))
		((Real, forceAnisotropy, 0, Attr::readonly, "Anisotropy a of the normal-force-weighted distribution [-]."))
		((Real, forcePrincipalDirection, 0, Attr::readonly, "Principal direction of the normal-force-weighted distribution [deg], in [0, 180)."))
		,
		/*ctor*/,
		.def("compute", &PolarHistogramRecorder::compute, "Update the attributes from the current scene (nothing is written).")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(PolarHistogramRecorder);

} // namespace yade
