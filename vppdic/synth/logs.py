"""What the virtual lab writes besides images: load-frame, pressure and video-gauge logs.

Pure functions building the tables (numpy in, text out); the synth stage writes them.
Load-frame CSV: Instron-Bluehill-like (metadata ``key,value[,unit]`` lines, blank line,
``Time,Extension,Load``, ``(s),(mm),(N)``, quoted numbers with thousands separators).
"""
from __future__ import annotations

import numpy as np

from vppdic.synth.beam import BeamKinematics
from vppdic.synth.history import BeamTest


def _q(value: float, decimals: int) -> str:
    return f'"{value:,.{decimals}f}"'


def load_log_csv(time_s, extension_mm, load_N, metadata: dict[str, tuple]) -> str:
    """Bluehill-like CSV text. ``metadata`` maps key -> (value,) or (value, unit)."""
    lines = [",".join([k, *[str(x) for x in v]]) for k, v in metadata.items()]
    lines += ["", "Time,Extension,Load", "(s),(mm),(N)"]
    lines += [f"{_q(t, 3)},{_q(e, 5)},{_q(p, 4)}" for t, e, p in zip(time_s, extension_mm, load_N)]
    return "\n".join(lines) + "\n"


def pressure_csv(time_s, vacuum_kPa) -> str:
    lines = ["Time (s),Vacuum (kPa)"]
    lines += [f"{t:.3f},{p:.4f}" for t, p in zip(time_s, vacuum_kPa)]
    return "\n".join(lines) + "\n"


def gauge_strain(kin: BeamKinematics, y_mm: float, x_from_mm: float, x_to_mm: float) -> float:
    """Engineering strain between two material points of the line y = y_mm (exact field)."""
    x = np.array([x_from_mm, x_to_mm])
    u, v = kin.displacement_mm(x, np.full(2, y_mm))
    L0 = x_to_mm - x_from_mm
    return float(np.hypot(L0 + u[1] - u[0], v[1] - v[0]) / L0 - 1.0)


def video_gauge_table(test: BeamTest, time_s, y_mm, x_from_mm, x_to_mm, noise, rng):
    """Columns (top, middle, bottom) of gauge strain at times ``time_s`` plus Gaussian noise."""
    out = np.empty((len(time_s), len(y_mm)))
    for i, kin in enumerate(test.kinematics_many(time_s)):
        out[i] = [gauge_strain(kin, y, x_from_mm, x_to_mm) for y in y_mm]
    return out + noise * rng.standard_normal(out.shape)


def video_gauge_csv(time_s, strains) -> str:
    lines = ['Time (s),Top strain,Middle strain,Bottom strain']
    lines += [f"{t:.3f}," + ",".join(f"{s:.7f}" for s in row) for t, row in zip(time_s, strains)]
    return "\n".join(lines) + "\n"
