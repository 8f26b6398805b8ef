"""Engines and helpers for assemblies of spheres joined by parallel bonds."""
from yade import O
from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, Ig2_Box_Sphere_ScGeom,
                          Ig2_Sphere_Sphere_ScGeomNoIncrement, InteractionLoop, PrefetchingInteractionLoop,
                          Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys,
                          ClumpNewtonIntegrator, Law2_ScGeom6D_ParallelBondPhys_ParallelBond,
                          NewtonIntegrator, PyRunner, VerletInsertionSortCollider)


def engines(damping=0.0, gravity=(0, 0, 0), extra=()):
    """The engine list of a scene using the parallel-bond law.

    damping   NewtonIntegrator's local (non-viscous) damping [-]; 0 for dynamics
    gravity   [m/s^2]
    extra     engines inserted between the interaction loop and the integrator
    Geometry, physics and law functors are labelled ``ig2ss``, ``ip2pb``, ``law2pb``; the
    sphere bounding functor ``bo1s``; the collider ``collider``.

    The collider is this package's VerletInsertionSortCollider: YADE's InsertionSortCollider
    that keeps out of the interaction container the sphere pairs whose boxes overlap but
    which cannot touch before it runs again (the same contacts and forces, fewer pairs for
    the interaction loop to visit). In a scene of one's own, use it wherever
    InsertionSortCollider would go, with the same arguments. The sphere-sphere geometry is
    Ig2_Sphere_Sphere_ScGeomNoIncrement: YADE's Ig2_Sphere_Sphere_ScGeom without the shear
    increment the parallel-bond law does not read. The integrator is ClumpNewtonIntegrator,
    labelled ``newton``: YADE's NewtonIntegrator (the same motion to the last bit, the same
    attributes) over a flat list of the bodies it moves and of each clump's members; in a
    scene of one's own, use it wherever NewtonIntegrator would go. The interaction loop is
    PrefetchingInteractionLoop: YADE's InteractionLoop (the same functors, the same forces
    to the last bit) asking for each interaction's memory a few interactions ahead; in a
    scene of one's own, construct it as InteractionLoop, or use replace_interaction_loop().
    """
    return [
        ForceResetter(),
        VerletInsertionSortCollider([Bo1_Sphere_Aabb(label="bo1s"), Bo1_Box_Aabb()], label="collider"),
        PrefetchingInteractionLoop(
            [Ig2_Sphere_Sphere_ScGeomNoIncrement(label="ig2ss"), Ig2_Box_Sphere_ScGeom()],
            [Ip2_ParallelBondMat_ParallelBondMat_ParallelBondPhys(label="ip2pb")],
            [Law2_ScGeom6D_ParallelBondPhys_ParallelBond(label="law2pb")]),
        *extra,
        ClumpNewtonIntegrator(damping=damping, gravity=gravity, label="newton"),
    ]


def bond_all(gap_factor=1.001):
    """Bond every pair of bondable spheres that touch or lie within a gap.

    gap_factor  interaction-detection factor (>= 1) of the sphere-sphere geometry: spheres
                whose centres are closer than gap_factor * (R1 + R2) are bonded. The default
                1.001 bonds spheres that touch (exactly touching spheres have no overlap, and
                YADE creates no contact for them with a factor of 1).
    Runs one step with Ip2's ``setBondsNow``; detection factors are restored afterwards, and
    the bonded interactions persist since a bonded interaction is never erased.
    Returns the number of bonded interactions in the scene.
    """
    if not gap_factor >= 1.0:
        raise ValueError(f"gap_factor = {gap_factor} is invalid: expected a value >= 1")
    ig2, bo1, ip2 = labelled("ig2ss"), labelled("bo1s"), labelled("ip2pb")
    old = (ig2.interactionDetectionFactor, bo1.aabbEnlargeFactor)
    ig2.interactionDetectionFactor = gap_factor
    bo1.aabbEnlargeFactor = gap_factor
    ip2.setBondsNow = True
    O.step()
    ig2.interactionDetectionFactor, bo1.aabbEnlargeFactor = old
    return count_bonds()


def insert_before_integrator(engine):
    """Insert `engine` into O.engines just before the NewtonIntegrator, which must be last
    (as in every engine list this package builds). Returns the engine."""
    if not O.engines or not isinstance(O.engines[-1], NewtonIntegrator):
        raise ValueError("O.engines does not end with a NewtonIntegrator: insert the engine where it belongs by hand")
    O.engines = O.engines[:-1] + [engine, O.engines[-1]]
    return engine


_INTEGRATOR_ATTRS = ("damping", "gravity", "exactAsphericalRot", "rotAlgorithm", "normalizeEvery", "niterOmelyan1998",
                     "warnNoForceReset", "kinSplit", "dampGravity", "mask", "label", "dead")


def _replace_engine(base, kind, make):
    """Put make(old, cls) in place of the one engine of O.engines that is a `base`, cls being
    `kind` (a class or its name); returns the new engine."""
    import yade.wrapper
    cls = getattr(yade.wrapper, kind) if isinstance(kind, str) else kind
    eng = list(O.engines)
    found = [i for i, e in enumerate(eng) if isinstance(e, base)]
    if len(found) != 1:
        raise ValueError(f"O.engines holds {len(found)} {base.__name__}s: expected exactly one to replace")
    eng[found[0]] = new = make(eng[found[0]], cls)
    O.engines = eng
    return new


def replace_integrator(kind=ClumpNewtonIntegrator):
    """Put a new integrator of class `kind` (this package's ClumpNewtonIntegrator, or YADE's
    NewtonIntegrator; a class or its name) in place of the scene's NewtonIntegrator (of
    either class), with the same attributes, and point the scene's colliders at it: a
    collider keeps the integrator it found at its first run, and would otherwise go on
    reading the maximum displacement of one no longer stepping (never again, or at every
    step). Returns the new integrator. Use it to give a scene of one's own the package's
    integrator: ``bonds.replace_integrator()``."""
    import yade.wrapper
    new = _replace_engine(NewtonIntegrator, kind, lambda old, cls: cls(**{a: getattr(old, a) for a in _INTEGRATOR_ATTRS}))
    for e in O.engines:
        if isinstance(e, yade.wrapper.InsertionSortCollider):
            e.newton = new
    return new


def replace_interaction_loop(kind=PrefetchingInteractionLoop):
    """Put a new interaction loop of class `kind` (this package's PrefetchingInteractionLoop,
    or YADE's InteractionLoop; a class or its name) in place of the scene's InteractionLoop
    (of either class), with the same functors (the same objects, labels kept) and
    attributes. Returns the new loop."""
    def make(old, cls):
        new = cls(list(old.geomDispatcher.functors), list(old.physDispatcher.functors), list(old.lawDispatcher.functors))
        for a in ("callbacks", "loopOnSortedInteractions", "label", "dead", "ompThreads"):
            setattr(new, a, getattr(old, a))
        return new
    return _replace_engine(InteractionLoop, kind, make)


def count_bonds():
    """Number of intact parallel bonds in the scene."""
    return sum(1 for i in O.interactions if i.isReal and getattr(i.phys, "pbState", 0) == 3)


def engines_of(kind):
    """The engines of O.engines that are instances of `kind` (a YADE class, or its name), in
    their order: the one way the package finds an engine by its class (labelled: by label)."""
    import yade.wrapper
    cls = getattr(yade.wrapper, kind) if isinstance(kind, str) else kind
    return [e for e in O.engines if isinstance(e, cls)]


def labelled(label, required=True):
    """The engine of O.engines, or the functor of one of its dispatchers, labelled `label`:
    the one way the package finds an engine by its label (engines_of: by its class).
    LookupError when there is none, or None with required=False."""
    for e in O.engines:
        if getattr(e, "label", "") == label:
            return e
        for attr in ("geomDispatcher", "physDispatcher", "lawDispatcher", "boundDispatcher"):
            d = getattr(e, attr, None)
            for f in (getattr(d, "functors", None) or []):
                if f.label == label:
                    return f
    if not required:
        return None
    raise LookupError(f"no engine or functor labelled '{label}' in O.engines; build them with bonds.engines()")


def remove_labelled(*labels):
    """Take the engines labelled with any of `labels` out of O.engines; returns how many."""
    kept = [e for e in O.engines if getattr(e, "label", "") not in labels]
    n = len(O.engines) - len(kept)
    O.engines = kept
    return n


def _inertial_mass(b):
    """The mass with which body b resists a contact force [kg]: its clump's for a clump
    member, infinite for a body that is not dynamic or whose translations are blocked (as
    the contact law's Ip2 counts it)."""
    import math
    if b.isClumpMember:
        b = O.bodies[b.clumpId]
    if not b.dynamic or all(c in b.state.blockedDOFs for c in "xyz"):
        return math.inf
    return b.state.mass


def refresh_effective_masses():
    """Set every contact's effectiveMass (its dashpots' mass) anew from the bodies' current
    masses, after masses have changed (mass scaling, a grid released). Returns the number of
    contacts updated (those with a dashpot)."""
    import math
    n = 0
    for i in O.interactions:
        ph = i.phys
        if ph is None or not (getattr(ph, "normalDampingRatio", 0) > 0 or getattr(ph, "shearDampingRatio", 0) > 0):
            continue
        m1, m2 = _inertial_mass(O.bodies[i.id1]), _inertial_mass(O.bodies[i.id2])
        if math.isinf(m1):
            ph.effectiveMass = 0.0 if math.isinf(m2) else m2
        else:
            ph.effectiveMass = m1 if math.isinf(m2) else m1 * m2 / (m1 + m2)
        n += 1
    return n


def dashpot_step_factor():
    """sqrt(1 + zeta^2) - zeta for the largest dashpot ratio of the scene's materials: the
    factor by which the dashpots shorten the critical time step (1 without dashpots)."""
    from .materials import critical_step_factor
    z = max([max(getattr(m, "normalDampingRatio", 0.0), getattr(m, "shearDampingRatio", 0.0)) for m in O.materials],
            default=0.0)
    return critical_step_factor(z)


def pyrunner(fn, iter_period, label=None, initial_run=False):
    """A PyRunner calling the Python callable `fn` every `iter_period` steps.

    PyRunner runs a command string in YADE's namespace, so `fn` is published in builtins
    under a private name. The label must differ from that name: YADE publishes labelled
    engines in builtins too, and the engine would then call itself."""
    import builtins
    name = f"_geogrid_fn_{id(fn)}"
    setattr(builtins, name, fn)
    extra = {} if label is None else {"label": label}
    if label == name:
        raise ValueError(f"label {label!r} is invalid: expected a name other than the callable's")
    return PyRunner(command=f"{name}()", iterPeriod=iter_period, initRun=initial_run, **extra)
