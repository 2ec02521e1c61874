"""The Morris et al. (1997) Poiseuille benchmark at three particle counts,
each particle's velocity against the analytic start-up flow, and the L2 error's
convergence with resolution.

The profiles are compared during the start-up, at t = 0.2 s (0.2 L^2/nu),
where the error is the spatial discretisation's and falls as dx^2; near the
steady state (the case's own end, t = 1 s) it settles on a floor of about
5e-5 of the peak at every resolution.

    python examples/poiseuille_profiles.py [--out DIR] [--particles 300 1000 3000] [--check]

Writes DIR/poiseuille_profiles.png (matplotlib, no display needed) and
prints one line per particle count.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # headless: a file, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sph_tube  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/python"))
    parser.add_argument("--particles", type=int, nargs="+", default=[300, 1000, 3000])
    parser.add_argument(
        "--check",
        action="store_true",
        help="exit 1 unless the error falls at second order (the scheme's order on this lattice)",
    )
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    errors = []
    for n in args.particles:
        scene = sph_tube.load(
            "poiseuille", particles=n, overrides={"time.end": 0.2, "probes.error_times": [0.1]}
        )
        sim = sph_tube.Simulation(scene)
        sim.run()
        x, v = sim.positions, sim.velocities
        exact = sim.reference_velocity(x)
        peak = np.abs(exact[:, 0]).max()
        l2 = np.sqrt(np.mean((v[:, 0] - exact[:, 0]) ** 2)) / peak
        errors.append((len(sim), l2))
        print(f"{len(sim):5d} particles, {sim.steps:6d} steps to t = {sim.time:.3f} s: L2 {l2:.3e}")
        ax.plot(x[:, 1] * 1e3, v[:, 0] * 1e6, ".", ms=2, label=f"SPH, {len(sim)} particles")

    # The analytic profile at the end time, on a fine line across the channel.
    width = scene.check()["derived"]["channel_width"]
    y = np.linspace(0.0, width, 201)
    line = sim.reference_velocity(np.column_stack([np.zeros_like(y), y]))
    ax.plot(y * 1e3, line[:, 0] * 1e6, "k-", lw=1, label="analytic (Morris et al. 1997)")
    ax.set_xlabel("y (mm)")
    ax.set_ylabel("u (µm/s)")
    ax.set_title(f"Poiseuille start-up at t = {sim.time:.2f} s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = args.out / "poiseuille_profiles.png"
    fig.savefig(png, dpi=120)

    orders = []
    for (n0, e0), (n1, e1) in zip(errors, errors[1:]):
        # L2 ~ dx^p and dx ~ n^(-1/2) in 2D.
        orders.append(2.0 * np.log(e0 / e1) / np.log(n1 / n0))
        print(f"order of convergence {n0} -> {n1}: {orders[-1]:.2f}")
    print(f"wrote {png}")
    if args.check and not all(p > 1.8 for p in orders):
        raise SystemExit(f"the error does not fall at second order: {orders}")


if __name__ == "__main__":
    main()
