// Whether two spheres may come into contact before a stride collider runs again, and the
// bookkeeping of the sphere pairs whose bounding boxes overlap but which cannot touch yet.
// Plain functions on Eigen types; no YADE.
//
// A stride collider (YADE's InsertionSortCollider with verletDist > 0) builds each body's
// box around its position p0 at the collider run, enlarged by a sweep length s, and runs
// again as soon as any body has moved by s or more along any axis (NewtonIntegrator checks
// the largest component of p - p0). So until the next run every centre stays inside the
// cube |p - p0|_inf < s, hence within the ball |p - p0| < sqrt(3) s. Two spheres of
// detection radii R1, R2 (radius times the larger of the bound's enlarge factor and the
// geometry's detection factor) can then touch before the next run only if
//     |p0_2 - p0_1| <= R1 + R2 + sqrt(3) (s1 + s2),
// and a pair farther apart than that needs no interaction until the collider runs again.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace geogrid {
namespace verlet {

	using Vec3 = Eigen::Matrix<double, 3, 1>;

	constexpr double sqrt3 = 1.7320508075688772935;
	// Reaches are widened by this relative amount so that rounding in the positions and radii
	// never turns a pair that may touch into one that cannot (a false "may touch" costs one
	// potential interaction; a false "cannot" would miss a contact).
	constexpr double reachTolerance = 1e-9;

	// Reach of one sphere: its detection radius plus sqrt(3) x its sweep length [m].
	inline double reach(double detectionRadius, double sweepLength) { return detectionRadius + sqrt3 * sweepLength; }

	// Whether two spheres of reaches a1, a2 (see reach) centred at p1, p2 at the collider run
	// may touch before the next run.
	inline bool mayTouch(const Vec3& p1, double a1, const Vec3& p2, double a2)
	{
		const double r = (a1 + a2) * (1 + reachTolerance);
		return (p2 - p1).squaredNorm() <= r * r;
	}

	// Axis-aligned boxes [lo, hi] overlap (touching counts, as in YADE's colliders).
	inline bool boxesOverlap(const Vec3& lo1, const Vec3& hi1, const Vec3& lo2, const Vec3& hi2)
	{
		return (lo1.array() <= hi2.array()).all() && (lo2.array() <= hi1.array()).all();
	}

	// What a collider run does with the sphere pairs it held back ("deferred": boxes overlap,
	// the spheres cannot touch yet): for each pair, given by its ids, the caller's predicates
	// say whether both bodies still exist with overlapping boxes, and whether they may touch.
	// Pairs whose boxes no longer overlap are dropped (the box collider re-creates them when
	// the boxes overlap again); pairs that may touch are handed to `promote` and dropped; the
	// others are kept, in their order. Returns the number promoted.
	using Pair = std::pair<int32_t, int32_t>;
	template <class Overlap, class Touch, class Promote>
	std::size_t sweepDeferred(std::vector<Pair>& deferred, Overlap&& overlap, Touch&& touch, Promote&& promote)
	{
		std::size_t kept = 0, promoted = 0;
		for (std::size_t k = 0; k < deferred.size(); ++k) {
			const Pair p = deferred[k];
			if (!overlap(p.first, p.second)) continue;
			if (touch(p.first, p.second)) {
				promote(p.first, p.second);
				++promoted;
				continue;
			}
			deferred[kept++] = p;
		}
		deferred.resize(kept);
		return promoted;
	}

} // namespace verlet
} // namespace geogrid
