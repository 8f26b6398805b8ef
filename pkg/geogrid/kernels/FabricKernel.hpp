// Fabric of a set of contact normals: the fabric tensor F_ij = (1/N) sum n_i n_j and its
// principal values, and polar histograms of normals projected on a vertical plane with the
// Fourier fit of Rothenburg & Bathurst (1989, Geotechnique 39:601),
//   E(theta) = (1 / 2 pi) [1 + a cos 2 (theta - theta_r)].
// Pure maths on Eigen types, no YADE.
#pragma once

#include "Checks.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

namespace geogrid {
namespace fabric {

	using Vec3 = Eigen::Matrix<double, 3, 1>;
	using Mat3 = Eigen::Matrix<double, 3, 3>;

	constexpr double pi = 3.14159265358979323846;

	// Accumulates n n^T of unit normals (normalised here; zero vectors are rejected).
	struct FabricAccumulator {
		Mat3 sum = Mat3::Zero();
		long count = 0;

		void add(const Vec3& n)
		{
			const double len = n.norm();
			if (!(len > 0)) rejectValue("fabric", "|normal|", len, "a non-zero contact normal");
			const Vec3 u = n / len;
			sum += u * u.transpose();
			++count;
		}
		// F_ij = (1/N) sum n_i n_j: symmetric, trace 1 (zero matrix when empty).
		Mat3 tensor() const { return count ? Mat3(sum / double(count)) : Mat3::Zero(); }
	};

	// Principal values in decreasing order, with their unit directions as columns.
	inline void principal(const Mat3& f, Vec3& values, Mat3& directions)
	{
		Eigen::SelfAdjointEigenSolver<Mat3> es(f);
		for (int i = 0; i < 3; ++i) {
			values[i]          = es.eigenvalues()[2 - i];
			directions.col(i) = es.eigenvectors().col(2 - i);
		}
	}

	// Angle [rad] in [0, 2 pi) of a normal projected on the plane spanned by `vertical` and
	// `horizontal` (unit, orthogonal), measured from `vertical` towards `horizontal`.
	inline double planeAngle(const Vec3& n, const Vec3& vertical, const Vec3& horizontal)
	{
		double t = std::atan2(n.dot(horizontal), n.dot(vertical));
		if (t < 0) t += 2 * pi;
		return t;
	}

	// Histogram over the full circle with bins of `binWidth` [rad] (must divide 2 pi); each
	// normal is counted in both directions (theta and theta + pi), as contact normals have
	// no sign, with weight `weights[i]` (empty: 1 each). Bin k covers [k w, (k + 1) w).
	inline std::vector<double> polarHistogram(const std::vector<double>& angles, const std::vector<double>& weights, double binWidth)
	{
		const double m  = 2 * pi / binWidth;
		const int    nb = int(std::lround(m));
		if (!(binWidth > 0) || nb < 2 || std::abs(m - nb) > 1e-9)
			rejectValue("polar histogram", "binWidth", binWidth, "a bin width [rad] dividing 2 pi at least twice");
		if (!weights.empty() && weights.size() != angles.size())
			rejectValue("polar histogram", "weights.size()", double(weights.size()), "one weight per angle (" + std::to_string(angles.size()) + ")");
		std::vector<double> c(nb, 0.0);
		for (size_t i = 0; i < angles.size(); ++i) {
			const double w = weights.empty() ? 1.0 : weights[i];
			for (double u : { angles[i], angles[i] + pi }) {
				u = std::fmod(u, 2 * pi);
				if (u < 0) u += 2 * pi;
				int k = int(u / binWidth);
				if (k >= nb) k = nb - 1;
				c[k] += w;
			}
		}
		return c;
	}

	// Counts per bin (unit weights): see polarHistogram.
	inline std::vector<double> polarCounts(const std::vector<double>& angles, double binWidth) { return polarHistogram(angles, {}, binWidth); }

	struct FourierFit {
		double anisotropy         = 0; // a [-]
		double principalDirection = 0; // theta_r [rad], in [0, pi)
	};

	// Least-squares fit of E(theta) to a histogram, using the bin integrals of the model (so
	// that the width of the bins does not bias a): the expected share of bin k is
	// (w / 2 pi) [1 + a sinc(w) cos 2 (theta_k - theta_r)], theta_k its centre, sinc(w) = sin w / w.
	inline FourierFit fitFourier(const std::vector<double>& counts, double binWidth)
	{
		double total = 0;
		for (double c : counts)
			total += c;
		FourierFit f;
		if (!(total > 0)) return f;
		// linear in A = a cos 2 theta_r, B = a sin 2 theta_r: y_k = A cos 2 t_k + B sin 2 t_k
		double scc = 0, sss = 0, scs = 0, syc = 0, sys = 0;
		const double shrink = std::sin(binWidth) / binWidth;
		for (size_t k = 0; k < counts.size(); ++k) {
			const double t = (k + 0.5) * binWidth;
			const double y = (counts[k] / total) * (2 * pi / binWidth) - 1;
			const double c = std::cos(2 * t) * shrink, s = std::sin(2 * t) * shrink;
			scc += c * c;
			sss += s * s;
			scs += c * s;
			syc += y * c;
			sys += y * s;
		}
		const double det = scc * sss - scs * scs;
		const double A = (syc * sss - sys * scs) / det, B = (sys * scc - syc * scs) / det;
		f.anisotropy         = std::sqrt(A * A + B * B);
		f.principalDirection = 0.5 * std::atan2(B, A);
		if (f.principalDirection < 0) f.principalDirection += pi;
		return f;
	}

} // namespace fabric
} // namespace geogrid
