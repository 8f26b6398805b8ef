"""A geogrid dropped into a plain YADE scene of one's own: a square sheet of one of the three
grids, its edge spheres held, and a ball of subballast (Table 3's material) set down on its
middle under gravity. The recipe is the five calls marked (1)-(5); the rest is the scene and
what it prints.

Run:  scripts/yade -n -x examples/grid_in_your_scene.py [GRID] [SIDE_MM] [BALL_MM] [MAX_STEPS]
      GRID: BG1 (default), BG2 or TG3; SIDE_MM: the sheet's side (default 2.25 pitches of
      the grid); BALL_MM: the ball's diameter (default 1.125 x the grid's aperture); MAX_STEPS:
      the most steps it runs (default 400,000; it says so if it stops short of rest).

It runs to rest (local damping 0.8: a static answer, not the dynamics) and prints, every
2,000 steps, the ball's drop, YADE's unbalanced force and the free bodies' summed vertical
resultant, then the sag under the ball, the number of bonds (all intact) and the vertical
equilibrium: the held spheres' reaction against the weight of the ball and of the free
part of the sheet. Their difference is the
free bodies' summed resultant (each contact's force acts on its two bodies equal and
opposite), which the rest criterion bounds at 1 % of the weight.
"""
import math
import sys
import time

import numpy as np

from yade import O, utils

from yade_geogrid.geometry import sheets
from yade_geogrid.scene import bonds, materials
from yade_geogrid.procedures import grids

name = sys.argv[1] if len(sys.argv) > 1 else "BG1"
spec = sheets.grid(name)                  # ValueError naming the grid if it is unknown
p = spec.pitch_mm
side_mm = float(sys.argv[2]) if len(sys.argv) > 2 else 2.25 * p
ball_mm = float(sys.argv[3]) if len(sys.argv) > 3 else 1.125 * spec.aperture_mm
max_steps = int(sys.argv[4]) if len(sys.argv) > 4 else 400000
if not max_steps >= 2000:
    sys.exit(f"grid_in_your_scene.py: MAX_STEPS {max_steps} is invalid: expected at least 2000")
if not side_mm > 2 * p:
    sys.exit(f"grid_in_your_scene.py: side {side_mm} mm is invalid: expected more than 2 pitches ({2 * p:.1f} mm)")
if not spec.aperture_mm < ball_mm < side_mm / 2:
    sys.exit(f"grid_in_your_scene.py: ball diameter {ball_mm} mm is invalid: expected more than the aperture "
             f"({spec.aperture_mm} mm, or it falls through) and less than half the side ({side_mm / 2} mm)")
HOLD_MM = 5.0          # spheres whose centre is within this of the sheet's edge are held
MASS_SCALE = 100.0     # the sheet's mass scaling (grids.scale_grid_mass)
DAMPING = 0.8          # NewtonIntegrator's local damping: a static answer is sought, not the dynamics
G = 9.81
t0 = time.time()

O.reset()
# (1) the engines of a scene with parallel bonds (YADE's collider, ScGeom and Newton; this
#     package's Ip2/Law2); any engine list with those functors will do
O.engines = bonds.engines(damping=DAMPING, gravity=(0, 0, -G))
# (2) the sheet's spheres: the middle of the sheet is the middle of an aperture, so that the
#     ball rests on the ribs around it
centre = (p / 2, p / 2) if spec.structure == "biaxial" else (p / 2, p * math.sqrt(3) / 6)
sheet = sheets.build_sheet(spec, side_mm, side_mm, origin_mm=(side_mm / 2 - centre[0], side_mm / 2 - centre[1]))
# (3) into the scene at z = 0, with Table 2's material and the saved calibrated bond stiffness
gb = grids.add_sheet(sheet, z_m=0.0)
# (4) bond every touching pair (one step); raises if the sheet would fall in pieces
n_bonds = grids.bond_sheet(gb)
# (5) the time step of the bonded sheet, its spheres' masses scaled up (their weight kept
#     true) so that it is MASS_SCALE^0.5 x longer: a static answer does not depend on the
#     masses; 0.6 instead of 0.8 leaves room for the ball's contacts, which stiffen the few
#     spheres under it (not counted by bonded_timestep)
grids.scale_grid_mass(gb.ids, MASS_SCALE)
O.dt = grids.bonded_timestep(gb.ids, safety=0.6)

half = side_mm / 2e3
held = [i for i, (x, y, _) in zip(gb.ids, sheet.centres) if min(x, y, 2 * half - x, 2 * half - y) < HOLD_MM / 1e3]
is_held = set(held)
for i in held:
    O.bodies[i].state.blockedDOFs = "xyzXYZ"
stone = O.materials.append(materials.make_material(materials.SUBBALLAST, label="subballast"))
r_ball = ball_mm / 2e3
# the lowest height at which the ball, over the middle, overlaps no sphere: it rests on the
# ribs around the aperture from the start
d2 = (sheet.centres[:, 0] - half) ** 2 + (sheet.centres[:, 1] - half) ** 2
reach = (r_ball + sheet.radii) ** 2 - d2
z_ball = float(np.max(sheet.centres[reach > 0, 2] + np.sqrt(reach[reach > 0])))
ball = O.bodies.append(utils.sphere((half, half, z_ball + 1e-6), r_ball, material=stone))
free = [i for i in gb.ids if i not in is_held]
# the true weight: the sheet's spheres weigh their true mass, whatever their inertia
true_mass = sum(O.bodies[i].state.mass for i in free) / MASS_SCALE
weight = G * (O.bodies[ball].state.mass + true_mass)
print(f"{name}: {len(gb.ids)} spheres ({len(held)} held), {n_bonds} bonds; ball {ball_mm:.1f} mm, "
      f"{O.bodies[ball].state.mass:.3f} kg; dt {O.dt:.3g} s", flush=True)


def vertical_contact_force(on):
    """The vertical force [N] on the bodies `on` (a set of ids) from their contacts with the
    other bodies (a ParallelBondPhys holds the force on its second body; O.forces would add
    the sheet's weight correction, see (5))."""
    total = 0.0
    for I in O.interactions:
        if I.isReal and (I.id1 in on) != (I.id2 in on):
            f2 = (I.phys.normalForce + I.phys.shearForce)[2]
            total += f2 if I.id2 in on else -f2
    return total


def vertical_residual():
    """The sum of the free bodies' vertical resultants [N] (contacts, the sheet's weight
    correction and NewtonIntegrator's gravity on the scaled masses): zero at rest."""
    return sum(O.forces.f(i)[2] - O.bodies[i].state.mass * G for i in free + [ball])


# At rest: YADE's unbalanced force (mean resultant over mean contact force, the latter large
# in a bonded sheet) below 1e-3, the free bodies' summed vertical resultant below 1 % of
# their weight (the unbalanced force alone lets a slow mode of the sheet carry a few per
# cent of it), and the ball slower than 1 mm/s (so that the resultant is not small only
# because that mode is passing through its equilibrium; it sinks at some 20 mm/s at first).
z0 = O.bodies[ball].state.pos[2]
steps, at_rest = 0, False
while steps < max_steps and not at_rest:
    O.run(2000, True)
    steps += 2000
    unbalanced, residual = utils.unbalancedForce(), vertical_residual()
    drop = z0 - O.bodies[ball].state.pos[2]
    print(f"  step {steps:6d}  ball drop {1e3 * drop:7.3f} mm  "
          f"unbalanced force {unbalanced:.2e}  vertical resultant {residual / weight:+.2e} of the weight", flush=True)
    at_rest = unbalanced < 1e-3 and O.bodies[ball].state.vel.norm() < 1e-3 and abs(residual) < 0.01 * weight

reaction = vertical_contact_force(is_held)      # on the held spheres, from the free ones
sag = -min(O.bodies[i].state.pos[2] for i in free)
print(("at rest" if at_rest else "NOT at rest (the figures below are not those of a state at rest)")
      + f" after {steps} steps ({time.time() - t0:.0f} s): ball drop {1e3 * drop:.3f} mm, "
      f"sag of the sheet {1e3 * sag:.3f} mm, "
      f"{bonds.count_bonds()} of {n_bonds} bonds intact")
print(f"vertical equilibrium: reactions of the held spheres {-reaction:.4f} N, weight of the ball and the free "
      f"sheet {weight:.4f} N (ratio {-reaction / weight:.4f}); the free bodies' summed resultant {residual:+.4f} N, which is "
      "their difference (action and reaction in every contact)")
