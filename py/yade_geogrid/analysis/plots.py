"""Figures, as PNG, from the package's CSV records alone."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .records import read_shear_record  # noqa: E402


def _save(fig, out_png, title="", dpi=120, ax=None):
    """Title (on `ax`, else the figure), tight layout, PNG, close; returns the path."""
    if title:
        (ax.set_title if ax is not None else fig.suptitle)(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=dpi)
    plt.close(fig)
    return out_png


def _label_shear_axes(a, b, legend_size=None):
    """Labels, grid and legend of the tau/sigma_n (a) and eps_n (b) panels against eps_s."""
    a.set_xlabel("shear strain $\\varepsilon_s$ (%)")
    a.set_ylabel("shear stress ratio $\\tau/\\sigma_n$")
    b.set_xlabel("shear strain $\\varepsilon_s$ (%)")
    b.set_ylabel("normal strain $\\varepsilon_n$ (%), compression positive")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=legend_size)


def shear_curves(records, out_png, title=""):
    """Shear stress ratio and normal strain against shear strain, side by side (the paper's
    Figs. 7-8 layout). `records`: list of (csv_path, label)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for path, label in records:
        rows = read_shear_record(path)
        es = [r["shear_strain"] * 100 for r in rows]
        a.plot(es, [r["stress_ratio"] for r in rows], marker="o", ms=3, label=label)
        b.plot(es, [r["normal_strain"] * 100 for r in rows], marker="o", ms=3, label=label)
    _label_shear_axes(a, b)
    return _save(fig, out_png, title, dpi=120)


def shear_bands(groups, out_png, title=""):
    """Replicate mean (line) and min-max band over seeds of the shear stress ratio and the
    normal strain against shear strain (the paper's Figs. 6-10 with replicates). `groups`:
    list of (label, [csv_path of each seed]); curves are compared on the strains all of a
    group's records reach."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for k, (label, paths) in enumerate(groups):
        recs = [read_shear_record(p) for p in paths]
        end = min(r[-1]["shear_strain"] for r in recs)
        es = np.linspace(0.0, end, max(2, len(recs[0])))
        for ax, key, scale in ((a, "stress_ratio", 1.0), (b, "normal_strain", 100.0)):
            ys = np.array([np.interp(es, [row["shear_strain"] for row in r], [row[key] * scale for row in r])
                           for r in recs])
            ax.plot(es * 100, ys.mean(axis=0), color=f"C{k}", label=f"{label} (n={len(recs)})")
            if len(recs) > 1:
                ax.fill_between(es * 100, ys.min(axis=0), ys.max(axis=0), color=f"C{k}", alpha=0.25, lw=0)
    _label_shear_axes(a, b, legend_size=8)
    return _save(fig, out_png, title, dpi=120)


def fabric_evolution(records, out_png, title=""):
    """Principal fabric values F11 >= F22 >= F33 against shear strain (the paper's Fig. 11).
    `records`: list of (FabricTensorRecorder csv, label)."""
    from .records import read_fabric
    fig, ax = plt.subplots(figsize=(6, 4))
    styles = {"F11": "-", "F22": "--", "F33": ":"}
    for k, (path, label) in enumerate(records):
        d = read_fabric(path)
        es = np.asarray(d["shear_strain"]) * 100
        for comp, ls in styles.items():
            ax.plot(es, d[comp], ls, color=f"C{k}", label=f"{label} {comp}")
    ax.set_xlabel("shear strain $\\varepsilon_s$ (%)")
    ax.set_ylabel("principal fabric value [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=max(1, len(records)))
    return _save(fig, out_png, title, dpi=120, ax=ax)


def polar_rose(snapshots, out_png, title=""):
    """Polar histograms of contact normals with their Fourier fit (the paper's Fig. 12).
    `snapshots`: list of (snapshot from records.read_polar, label). theta = 0 is
    vertical (up), increasing clockwise towards +x (the shear direction, to the right)."""
    n = len(snapshots)
    fig, axes = plt.subplots(1, n, figsize=(4 * n, 4), subplot_kw={"projection": "polar"}, squeeze=False)
    for ax, (s, label) in zip(axes[0], snapshots):
        w = np.radians(s["bin_width_deg"])
        centres = np.radians(s["theta_min_deg"]) + w / 2
        share = s["counts"] / max(s["counts"].sum(), 1) / w  # density E(theta) [1/rad]
        ax.bar(centres, share, width=w, alpha=0.5, edgecolor="k", linewidth=0.3)
        t = np.linspace(0, 2 * np.pi, 361)
        a, tr = s["anisotropy"], np.radians(s["principal_direction_deg"])
        ax.plot(t, (1 + a * np.cos(2 * (t - tr))) / (2 * np.pi), "r-", lw=1.5)
        ax.plot([tr, tr + np.pi], [share.max()] * 2, "k--", lw=1)
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        ax.set_yticklabels([])
        ax.set_title(f"{label}\na = {a:.3f}, $\\theta_r$ = {s['principal_direction_deg']:.1f}°", fontsize=9)
    return _save(fig, out_png, title, dpi=120)


def force_profile(profiles, out_png, title=""):
    """Mean contact force against height (the paper's Fig. 9). `profiles`: list of
    (records.ForceProfile, label)."""
    fig, ax = plt.subplots(figsize=(4.5, 5))
    for prof, label in profiles:
        ax.plot(prof.mean_force_N, prof.z_centre_m * 1000, marker="o", ms=3, label=label)
    ax.set_xlabel("mean contact force (N)")
    ax.set_ylabel("height (mm)")
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, out_png, title, dpi=120, ax=ax)


def grid_strain_map(bond_strains, out_png, title="", field=None, component="exx"):
    """Strain on the grid geometry (the paper's Fig. 10): every bond drawn at its reference
    position coloured by its axial strain [%]; with `field` (micromechanics.StrainField)
    the nodal `component` is contoured instead, on the spheres' reference positions."""
    from matplotlib.collections import LineCollection
    fig, ax = plt.subplots(figsize=(6, 5))
    mid, d, l0 = bond_strains.midpoint_m, bond_strains.direction, bond_strains.length_m
    seg = np.stack([(mid - 0.5 * l0[:, None] * d)[:, :2], (mid + 0.5 * l0[:, None] * d)[:, :2]], axis=1) * 1000
    if field is None:
        lc = LineCollection(seg, array=bond_strains.strain * 100, cmap="viridis", linewidths=2)
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="bond axial strain (%)")
        avg = f"mean {bond_strains.average * 100:.3f} %, max {bond_strains.maximum * 100:.3f} %"
    else:
        v = getattr(field, component) * 100
        ok = np.isfinite(v)
        ax.add_collection(LineCollection(seg, colors="0.8", linewidths=0.5))
        sc = ax.scatter(field.positions_m[ok, 0] * 1000, field.positions_m[ok, 1] * 1000, c=v[ok], s=4, cmap="viridis")
        fig.colorbar(sc, ax=ax, label=f"$\\varepsilon_{{{component[1:]}}}$ (%)")
        avg = f"area mean {field.area_average(component) * 100:.3f} %, max {field.maximum(component) * 100:.3f} %"
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title((title + "\n" if title else "") + avg, fontsize=9)
    return _save(fig, out_png)


def gradation_curves(rows, curve, out_png, title=""):
    """Generated against target passing by mass, with the full lab curve of the brief (the
    paper's Fig. 1 equivalent). rows: (sieve mm, generated %, target %)."""
    from ..geometry import gradation
    fig, ax = plt.subplots(figsize=(6, 4))
    lab = gradation.lab_curve()
    d = np.exp(np.linspace(np.log(lab.d_min_mm), np.log(lab.d_max_mm), 200))
    ax.semilogx(d, lab.passing(d), "k:", label="lab curve (brief: d50 3.3 mm, Cu 16.3, Cc 1.3)")
    dt = np.exp(np.linspace(np.log(curve.d_min_mm), np.log(curve.d_max_mm), 200))
    ax.semilogx(dt, curve.passing(dt), "b-", label=f"target: truncated {curve.d_min_mm:g}-{curve.d_max_mm:g} mm")
    s = [r[0] for r in rows]
    ax.semilogx(s, [r[1] for r in rows], "ro", label="generated sample (by mass)")
    ax.set_xlabel("sieve size (mm)")
    ax.set_ylabel("passing (%)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    return _save(fig, out_png)


def grid_top_view(sheet, out_png, title=""):
    """Plan view of a grid sheet: every sphere as its disc (the paper's Fig. 3 equivalent);
    inset: one junction and its ribs."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    c, r = sheet.centres * 1000, sheet.radii * 1000
    L, W = (e * 1000 for e in sheet.extent_m)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5.5))
    node = sheet.nodes[np.argmin(np.linalg.norm(sheet.nodes * 1000 - [L / 2, W / 2], axis=1))] * 1000
    half = 0.6 * sheet.spec.pitch_mm
    for ax, (x0, x1, y0, y1) in ((a, (0, L, 0, W)), (b, (node[0] - half, node[0] + half, node[1] - half, node[1] + half))):
        sel = (c[:, 0] > x0 - 3) & (c[:, 0] < x1 + 3) & (c[:, 1] > y0 - 3) & (c[:, 1] < y1 + 3)
        ax.add_collection(PatchCollection([Circle((x, y), rr) for (x, y, _), rr in zip(c[sel], r[sel])],
                                          facecolor="0.55", edgecolor="k", linewidths=0.15))
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_xlabel("x, machine direction = shear direction (mm)")
        ax.set_ylabel("y (mm)")
    b.set_title("sphere diameters %.2f-%.2f mm" % (2 * r.min(), 2 * r.max()))
    return _save(fig, out_png, title or f"{sheet.spec.name}: {sheet.n_spheres} spheres", dpi=130)


def tensile_curves(curves, out_png, title=""):
    """Tension per metre against strain of DEM tensile tests with Table 1's targets (the
    paper's Fig. 4). `curves`: list of (strain list, tension kN/m list, label, spec)."""
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for k, (strain, tension, label, spec) in enumerate(curves):
        line, = ax.plot([100 * e for e in strain], tension, label=f"DEM {label}")
        col = line.get_color()
        ax.plot([5], [spec.tension_5pct_kN_m], marker="o", color=col, ls="none",
                label=f"{spec.name} Table 1: {spec.tension_5pct_kN_m} kN/m at 5 %")
        ax.axhline(spec.ultimate_kN_m, color=col, ls=":", lw=1, label=f"{spec.name} Table 1 ultimate {spec.ultimate_kN_m} kN/m")
    ax.set_xlabel("tensile strain (%)")
    ax.set_ylabel("tension (kN/m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, out_png, title, dpi=130, ax=ax)
