"""The workspace singularity map of `lynx-qp map`: the best smallest singular value of the Lynx's
position Jacobian over the vertical slice y = 0, as data and a heat map."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .._outputs import check_owned, replace_folder
from ..lynx import lynx
from ..singularity import singular_values


def singularity_map(resolution: int = 120, samples: int = 60) -> dict[str, np.ndarray]:
    """The best smallest singular value of the position Jacobian over the vertical slice y = 0.

    Grids the pitch joints q1, q2, q3 (`samples` values each, within the limits; base and roll
    at 0), computes every configuration's end-effector position and the smallest singular value
    of its 3 x 5 position Jacobian (batched), and keeps per pixel of a `resolution` x
    `resolution` grid of (x, z) [m] the largest value reached there (the best conditioning any
    configuration offers at that point; NaN where no configuration reaches). Returns x (R,),
    z (R,) pixel centres [m] and sigma (R, R) [m/rad], rows z, columns x.
    """
    robot = lynx()
    axes = [np.linspace(robot.q_min[j], robot.q_max[j], samples) for j in (1, 2, 3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    Q = np.zeros((len(grid), robot.n))
    Q[:, 1:4] = grid
    sigma = np.empty(len(Q))
    points = np.empty((len(Q), 3))
    for start in range(0, len(Q), 20_000):  # batched, in chunks that stay in cache
        rows = slice(start, start + 20_000)
        T = robot.fk(Q[rows])
        points[rows] = T[:, :3, 3]
        sigma[rows] = singular_values(robot.jacobian(Q[rows])[:, :3, :])[:, -1]
    reach = 0.0762 + 0.14605 + 0.187325 + 0.068
    x = np.linspace(-reach, reach, resolution)
    z = np.linspace(0.0762 - reach, 0.0762 + reach, resolution)
    ix = np.clip(np.round((points[:, 0] - x[0]) / (x[1] - x[0])).astype(int), 0, resolution - 1)
    iz = np.clip(np.round((points[:, 2] - z[0]) / (z[1] - z[0])).astype(int), 0, resolution - 1)
    best = np.full((resolution, resolution), -np.inf)
    np.maximum.at(best, (iz, ix), sigma)
    best[np.isinf(best)] = np.nan
    return {"x": x, "z": z, "sigma": best}


def map_figure(data: dict[str, np.ndarray]) -> Any:
    """The heat map of `data` (singularity_map's) as a matplotlib Figure: sigma over (x, z) [m],
    the singular families drawn over it (full stretch, over the base axis, straight up)."""
    from matplotlib.figure import Figure

    x, z, sigma = data["x"], data["z"], data["sigma"]
    fig = Figure(figsize=(7, 6), dpi=110)
    ax = fig.subplots()
    image = ax.pcolormesh(x, z, sigma, shading="nearest", cmap="viridis")
    fig.colorbar(image, ax=ax, label="best smallest singular value of J_p [m/rad]")
    shoulder, reach = 0.0762, 0.14605 + 0.187325 + 0.068
    angle = np.linspace(0, 2 * np.pi, 200)
    ax.plot(reach * np.cos(angle), shoulder + reach * np.sin(angle), "k--", lw=1, label="full stretch (elbow)")
    ax.axvline(0.0, color="r", ls=":", lw=1.5, label="over the base axis (shoulder)")
    ax.plot([0.0], [0.477575], "r*", ms=10, label="straight up: q = [0, 0, -pi/2, 0, 0]")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (y = 0)")
    ax.set_ylabel("z [m]")
    ax.set_title("Lynx, vertical slice y = 0: best sigma_min of the position Jacobian", fontsize=10)
    ax.legend(loc="lower left", fontsize=7)
    return fig


def write_map(data: dict[str, np.ndarray], folder: Path) -> list[Path]:
    """singularity_map.png (map_figure) and singularity_map.npz/.csv (x, z [m], sigma [m/rad])."""
    x, z, sigma = data["x"], data["z"], data["sigma"]
    npz = folder / "singularity_map.npz"
    np.savez_compressed(npz, x=x, z=z, sigma=sigma)
    csv = folder / "singularity_map.csv"
    X, Z = np.meshgrid(x, z)
    table = np.column_stack([X.ravel(), Z.ravel(), sigma.ravel()])
    np.savetxt(csv, table, fmt="%.6g", delimiter=",", header="x_m,z_m,sigma_min_m_per_rad", comments="")
    png = folder / "singularity_map.png"
    map_figure(data).savefig(png)
    return [png, npz, csv]


def map_into(out: Path, resolution: int = 120) -> list[Path]:
    """`lynx-qp map`: the map at `resolution` written into `out` (replaced only if lynx-qp wrote
    it); the files written, in `out`."""
    folder = check_owned(out, "map")
    data = singularity_map(resolution)
    names: list[str] = []
    replace_folder(folder, "map", lambda staging: names.extend(path.name for path in write_map(data, staging)))
    return [folder / name for name in names]
