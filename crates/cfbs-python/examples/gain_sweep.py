"""A gain sweep: one gain over a range, what is certified and what the missions do.

For each value of the AUV's horizontal position gain ``k_ne`` (the gains file's
``[auv] k_ne``), the script

1. certifies the gains (``cfbs.certify``) and re-checks the certificate exactly
   (``cfbs.check``): B1's certified decay rate ``alpha`` and ISS gain ``gamma``, exact
   fractions, from the ``auv/B1/dissipation`` claim;
2. flies the triangle under field conditions (``scenarios/auv_triangle_field.toml``:
   80 % thrust, current, noise, 10 % model error) with those gains (``cfbs.run``): the
   verdict and B1's worst horizontal and depth tracking errors;

and draws the rate, the ISS gain and the errors against the gain into one figure.

Run from the repository's root (the paths are relative to it)::

    python crates/cfbs-python/examples/gain_sweep.py --out gain_sweep.png
"""

from __future__ import annotations

import argparse
import re
import shutil
import tempfile
from pathlib import Path

import cfbs


def gains_with(text: str, k_ne: float) -> str:
    """The gains file ``text`` with ``[auv] k_ne`` set to ``k_ne``."""
    out, n = re.subn(r"(?m)^k_ne = .*$", f"k_ne = {k_ne!r}", text, count=1)
    if n != 1:
        raise ValueError("the gains file has no [auv] k_ne line")
    return out


def sweep(values, scenario: Path, gains: Path, vehicle: Path):
    """One row per gain: (k_ne, alpha, gamma, verdict, horizontal m, depth m)."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "vehicles").mkdir()
        (folder / "gains").mkdir()
        shutil.copy(vehicle, folder / "vehicles" / vehicle.name)
        mission = scenario.read_text()
        mission = mission.replace(f'gains = "gains/{gains.name}"', 'gains = "gains/sweep.toml"')
        (folder / "mission.toml").write_text(mission)
        base = gains.read_text()
        for k in values:
            text = gains_with(base, k)
            (folder / "gains" / "sweep.toml").write_text(text)
            certificate = cfbs.certify(folder / "gains" / "sweep.toml")
            rechecked = cfbs.check(certificate)
            claim = next(c for c in rechecked.claims if c.id == "auv/B1/dissipation")
            run = cfbs.run(folder / "mission.toml", trace_period=0.5)
            b1 = run.report["mission"]["tracking"]["B1"]
            rows.append(
                (
                    k,
                    claim.rate,
                    claim.gamma,
                    run.verdict if rechecked.passed else "not certified",
                    b1["horizontal_m"]["max"],
                    b1["depth_m"]["max"],
                )
            )
            print(
                f"k_ne = {k:<5}  alpha = {claim.rate} ({float(claim.rate):.4f})  gamma = {float(claim.gamma):.4f}  "
                f"{run.verdict:<12}  worst horizontal {b1['horizontal_m']['max']:.3f} m, depth {b1['depth_m']['max']:.3f} m"
            )
    return rows


def draw(rows, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = [r[0] for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    top.plot(k, [float(r[1]) for r in rows], "o-", label="certified decay rate alpha (1/s)")
    top.set_ylabel("alpha (1/s)")
    gamma = top.twinx()
    gamma.plot(k, [float(r[2]) for r in rows], "s--", color="tab:red", label="ISS gain gamma")
    gamma.set_ylabel("gamma")
    top.set_title("B1 under field conditions: certified, and flown")
    lines = top.get_legend_handles_labels()
    more = gamma.get_legend_handles_labels()
    top.legend(lines[0] + more[0], lines[1] + more[1], loc="best")
    bottom.plot(k, [r[4] for r in rows], "o-", label="worst horizontal error (m)")
    bottom.plot(k, [r[5] for r in rows], "s-", label="worst depth error (m)")
    for x, r in zip(k, rows):
        bottom.annotate(r[3], (x, r[4]), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=8)
    bottom.set_yscale("log")
    bottom.set_xlabel("k_ne")
    bottom.set_ylabel("m (log scale)")
    bottom.legend(loc="best")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"figure -> {out}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--values", type=float, nargs="+", default=[0.1, 0.15, 0.2, 0.25, 0.3, 0.4])
    p.add_argument("--scenario", type=Path, default=Path("scenarios/auv_triangle_field.toml"))
    p.add_argument("--gains", type=Path, default=Path("scenarios/gains/paper.toml"))
    p.add_argument("--vehicle", type=Path, default=Path("scenarios/vehicles/cetus2.toml"))
    p.add_argument("--out", type=Path, default=Path("gain_sweep.png"))
    a = p.parse_args()
    draw(sweep(a.values, a.scenario, a.gains, a.vehicle), a.out)


if __name__ == "__main__":
    main()
