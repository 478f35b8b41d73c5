"""Load history of the virtual four-point-bending test: loading, hold, elastic unloading.

The crosshead (= load point, Sec. II) moves at a constant rate to ``max_crosshead_mm``, holds
for ``hold_s`` and returns at the same rate. Loading follows the calibrated section law
exactly (:mod:`vppdic.synth.beam`). On unloading every section unloads elastically with slope
EI_i from its own peak moment, kappa(x) = kappa_peak(x) - (M_peak(x) - M(x)) / EI_i, which by
superposition gives delta_a = delta_peak - (P_peak - P) a^2 (3L - 4a) / (12 EI_i) exactly; the
log ends when the load returns to zero. Neutral-axis shift and thinning are frozen at their
peak values while unloading.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vppdic.mechanics import fourpoint
from vppdic.synth import beam as _beam


@dataclass(frozen=True)
class BeamTest:
    law: _beam.SectionLaw
    geometry: _beam.FourPoint
    height_mm: float
    vacuum_kPa: float
    rate_mm_per_s: float
    max_crosshead_mm: float
    hold_s: float
    poisson: float = 0.3
    thinning_fraction: float = 0.02
    thinning_length_mm: float = 4.0
    rigid_fraction: float = 1.0
    na_shift_23kPa: float = 0.30
    na_shift_91kPa: float = 0.20
    _peak: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def t_load_s(self) -> float:
        return self.max_crosshead_mm / self.rate_mm_per_s

    @property
    def peak_moment_Nmm(self) -> float:
        if "M" not in self._peak:
            self._peak["M"] = float(self.geometry.moment_at_crosshead(self.law, self.max_crosshead_mm)[0])
        return self._peak["M"]

    @property
    def k_elastic_N_per_mm(self) -> float:
        return self.law.EI_i_Nmm2 / self.geometry.ei_factor

    @property
    def t_end_s(self) -> float:
        P_peak = fourpoint.load_from_moment(self.peak_moment_Nmm, self.geometry.a_mm)
        return self.t_load_s + self.hold_s + float(P_peak) / self.k_elastic_N_per_mm / self.rate_mm_per_s

    def crosshead_mm(self, t_s):
        t = np.asarray(t_s, float)
        up = np.clip(t, 0.0, self.t_load_s) * self.rate_mm_per_s
        back = np.clip(t - self.t_load_s - self.hold_s, 0.0, None) * self.rate_mm_per_s
        return up - back

    def state(self, t_s) -> dict[str, np.ndarray]:
        """Exact state at times t: crosshead, load, moment, curvature, neutral axis, thinning,
        midspan deflection, rigid downward translation (all arrays)."""
        t = np.atleast_1d(np.asarray(t_s, float))
        d = self.crosshead_mm(t)
        unloading = t > self.t_load_s + self.hold_s
        Mp = self.peak_moment_Nmm
        M_load = self.geometry.moment_at_crosshead(self.law, np.where(unloading, 0.0, d))
        dP = (self.max_crosshead_mm - d) * self.k_elastic_N_per_mm
        M_unl = np.maximum(Mp - 0.5 * dP * self.geometry.a_mm, 0.0)
        M = np.where(unloading, M_unl, M_load)
        kap_p = float(self.law.curvature(Mp))
        kappa = np.where(unloading, kap_p - (Mp - M) / self.law.EI_i_Nmm2, self.law.curvature(M))
        _, dmid_load = self.geometry.deflections(self.law, M_load)
        half = 0.5 * self.geometry.support_span_mm - self.geometry.a_mm
        # midspan - load point = kappa_const (L/2 - a)^2 / 2 holds for any curvature state
        dmid = np.where(unloading, d + 0.5 * kappa * half**2, dmid_load)
        M_shape = np.where(unloading, Mp, M)
        yna = _beam.neutral_axis_mm(M_shape, self.law.M0_Nmm, self.vacuum_kPa, self.height_mm,
                                    shift_at_23kPa=self.na_shift_23kPa, shift_at_91kPa=self.na_shift_91kPa)
        tz = _beam.thinning_zone_mm(M_shape, self.law.M0_Nmm, self.height_mm,
                                    final_fraction=self.thinning_fraction)
        return {"time_s": t, "crosshead_mm": d, "moment_Nmm": M,
                "load_N": fourpoint.load_from_moment(M, self.geometry.a_mm),
                "curvature_per_mm": kappa, "neutral_axis_mm": yna, "thinning_zone_mm": tz,
                "midspan_deflection_mm": dmid, "rigid_v_mm": self.rigid_fraction * dmid}

    def kinematics(self, t_s: float) -> _beam.BeamKinematics:
        return self.kinematics_many([t_s])[0]

    def kinematics_many(self, t_s) -> list[_beam.BeamKinematics]:
        """Side-face field of the beam at each time (one vectorised state evaluation)."""
        s = self.state(t_s)
        return [_beam.BeamKinematics(self.height_mm, float(k), float(y), self.poisson, float(z),
                                     self.thinning_length_mm, float(r))
                for k, y, z, r in zip(s["curvature_per_mm"], s["neutral_axis_mm"],
                                      s["thinning_zone_mm"], s["rigid_v_mm"])]
