"""What a full-size sample costs, from a measured sub-volume.

The full box of a preset is only counted (its grains are drawn, which is fast). A cube of
`sub_box_m` is then generated (placement and growth as in preparation.build_sample) and
measured: resident memory per sphere after the contacts exist, wall time per step per
sphere, and YADE's stable time step. Memory and cost per step are extrapolated linearly in
the number of spheres (cost per sphere-step is constant when contacts per sphere are: the
same grains at the same density).

Two things make the sub-volume a stable packing, both stated in the report:
- its grains follow the preset's curve cut at a fifth of the cube's edge: a cube two or
  three of the largest grains wide does not pack (docs/method.md gives what was seen). The
  cut costs the
  estimate little, because every clump has 25-50 spheres whatever its size: the spheres -
  and the cost - are those of the many small grains (the report gives the share of the full
  sample's spheres in grains above the cut, `full_sphere_share_above_cut`);
- it is built `similar_scale` times larger in every length (grains and cube alike), a
  geometrically similar packing: the same number of spheres and contacts per sphere, so the
  same work per step, while its time step is similar_scale^1.5 times longer (dt ~ sqrt(m/k)
  with m ~ d^3 at Table 3's fixed contact stiffness), which lets the growth - tuned in steps -
  pack it instead of jamming it (at the paper's own size it jams: docs/method.md). The
  paper's time step is the measured one divided by similar_scale^1.5.
"""
import json
import os
import time

import numpy as np

from ..geometry import packing
from ..procedures import preparation, stages


def rss_bytes():
    """Resident memory of this process [bytes] (VmRSS of /proc/self/status)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("VmRSS not found in /proc/self/status")


def paper_cost(p, seed=1, out_dir=None, sub_box_m=0.04, timed_steps=300, shear_velocity_m_s=None,
               similar_scale=4.0, normal_stress_Pa=None):
    """Counts of the full sample of preset `p` and its measured-and-extrapolated memory and
    cost (see the module doc). sub_box_m: edge of the sub-volume at the preset's size [m];
    similar_scale: the factor by which it is built larger (1: at the preset's own size);
    shear_velocity_m_s: the test's shear velocity [m/s], default the one that gives the
    preset's inertial number at normal_stress_Pa [Pa], default a shear case's (6.7 kPa)."""
    import dataclasses
    from yade import O
    from ..procedures import shearbox as sb, shearing
    from . import direct_shear
    if normal_stress_Pa is None:
        normal_stress_Pa = direct_shear.ShearCase.normal_stress_Pa
    if not normal_stress_Pa > 0:
        raise ValueError(f"normal_stress_Pa = {normal_stress_Pa} is invalid: expected a compressive stress > 0 Pa")
    if shear_velocity_m_s is not None and not shear_velocity_m_s > 0:
        raise ValueError(f"shear_velocity_m_s = {shear_velocity_m_s} is invalid: expected > 0 m/s")
    if not sub_box_m > 0:
        raise ValueError(f"sub_box_m = {sub_box_m} is invalid: expected an edge > 0 m")
    if not similar_scale >= 1:
        raise ValueError(f"similar_scale = {similar_scale} is invalid: expected a factor >= 1")
    cut = 1e3 * sub_box_m / 5
    if not p.curve.d_min_mm < cut:
        raise ValueError(f"sub_box_m = {sub_box_m} is invalid: a fifth of it ({cut} mm) must exceed the curve's "
                         f"d_min {p.curve.d_min_mm} mm")
    full = sb.BoxGeometry()
    shapes = packing.grain_shapes(p.spheres_per_clump)
    grains = packing.draw_sample(p, full.length_m * full.width_m * full.height_m, shapes,
                                    np.random.default_rng(seed))
    n_clumps = len(grains)
    counts = np.array([len(shapes[g.shape].radii) for g in grains])
    n_spheres = int(counts.sum())
    above = np.array([1e3 * g.size_m > cut for g in grains])
    sub_curve = p.curve.scaled(similar_scale, d_max_mm=similar_scale * min(cut, p.curve.d_max_mm))
    edge = sub_box_m * similar_scale
    O.reset()
    sub = sb.BoxGeometry(length_m=edge, width_m=edge, height_m=edge, headroom_m=0.4 * edge)
    rss0 = rss_bytes()
    box = sb.build_box(sub)
    t0 = time.time()
    sample = preparation.build_sample(box, dataclasses.replace(p, curve=sub_curve, start_scale=0.5), seed=seed,
                                      stop_after=stages.grow)
    # Timed at the growth's soft stiffness: the work per step is that of the contact network,
    # whatever the stiffness; the time step of the shear stiffness follows from
    # dt ~ 1 / sqrt(k), every linear stiffness (grains and walls) being scaled alike.
    O.timingEnabled = False
    O.run(60, True)
    dt_soft = O.dt
    dt_shear = dt_soft * (p.prep_stiffness_factor / p.stiffness_factor) ** 0.5 / similar_scale ** 1.5
    t1 = time.time()
    O.run(timed_steps, True)
    per_step = (time.time() - t1) / timed_steps
    rss = rss_bytes() - rss0
    n_sub = sample.n_spheres
    n_contacts = sum(1 for I in O.interactions if I.isReal)
    n_grains = sample.summary["n_clumps"]
    if n_contacts < n_grains:   # a packing has about 2 or more contacts per grain (each counted once)
        raise RuntimeError(f"estimate: only {n_contacts} contacts among {n_grains} grains after the growth: the "
                           "sub-volume is not a packing, its timing would mean nothing")
    v = shear_velocity_m_s or shearing.quasi_static_velocity(p.params.density_kg_m3, normal_stress_Pa, p.shear_inertial_number)
    steps_30mm = 0.03 / (v * dt_shear)
    cost_full = per_step * n_spheres / n_sub
    report = dict(
        preset=p.name, seed=seed, n_clumps=n_clumps, n_spheres=n_spheres,
        full_clump_share_above_cut=float(above.mean()),
        full_sphere_share_above_cut=float(counts[above].sum() / n_spheres),
        sub_volume=dict(edge_m=sub_box_m, d_max_mm=min(cut, p.curve.d_max_mm), similar_scale=similar_scale,
                        n_clumps=n_grains, n_spheres=n_sub, n_contacts=n_contacts, seconds_per_step=per_step,
                        rss_bytes=rss, build_seconds=t1 - t0, threads=O.numThreads,
                        growth_steps=sample.summary.get("growth_steps")),
        memory_bytes_per_sphere=rss / n_sub,
        estimated_memory_GB=rss / n_sub * n_spheres / 1e9,
        estimated_seconds_per_step=cost_full,
        timestep_s=dt_shear, timestep_measured_soft_s=dt_soft, stiffness_factor_of_the_timing=p.prep_stiffness_factor,
        quasi_static_shear_velocity_m_s=v,
        steps_for_30mm=steps_30mm,
        estimated_hours_for_30mm=steps_30mm * cost_full / 3600,
        note="linear extrapolation in the number of spheres from the measured sub-volume (its curve cut at "
             "sub_volume.d_max_mm, built similar_scale x larger; timed at the growth's soft stiffness, the time "
             "step of the shear stiffness at the preset's size from dt ~ sqrt(m/k)); the shear velocity keeps the "
             "inertial number at the preset's value (shearing.inertial_number, shear band 10 d50)",
    )
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "estimate.json"), "w") as fh:
            json.dump(report, fh, indent=1)
    return report
