#include "ContactRecorders.hpp"
#include "kernels/FabricKernel.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/NormShearPhys.hpp>
#include <pkg/common/Sphere.hpp>
#include <pkg/dem/DemXDofGeom.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#ifdef YADE_MPI
#include <mpi.h>
#endif

namespace yade {

YADE_PLUGIN((ContactRecorder)(FabricTensorRecorder)(PolarHistogramRecorder));

// ---------------------------------------------------------------- ContactRecorder

ContactRecorder::Classes ContactRecorder::classes() const
{
	if (contacts == "grainGrain") return Classes::grainGrain;
	if (contacts == "grainGrid") return Classes::grainGrid;
	if (contacts == "all") return Classes::all;
	throw std::invalid_argument(getClassName() + ".contacts = '" + contacts + "' is invalid: expected 'grainGrain', 'grainGrid' or 'all'");
}

void ContactRecorder::postLoad(ContactRecorder&)
{
	classes();
	if (gridMask <= 0) geogrid::rejectValue(getClassName(), "gridMask", gridMask, "a positive bit mask");
	for (int i = 0; i < 3; ++i)
		if (!(regionMin[i] <= regionMax[i]))
			geogrid::rejectValue(getClassName(), "regionMax[" + std::to_string(i) + "]", regionMax[i], "a value >= regionMin[" + std::to_string(i) + "] = " + std::to_string(regionMin[i]));
}

void ContactRecorder::useCurrentScene()
{
	// Always the current scene: a recorder kept across O.reset() must not use the old one.
	scene = Omega::instance().getScene().get();
}

void ContactRecorder::checkParallelMode() const
{
	if (!parallelMode) return;
#ifdef YADE_MPI
	if (realPeriod != 0 || virtPeriod != 0)
		throw std::runtime_error(getClassName() + ".parallelMode is True with realPeriod = " + std::to_string(realPeriod) + ", virtPeriod = "
		                         + std::to_string(virtPeriod) + ": expected both 0 (the ranks must run the recorder at the same steps: "
		                                                        "use iterPeriod)");
#else
	geogrid::rejectParallelModeWithoutMpi(getClassName());
#endif
}

bool ContactRecorder::ownedHere(const Body& b1, const Body& b2) const
{
#ifdef YADE_MPI
	if (parallelMode) {
		const Body::id_t s1 = b1.subdomain, s2 = b2.subdomain;
		const Body::id_t owner = (s1 == 0 || s2 == 0) ? std::max(s1, s2) : std::min(s1, s2);
		return owner == scene->subdomain;
	}
#endif
	(void)b1;
	(void)b2;
	return true;
}

bool ContactRecorder::writesFiles() const
{
#ifdef YADE_MPI
	if (parallelMode) return scene->subdomain == 0;
#endif
	return true;
}

std::vector<ContactRecorder::Sample> ContactRecorder::gathered(std::vector<Sample> mine) const
{
	if (!parallelMode) return mine;
#ifdef YADE_MPI
	constexpr int       width = 8; // normal, point, normal force, force
	std::vector<double> flat;
	flat.reserve(mine.size() * width);
	for (const auto& c : mine) {
		for (int i = 0; i < 3; ++i)
			flat.push_back(double(c.normal[i]));
		for (int i = 0; i < 3; ++i)
			flat.push_back(double(c.point[i]));
		flat.push_back(double(c.normalForce));
		flat.push_back(double(c.force));
	}
	MPI_Comm comm = scene->getComm();
	int      size = 0;
	MPI_Comm_size(comm, &size);
	int              n = int(flat.size());
	std::vector<int> counts(size), offsets(size, 0);
	MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
	for (int r = 1; r < size; ++r)
		offsets[r] = offsets[r - 1] + counts[r - 1];
	std::vector<double> all(size_t(offsets[size - 1] + counts[size - 1]));
	MPI_Allgatherv(flat.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm);
	// in the order of the ranks, the same on every rank: every rank computes the same figures
	std::vector<Sample> out;
	out.reserve(all.size() / width);
	for (size_t k = 0; k + width <= all.size(); k += width) {
		const double* v = &all[k];
		out.push_back(Sample { Vector3r(v[0], v[1], v[2]), Vector3r(v[3], v[4], v[5]), Real(v[6]), Real(v[7]) });
	}
	return out;
#else
	checkParallelMode(); // throws
	return mine;
#endif
}

std::vector<ContactRecorder::Sample> ContactRecorder::selectContacts() { return gathered(ownContacts()); }

std::vector<ContactRecorder::Sample> ContactRecorder::ownContacts()
{
	checkParallelMode();
	const Classes       which      = classes();
	const int           sphereType = Sphere::getClassIndexStatic();
	std::vector<Sample> out;
	out.reserve(scene->interactions->size());
	const auto& bodies = *scene->bodies;
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		const auto* phys = dynamic_cast<const NormPhys*>(I->phys.get());
		const auto* geom = dynamic_cast<const GenericSpheresContact*>(I->geom.get());
		if (!phys || !geom) continue;
		const Real fn = phys->normalForce.norm();
		const auto* shear = dynamic_cast<const NormShearPhys*>(phys);
		if (!(fn > 0)) continue;
		const Body* b1 = bodies[I->getId1()].get();
		const Body* b2 = bodies[I->getId2()].get();
		if (!b1 || !b2 || !b1->shape || !b2->shape) continue;
		if (b1->shape->getClassIndex() != sphereType || b2->shape->getClassIndex() != sphereType) continue; // boundaries
		if (b1->isClumpMember() && b1->clumpId == b2->clumpId) continue;                                    // inside one clump
		if (!ownedHere(*b1, *b2)) continue;                                                                   // another rank's
		const bool g1 = isGrid(*b1), g2 = isGrid(*b2);
		const int  nGrid = int(g1) + int(g2);
		bool       keep  = false;
		switch (which) {
			case Classes::grainGrain: keep = nGrid == 0; break;
			case Classes::grainGrid: keep = nGrid == 1; break;
			case Classes::all: keep = nGrid < 2 || gridGrid; break;
		}
		if (!keep) continue;
		const Vector3r& p = geom->contactPoint;
		if ((p.array() < regionMin.array()).any() || (p.array() > regionMax.array()).any()) continue;
		out.push_back(Sample { geom->normal, p, fn, shear ? (shear->normalForce + shear->shearForce).norm() : fn });
	}
	return out;
}

Real ContactRecorder::currentShearStrain()
{
	if (strainBody < 0) return std::numeric_limits<Real>::quiet_NaN();
	const auto& bodies = *scene->bodies;
	if (strainBody >= (int)bodies.size() || !bodies[strainBody])
		geogrid::rejectValue(getClassName(), "strainBody", strainBody, "the id of a body of the scene, or -1");
	if (!(strainLength > 0)) geogrid::rejectValue(getClassName(), "strainLength", strainLength, "a length > 0 [m] when strainBody is set");
	if (!(strainAxis.norm() > 0)) geogrid::rejectValue(getClassName(), "strainAxis.norm()", strainAxis.norm(), "a non-zero direction");
	const Vector3r& pos = bodies[strainBody]->state->pos;
	if (std::isnan(strainOrigin[0])) strainOrigin = pos;
	return (pos - strainOrigin).dot(strainAxis.normalized()) / strainLength;
}

boost::python::dict ContactRecorder::pySelectedContacts()
{
	useCurrentScene();
	boost::python::list normal, point, normalForce, force;
	for (const auto& c : ownContacts()) {
		normal.append(c.normal);
		point.append(c.point);
		normalForce.append(c.normalForce);
		force.append(c.force);
	}
	boost::python::dict d;
	d["normal"]      = normal;
	d["point"]       = point;
	d["normalForce"] = normalForce;
	d["force"]       = force;
	return d;
}

void ContactRecorder::appendRows(const std::string& header, const std::string& rows) const
{
	if (file.empty() || !writesFiles()) return;
	std::error_code ec;
	const bool      fresh = !std::filesystem::exists(file, ec) || std::filesystem::file_size(file, ec) == 0;
	std::ofstream   out(file, std::ios::app);
	if (!out) throw std::runtime_error(getClassName() + ".file = '" + file + "' cannot be opened for appending");
	if (fresh) out << header << '\n';
	out << rows;
	if (!out) throw std::runtime_error(getClassName() + ": writing to '" + file + "' failed");
}

namespace {
	std::string rowStart(const Scene& scene, Real strain, int n)
	{
		std::ostringstream s;
		s.precision(12);
		s << scene.time << ',' << scene.iter << ',' << strain << ',' << n;
		return s.str();
	}
} // namespace

// ---------------------------------------------------------------- FabricTensorRecorder

void FabricTensorRecorder::compute()
{
	useCurrentScene();
	shearStrain = currentShearStrain();
	geogrid::fabric::FabricAccumulator acc;
	for (const auto& c : selectContacts())
		acc.add(c.normal.cast<double>());
	nContacts = int(acc.count);
	fabric    = acc.tensor().cast<Real>();
	if (acc.count) {
		geogrid::fabric::Vec3 values;
		geogrid::fabric::Mat3 dirs;
		geogrid::fabric::principal(acc.tensor(), values, dirs);
		principalValues     = values.cast<Real>();
		principalDirections = dirs.cast<Real>();
	} else {
		principalValues     = Vector3r::Zero();
		principalDirections = Matrix3r::Zero();
	}
}

void FabricTensorRecorder::action()
{
	compute();
	std::ostringstream row;
	row.precision(12);
	row << rowStart(*scene, shearStrain, nContacts);
	for (int i = 0; i < 3; ++i)
		row << ',' << principalValues[i];
	row << ',' << fabric(0, 0) << ',' << fabric(1, 1) << ',' << fabric(2, 2) << ',' << fabric(0, 1) << ',' << fabric(0, 2) << ',' << fabric(1, 2) << '\n';
	appendRows("time_s,iteration,shear_strain,n_contacts,F11,F22,F33,Fxx,Fyy,Fzz,Fxy,Fxz,Fyz", row.str());
}

// ---------------------------------------------------------------- PolarHistogramRecorder

void PolarHistogramRecorder::postLoad(PolarHistogramRecorder&)
{
	const Real m = 360 / binWidth;
	if (!(binWidth > 0) || std::abs(m - std::round(m)) > 1e-9 || std::round(m) < 2)
		geogrid::rejectValue("PolarHistogramRecorder", "binWidth", binWidth, "a bin width [deg] dividing 360 (e.g. 5, 10, 15)");
	if (!(vertical.norm() > 0)) geogrid::rejectValue("PolarHistogramRecorder", "vertical.norm()", vertical.norm(), "a non-zero direction");
	if (!(horizontal.norm() > 0)) geogrid::rejectValue("PolarHistogramRecorder", "horizontal.norm()", horizontal.norm(), "a non-zero direction");
	vertical.normalize();
	horizontal.normalize();
	if (std::abs(vertical.dot(horizontal)) > 1e-9)
		geogrid::rejectValue("PolarHistogramRecorder", "vertical.dot(horizontal)", vertical.dot(horizontal), "orthogonal directions (0)");
}

void PolarHistogramRecorder::compute()
{
	useCurrentScene();
	shearStrain              = currentShearStrain();
	const auto          cs   = selectContacts();
	const double        w    = double(binWidth) * geogrid::fabric::pi / 180;
	const auto          vert = vertical.cast<double>(), hor = horizontal.cast<double>();
	std::vector<double> angles, forces;
	angles.reserve(cs.size());
	forces.reserve(cs.size());
	for (const auto& c : cs) {
		angles.push_back(geogrid::fabric::planeAngle(c.normal.cast<double>(), vert, hor));
		forces.push_back(double(c.normalForce));
	}
	const auto n = geogrid::fabric::polarHistogram(angles, {}, w);
	const auto f = geogrid::fabric::polarHistogram(angles, forces, w);
	nContacts    = int(cs.size());
	counts.assign(n.begin(), n.end());
	meanNormalForce.resize(n.size());
	for (size_t k = 0; k < n.size(); ++k)
		meanNormalForce[k] = n[k] > 0 ? Real(f[k] / n[k]) : Real(0);
	const auto fit          = geogrid::fabric::fitFourier(n, w);
	const auto forceFit     = geogrid::fabric::fitFourier(f, w);
	anisotropy              = fit.anisotropy;
	principalDirection      = fit.principalDirection * 180 / geogrid::fabric::pi;
	forceAnisotropy         = forceFit.anisotropy;
	forcePrincipalDirection = forceFit.principalDirection * 180 / geogrid::fabric::pi;
}

void PolarHistogramRecorder::action()
{
	compute();
	std::ostringstream rows;
	rows.precision(12);
	const std::string start = rowStart(*scene, shearStrain, nContacts);
	for (size_t k = 0; k < counts.size(); ++k)
		rows << start << ',' << k * binWidth << ',' << (k + 1) * binWidth << ',' << counts[k] << ',' << meanNormalForce[k] << ',' << anisotropy
		     << ',' << principalDirection << ',' << forceAnisotropy << ',' << forcePrincipalDirection << '\n';
	appendRows(
	        "time_s,iteration,shear_strain,n_contacts,theta_min_deg,theta_max_deg,count,mean_normal_force_N,anisotropy,principal_direction_deg,"
	        "force_anisotropy,force_principal_direction_deg",
	        rows.str());
}

} // namespace yade
