"""Figures, as PNG, from the package's CSV records alone."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .shearbox import read_record  # noqa: E402


def shear_curves(records, out_png, title=""):
    """Shear stress ratio and normal strain against shear strain, side by side (the paper's
    Figs. 7-8 layout). `records`: list of (csv_path, label)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for path, label in records:
        rows = read_record(path)
        es = [r["shear_strain"] * 100 for r in rows]
        a.plot(es, [r["stress_ratio"] for r in rows], marker="o", ms=3, label=label)
        b.plot(es, [r["normal_strain"] * 100 for r in rows], marker="o", ms=3, label=label)
    a.set_xlabel("shear strain $\\varepsilon_s$ (%)")
    a.set_ylabel("shear stress ratio $\\tau/\\sigma_n$")
    b.set_xlabel("shear strain $\\varepsilon_s$ (%)")
    b.set_ylabel("normal strain $\\varepsilon_n$ (%), compression positive")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend()
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
    return out_png
