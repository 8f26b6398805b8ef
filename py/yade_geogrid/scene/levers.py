"""What the quasi-static levers and the preparation's soft stages change in a scene: the
linear contact stiffness (at once or by doublings), the mass scaling of the finer grains
with their weight kept true (TrueWeight), the grains' contact dashpots and friction."""
import math

from .materials import G


def scale_contact_stiffness(factor):
    """Multiply the linear contact stiffness of every material and every existing contact
    by `factor` (grains and walls alike; bonds untouched)."""
    from yade import O
    for m in O.materials:
        if hasattr(m, "kn") and hasattr(m, "ks"):
            m.kn, m.ks = m.kn * factor, m.ks * factor
    for I in O.interactions:
        if not I.isReal or not hasattr(I.phys, "linearKn"):
            continue
        ph = I.phys
        bond_n, bond_s = ph.kn - ph.linearKn, ph.ks - ph.linearKs
        ph.linearKn, ph.linearKs = ph.linearKn * factor, ph.linearKs * factor
        ph.kn, ph.ks = ph.linearKn + bond_n, ph.linearKs + bond_s
        ph.linearShearForce = ph.linearShearForce * factor


def rescale_stiffness(factor, to, steps_per_doubling, show=None):
    """Bring the contact stiffness, now `factor` x its true value, to `to` x it, doubling or
    halving it every `steps_per_doubling` steps (all at once would turn the soft overlaps
    into a blast, or let the sample sag at once). show(current factor) is called after each
    step. Returns the final factor (`to`)."""
    from yade import O
    if not (factor > 0 and to > 0):
        raise ValueError(f"stiffness factors {factor} -> {to} are invalid: expected factors > 0")
    while abs(math.log(to / factor)) > 1e-12:
        step = min(2.0, max(0.5, to / factor))
        scale_contact_stiffness(step)
        factor *= step
        O.run(steps_per_doubling, True)
        if show:
            show(factor)
    return to


TRUE_WEIGHT_LABEL = "trueWeight"


def true_masses():
    """{body id: true mass [kg]} of the mass-scaled bodies (the TrueWeight engines' tables:
    the grains', and the grid's)."""
    from . import bonds
    out = {}
    for e in bonds.engines_of("TrueWeight"):
        out.update(zip(e.ids, e.trueMasses))
    return out


def scale_small_grain_masses(clump_ids, sizes_m, d50_m, gravity=(0, 0, -G)):
    """Mass scaling of the grains finer than d50: each clump of sieve size d < d50 gets its
    mass and inertia x (d50 / d)^3, so that its critical time step (sqrt(m / k), the same
    contact stiffness k whatever its size) is that of a d50 grain of its shape; the grains
    that carry the load, d50 and coarser, keep theirs. Their weight stays true: a TrueWeight
    engine (labelled trueWeight, before NewtonIntegrator) adds (m_true - m) g. Contacts'
    dashpot masses are refreshed. Returns what the summary states."""
    from yade import O, Vector3
    from yade.wrapper import TrueWeight
    from . import bonds
    if bonds.labelled(TRUE_WEIGHT_LABEL, required=False) is not None:
        raise RuntimeError("the grains' masses are scaled already (a TrueWeight engine labelled trueWeight is in O.engines)")
    ids, true, total, scaled_mass, top = [], [], 0.0, 0.0, 1.0
    for c, d in zip(clump_ids, sizes_m):
        st = O.bodies[c].state
        total += st.mass
        if d >= d50_m:
            continue
        f = (d50_m / d) ** 3
        ids.append(c)
        true.append(st.mass)
        scaled_mass += st.mass
        st.mass = st.mass * f
        st.inertia = st.inertia * f
        top = max(top, f)
    bonds.insert_before_integrator(TrueWeight(ids=ids, trueMasses=true, gravity=Vector3(*gravity), label=TRUE_WEIGHT_LABEL))
    bonds.refresh_effective_masses()
    return dict(mass_scaled_grains=len(ids), mass_scaled_share_of_mass=scaled_mass / total if total else 0.0,
                max_mass_scale=top)


def small_grain_true_weight():
    """The TrueWeight engine (labelled trueWeight) of the grains' mass scaling in O.engines,
    or None."""
    from . import bonds
    return bonds.labelled(TRUE_WEIGHT_LABEL, required=False)


def unscale_small_grain_masses():
    """Undo scale_small_grain_masses: every scaled grain gets its true mass back (its inertia
    in proportion) and the TrueWeight engine goes; contacts' dashpot masses are refreshed, and
    the time step is cut by sqrt(m_true / m) of the most scaled grain (a critical step goes as
    sqrt(m)) until the time stepper next computes it. Returns the number of grains restored
    (0 when none was scaled)."""
    from yade import O
    from . import bonds
    tw = small_grain_true_weight()
    if tw is None:
        return 0
    lightest = 1.0
    for c, m in zip(tw.ids, tw.trueMasses):
        st = O.bodies[c].state
        lightest = min(lightest, m / st.mass)
        st.inertia = st.inertia * (m / st.mass)
        st.mass = m
    O.dt = O.dt * math.sqrt(lightest)
    O.engines = [e for e in O.engines if e is not tw]
    bonds.refresh_effective_masses()
    return len(tw.ids)


def set_contact_damping(material_label, normal_ratio, shear_ratio=0.0):
    """The critical-damping ratios of the contact dashpots of material `material_label` (the
    grains'), on the material and on every existing contact (each takes the smaller of its
    bodies' ratios, as the contact law does: contacts with walls and grids, whose materials
    have none, stay undamped), with the contacts' masses refreshed."""
    from yade import O
    from . import bonds
    mats = [m for m in O.materials if m.label == material_label]
    if not mats:
        raise LookupError(f"no material labelled {material_label!r} in O.materials")
    for m in mats:
        m.normalDampingRatio, m.shearDampingRatio = normal_ratio, shear_ratio
    for i in O.interactions:
        if not i.isReal or not hasattr(i.phys, "normalDampingRatio"):
            continue
        m1, m2 = O.bodies[i.id1].material, O.bodies[i.id2].material
        i.phys.normalDampingRatio = min(m1.normalDampingRatio, m2.normalDampingRatio)
        i.phys.shearDampingRatio = min(m1.shearDampingRatio, m2.shearDampingRatio)
    bonds.refresh_effective_masses()


def set_grain_friction(material_id, friction):
    """Friction of the grain material and of every existing contact it takes part in."""
    from yade import O
    mat = O.materials[material_id]
    mat.frictionAngle = math.atan(friction)
    for I in O.interactions:
        if not I.isReal:
            continue
        m1, m2 = O.bodies[I.id1].material, O.bodies[I.id2].material
        I.phys.tangensOfFrictionAngle = math.tan(min(m1.frictionAngle, m2.frictionAngle))
