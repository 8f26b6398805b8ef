"""What a full-size sample costs, from a measured sub-volume.

The full box of a preset is only counted (its grains are drawn, which is fast). A cube of
the same grains, `sub_box_m` on a side, is then generated (placement and growth as in
subballast.build_sample), and measured: resident memory per sphere after the contacts
exist, wall time per step per sphere, and YADE's stable time step. Memory and cost per step
are extrapolated linearly in the number of spheres (cost per sphere-step is constant when
contacts per sphere are: the same grains at the same density).
"""
import json
import os
import time

import numpy as np

from . import subballast


def _rss_bytes():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("VmRSS not found in /proc/self/status")


def count(p, geometry, seed):
    shapes = subballast.grain_shapes(p.spheres_per_clump)
    g = geometry
    grains = subballast.draw_sample(p, g.length_m * g.width_m * g.height_m, shapes, np.random.default_rng(seed))
    return len(grains), sum(len(shapes[gr.shape].radii) for gr in grains)


def paper_cost(p, seed=1, out_dir=None, sub_box_m=0.05, timed_steps=300, shear_velocity_m_s=None):
    """Counts of the full sample and its measured-and-extrapolated memory and cost. The
    sub-volume is grown from half size (random sequential addition of the bounding spheres
    jams near 0.6 x size in a box a few grains wide) over 1500 steps: only its contact
    network matters here, not how quasi-static its growth was."""
    import dataclasses
    from yade import O
    from . import shearbox as sb
    full = sb.BoxGeometry()
    n_clumps, n_spheres = count(p, full, seed)
    O.reset()
    sub = sb.BoxGeometry(length_m=sub_box_m, width_m=sub_box_m, height_m=sub_box_m, headroom_m=0.02)
    rss0 = _rss_bytes()
    box = sb.build_box(sub)
    t0 = time.time()
    sample = subballast.build_sample(box, dataclasses.replace(p, start_scale=0.5, growth_steps=1500), seed=seed,
                                     stop_after="grow")
    # Timed at the growth's soft stiffness: the work per step is that of the contact network,
    # whatever the stiffness (bringing Table 3's back blew a sub-volume a few grains wide
    # apart); the time step of the shear stiffness follows from dt ~ 1 / sqrt(k), every
    # linear stiffness (grains and walls) being scaled alike (the time stepper's dt is
    # refreshed first).
    O.timingEnabled = False
    O.run(60, True)
    dt_soft = O.dt
    dt_shear = dt_soft * (p.prep_stiffness_factor / p.stiffness_factor) ** 0.5
    t1 = time.time()
    O.run(timed_steps, True)
    per_step = (time.time() - t1) / timed_steps
    rss = _rss_bytes() - rss0
    n_sub = sample.n_spheres
    v = shear_velocity_m_s or sb.quasi_static_velocity(p.params.density_kg_m3, 6.7e3, p.shear_inertial_number)
    steps_30mm = 0.03 / (v * dt_shear)
    cost_full = per_step * n_spheres / n_sub
    n_contacts = sum(1 for I in O.interactions if I.isReal)
    n_grains = sample.summary["n_clumps"]
    if n_contacts < n_grains:   # a packing has about 2 or more contacts per grain (each counted once)
        raise RuntimeError(f"estimate: only {n_contacts} contacts among {n_grains} grains after the growth: the "
                           "sub-volume is not a packing, its timing would mean nothing")
    report = dict(
        preset=p.name, seed=seed, n_clumps=n_clumps, n_spheres=n_spheres,
        sub_volume=dict(edge_m=sub_box_m, n_clumps=sample.summary["n_clumps"], n_spheres=n_sub,
                        n_contacts=n_contacts, seconds_per_step=per_step,
                        rss_bytes=rss, build_seconds=t1 - t0, threads=O.numThreads),
        memory_bytes_per_sphere=rss / n_sub,
        estimated_memory_GB=rss / n_sub * n_spheres / 1e9,
        estimated_seconds_per_step=cost_full,
        timestep_s=dt_shear, timestep_measured_soft_s=dt_soft, stiffness_factor_of_the_timing=p.prep_stiffness_factor,
        quasi_static_shear_velocity_m_s=v,
        steps_for_30mm=steps_30mm,
        estimated_hours_for_30mm=steps_30mm * cost_full / 3600,
        note="linear extrapolation in the number of spheres from the measured sub-volume (timed at the growth's "
             "soft stiffness, dt of the shear stiffness from dt ~ 1/sqrt(k)); the shear velocity keeps the inertial "
             "number at the preset's value (shearbox.inertial_number, shear band 10 d50)",
    )
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "estimate.json"), "w") as fh:
            json.dump(report, fh, indent=1)
    return report

