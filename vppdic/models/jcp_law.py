"""JC-p law: Johnson-Cook with vacuum pressure (paper Sec. IV, Eqs. 31-33, Table V).

This module is the law alone (a leaf: it imports neither the fibre beam nor the FE solver); the
compiled uniaxial update that applies it to fibres is :mod:`vppdic.models.jcp_update`.
Its parameters arrive as a :class:`JcpCard` (Table V, parsed once by :func:`load_card`), which
every function takes as an argument: nothing here reads a file behind the caller's back.

Eq. 33 without its strain-rate and temperature factors (the paper does not use them)::

    sigma_y(eps_p, p) = alpha + beta p + (Psi + gamma p) eps_p ** (Upsilon - chi p)

with one set of constants for compression (``"-"``, first stress invariant I1 < 0) and one
for tension (``"+"``, I1 > 0), Eq. 32. The vacuum ``p`` enters in **MPa** (0.023-0.091 in the
tests): then the initial yield at 91 kPa is 18.6 kPa (compression) and 4.9 kPa (tension);
with ``p`` in kPa the exponents ``Upsilon - chi p`` would be -17 to -426. The exponent
``n = Upsilon - chi p`` is below 1, so the hardening slope is infinite at ``eps_p = 0``; it
reaches 0 at p = 0.87/4.69 = 0.1855 MPa in tension (1.05 MPa in compression), so vacua outside
the physical range 0-101.325 kPa are rejected. Table V was fitted on triaxial tests at
34-101 kPa (the card's ``fitted_vacuum_kPa``): :func:`range_warnings` says when a vacuum lies
outside. E is not in Table V: callers pass E = EI_i / I of the test (Table II).

**Branch rule (one rule for the fibre beam and the FE model).** The radius is evaluated at the
first invariant of the *converged* (returned) stress, not of the elastic trial stress: the
return mapping solves ``q(sigma) = R(ebar, I1(sigma))`` along the von Mises return path
(Eq. 31: the plastic flow is deviatoric, so I1 moves monotonically from its trial value
towards ``i1_offset`` as the plastic multiplier grows). With Eq. 32 as printed (sharp switch)
the residual of that equation is monotone with one jump where I1 crosses 0; its generalised
root is either on one branch, or exactly on the branch boundary I1 = 0 (the return path meets
the boundary before it meets either cylinder: the point is then held on I1 = 0). The elastic
domain is taken closed: a state with I1 = 0 exactly is admissible up to the larger radius
(the compression radius for Table V), so a state held on the boundary is a fixed point of the
update. Without prestress (``i1_offset = 0``) the return never changes the sign of I1, and the
rule gives the same stresses as a trial-stress rule; it differs only with the prestress option
or the transition band, where the trial-stress rule drops a bottom fibre from ~3p to the
tension radius (a spurious 8-16 % moment drop).

**Optional transition band** (default off): as the tension-compression plasticity material of
LS-DYNA (``*MAT_PLASTICITY_COMPRESSION_TENSION``, mat_124, whose library the paper modified),
the radius is the compression one for a mean stress ``I1/3 <= -pc``, the tension one for
``I1/3 >= pt`` and the linear blend between, ``R = w R+ + (1 - w) R-`` with
``w = (I1/3 + pc) / (pc + pt)``. ``pc = pt = 0`` is Eq. 32 as printed. A band narrower than
:func:`band_stability_limit_kPa` at the plastic strain reached makes the material softening
(ill-posed); :func:`band_warnings` says so.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import yaml

from vppdic.resources import card_path
from vppdic.units import ATMOSPHERE_KPA, kpa_to_mpa

#: Default parameter card (Table V), shipped as ``vppdic/cards/jcp.yaml``.
CARD_PATH = card_path("jcp")
_KEYS = ("alpha", "beta", "Psi", "gamma", "Upsilon", "chi")


@dataclasses.dataclass(frozen=True)
class BranchConstants:
    """One row of Table V: alpha [MPa], beta [1], Psi [MPa], gamma [1], Upsilon [1], chi [1/MPa]."""

    alpha: float
    beta: float
    Psi: float
    gamma: float
    Upsilon: float
    chi: float

    def at(self, p_MPa: float) -> tuple[float, float, float]:
        """(A, B, n) of ``sigma_y = A + B eps_p**n`` at vacuum ``p_MPa`` (Eq. 33)."""
        return (self.alpha + self.beta * p_MPa, self.Psi + self.gamma * p_MPa,
                self.Upsilon - self.chi * p_MPa)


@dataclasses.dataclass(frozen=True)
class JcpCard:
    """Table V with provenance: the parsed content of ``vppdic/cards/jcp.yaml``.

    ``fitted_vacuum_kPa`` is the pressure range of the triaxial tests Table V was fitted on;
    ``poisson_ratio`` is an assumption of the 2D FE solver (not in the paper).
    """

    compression: BranchConstants
    tension: BranchConstants
    source: str
    poisson_ratio: float
    fitted_vacuum_kPa: tuple[float, float]
    path: str

    def branch(self, sign) -> BranchConstants:
        """Constants of branch ``sign`` (``"+"``/+1 tension, ``"-"``/-1 compression)."""
        return self.tension if _sign_value(sign) > 0 else self.compression


def load_card(path: str | Path | None = None) -> JcpCard:
    """Read and check the JC-p card (Table V). ``path`` defaults to :data:`CARD_PATH`.

    The one place that reads the card: callers pass the returned :class:`JcpCard` on.
    Not cached: call it once (the models stage does, from its ``cards_dir``).
    """
    p = Path(path) if path is not None else CARD_PATH
    if not p.is_file():
        raise FileNotFoundError(f"JC-p card not found at {p}; pass the path of jcp.yaml")
    raw = yaml.safe_load(p.read_text(encoding="utf-8"))
    if not isinstance(raw, dict):
        raise ValueError(f"{p}: expected a mapping at the top level")
    if raw.get("pressure_unit") != "MPa":
        raise ValueError(f"{p}: pressure_unit must be 'MPa' (Eq. 33 takes p in MPa)")
    rows = {}
    for name in ("compression", "tension"):
        row = raw.get(name) or {}
        missing = [k for k in _KEYS if k not in row]
        if missing:
            raise ValueError(f"{p}: section {name!r} lacks {missing}; give all of {_KEYS}")
        rows[name] = BranchConstants(**{k: float(row[k]) for k in _KEYS})
    fitted = raw.get("fitted_vacuum_kPa")
    if (not isinstance(fitted, list) or len(fitted) != 2
            or not 0 <= float(fitted[0]) < float(fitted[1]) <= ATMOSPHERE_KPA):
        raise ValueError(f"{p}: fitted_vacuum_kPa must be [low, high] in kPa with "
                         f"0 <= low < high <= {ATMOSPHERE_KPA}, got {fitted!r}")
    nu = float(raw.get("poisson_ratio", 0.3))
    if not -1.0 < nu < 0.5:
        raise ValueError(f"{p}: poisson_ratio must lie in (-1, 0.5), got {nu}")
    return JcpCard(rows["compression"], rows["tension"], str(raw.get("source", "")).strip(),
                   nu, (float(fitted[0]), float(fitted[1])), str(p))


def _sign_value(sign) -> int:
    if isinstance(sign, str) and sign.strip() in ("+", "-"):
        return 1 if sign.strip() == "+" else -1
    if not isinstance(sign, str) and sign in (1, -1):
        return int(sign)
    raise ValueError(f"sign must be '+' (tension), '-' (compression), +1 or -1, got {sign!r}")


def vacuum_mpa(vacuum_kPa: float, card: JcpCard) -> float:
    """Check the vacuum (0-101.325 kPa) and convert it to MPa, the unit of Eq. 33."""
    v = float(vacuum_kPa)
    if not (0.0 <= v <= ATMOSPHERE_KPA):
        raise ValueError(
            f"vacuum_kPa must lie in 0-{ATMOSPHERE_KPA} kPa (gauge, below ambient), got {v}; "
            "the JC-p tension exponent Upsilon - chi p reaches 0 at 185.5 kPa (Table V). "
            "Give the vacuum in kPa, not Pa or MPa")
    p = kpa_to_mpa(v)
    for name, row in (("tension", card.tension), ("compression", card.compression)):
        if not row.Upsilon - row.chi * p > 0:
            raise ValueError(f"vacuum_kPa={v}: the {name} exponent of {card.path} is not positive")
    return p


def range_warnings(vacuum_kPa: float, card: JcpCard) -> list[str]:
    """Warnings (possibly none) about using Table V at ``vacuum_kPa``.

    Table V was fitted on triaxial tests over ``card.fitted_vacuum_kPa``; outside it Eq. 33 is
    an extrapolation of the fit.
    """
    lo, hi = card.fitted_vacuum_kPa
    v = float(vacuum_kPa)
    if lo <= v <= hi:
        return []
    return [f"vacuum {v:g} kPa lies outside the {lo:g}-{hi:g} kPa range Table V (JC-p) was "
            f"fitted on: the JC-p law is extrapolated there"]


def law_constants(vacuum_kPa: float, sign, *, card: JcpCard) -> tuple[float, float, float]:
    """(A [MPa], B [MPa], n [1]) of the branch ``sign`` at ``vacuum_kPa`` (Table V, Eq. 33)."""
    return card.branch(sign).at(vacuum_mpa(vacuum_kPa, card))


def _check_plastic_strain(plastic_strain) -> np.ndarray:
    e = np.asarray(plastic_strain, dtype=float)
    if np.any(~(e >= 0)):
        raise ValueError("plastic_strain must be >= 0 (accumulated equivalent plastic strain)")
    return e


def yield_stress(plastic_strain, vacuum_kPa: float, sign, *, card: JcpCard):
    """Radius sigma_y [MPa] of Eq. 33 (no rate/temperature terms) for branch ``sign``.

    ``plastic_strain`` is the accumulated equivalent plastic strain (>= 0, array ok),
    ``vacuum_kPa`` in 0-101.325 kPa, ``sign`` ``"+"``/+1 (tension) or ``"-"``/-1 (compression).
    """
    A, B, n = law_constants(vacuum_kPa, sign, card=card)
    e = _check_plastic_strain(plastic_strain)
    return A + B * e**n


def yield_stress_derivative(plastic_strain, vacuum_kPa: float, sign, *, card: JcpCard):
    """d sigma_y / d eps_p [MPa]: ``B n eps_p**(n-1)``, +inf at eps_p = 0 (n < 1)."""
    A, B, n = law_constants(vacuum_kPa, sign, card=card)
    e = _check_plastic_strain(plastic_strain)
    with np.errstate(divide="ignore"):
        return B * n * e ** (n - 1.0)


@dataclasses.dataclass(frozen=True)
class UniaxialLaw:
    """Both branches of the law at one vacuum, plus E: what the solvers' updates need.

    ``i1_offset_MPa`` is added to the load-induced first invariant to form the I1 that selects
    the branch (Eq. 32): 0 without prestress; ``-3 p`` when the vacuum is modelled as a
    hydrostatic prestress. ``pc_MPa``/``pt_MPa`` are the mean stresses bounding the optional
    transition band (both 0: the sharp switch of Eq. 32).
    """

    E_MPa: float
    A: tuple[float, float]  # (tension, compression)
    B: tuple[float, float]
    n: tuple[float, float]
    i1_offset_MPa: float = 0.0
    pc_MPa: float = 0.0
    pt_MPa: float = 0.0

    @classmethod
    def at(cls, vacuum_kPa: float, E_MPa: float, *, card: JcpCard, prestress: bool = False,
           transition_kPa: tuple[float, float] = (0.0, 0.0)) -> "UniaxialLaw":
        """The law at ``vacuum_kPa`` with modulus ``E_MPa`` from the constants of ``card``.

        ``transition_kPa = (pc, pt)``: mean stresses [kPa] of full compression / full tension
        radius (``(0, 0)``, the default, is Eq. 32 as printed).
        """
        if not E_MPa > 0:
            raise ValueError(f"E_MPa must be > 0 (use E = EI_i / I), got {E_MPa}")
        pc, pt = (float(x) for x in transition_kPa)
        if not (pc >= 0 and pt >= 0 and math.isfinite(pc + pt)):
            raise ValueError(f"transition_kPa must be two finite mean stresses >= 0 kPa "
                             f"(pc, pt), got {transition_kPa!r}")
        p = vacuum_mpa(vacuum_kPa, card)
        t, c = card.tension.at(p), card.compression.at(p)
        return cls(float(E_MPa), (t[0], c[0]), (t[1], c[1]), (t[2], c[2]),
                   -3.0 * p if prestress else 0.0, kpa_to_mpa(pc), kpa_to_mpa(pt))

    @property
    def constants(self) -> tuple:
        """``(At, Bt, nt, Ac, Bc, nc, i1_offset, pc, pt)`` for the compiled kernels."""
        return (self.A[0], self.B[0], self.n[0], self.A[1], self.B[1], self.n[1],
                self.i1_offset_MPa, self.pc_MPa, self.pt_MPa)

    def tension_weight(self, i1):
        """Weight w of the tension radius at first invariant ``i1`` (array ok)."""
        return tension_weight(np.asarray(i1, float), self.pc_MPa, self.pt_MPa)

    def radius(self, ebar, i1):
        """Yield radius R(ebar, I1) [MPa] (Eq. 32 with the closure tie, or the band)."""
        eb = np.asarray(ebar, float)
        w = self.tension_weight(i1)
        Rt = self.A[0] + self.B[0] * eb ** self.n[0]
        Rc = self.A[1] + self.B[1] * eb ** self.n[1]
        sharp = self.pc_MPa + self.pt_MPa == 0.0
        tie = np.asarray(i1) == 0.0
        blend = w * Rt + (1.0 - w) * Rc
        return np.where(sharp & tie, np.maximum(Rt, Rc), blend)


def tension_weight(i1, pc, pt):
    """w in [0, 1]: 1 = tension radius. Sharp (pc = pt = 0): 1 where I1 > 0, else 0."""
    i1 = np.asarray(i1, float)
    if pc + pt > 0.0:
        return np.clip((i1 / 3.0 + pc) / (pc + pt), 0.0, 1.0)
    return np.where(i1 > 0.0, 1.0, 0.0)


def branch_sign(i1) -> np.ndarray:
    """Eq. 32 branch of a first invariant: +1 (tension) if I1 > 0, else -1.

    I1 = 0 exactly lies on the boundary of the two branches; the elastic domain is closed,
    so such a state is checked against the larger radius (compression for Table V), which
    the compression label expresses.
    """
    return np.where(np.asarray(i1) > 0.0, 1, -1)


def band_stability_limit_kPa(law: UniaxialLaw, plastic_strain: float) -> float:
    """Narrowest band ``PC + PT`` [kPa] keeping the return unique up to ``plastic_strain``.

    Inside the band the radius falls by ``R- - R+`` over the mean-stress width ``PC + PT``:
    ``dR/dI1 = -(R- - R+) / (3 (PC + PT))``. The J2 return moves I1 towards 0, on the
    compression side of the band towards tension, so the radius falls while the stress does.
    In plane stress (``q >= |I1| / 2``) the residual ``q - R`` of the return falls at least as
    fast as the radius for every stress state iff ``|dR/dI1| <= 1/2`` (the worst state is
    equibiaxial, ``q = |I1| / 2``; hardening only helps), i.e.
    ``PC + PT >= 2 (R- - R+) / 3``; a uniaxial fibre needs half of it. ``R- - R+`` grows with
    plastic strain (Table V), so the limit is ``2/3`` of its largest value over plastic strains
    ``0 ... plastic_strain``. Below it the return can have several roots: a softening,
    ill-posed material (``docs/jcp.md``). Returns 0 where ``R- <= R+`` throughout.
    """
    eb_max = float(plastic_strain)
    if not (eb_max >= 0 and math.isfinite(eb_max)):
        raise ValueError(f"plastic_strain must be finite and >= 0, got {plastic_strain!r}")
    eb = np.linspace(0.0, eb_max, 513)
    gap = (law.A[1] + law.B[1] * eb ** law.n[1]) - (law.A[0] + law.B[0] * eb ** law.n[0])
    return max(2e3 * float(np.max(gap)) / 3.0, 0.0)


def band_warnings(law: UniaxialLaw, plastic_strain: float) -> list[str]:
    """Warning (possibly none) when the transition band is narrower than its stability limit.

    ``plastic_strain`` is the largest accumulated plastic strain the curve reaches (the top
    fibre at midspan at the last displacement). No band (PC = PT = 0): no warning.
    """
    width = 1e3 * (law.pc_MPa + law.pt_MPa)
    if width == 0.0:
        return []
    limit = band_stability_limit_kPa(law, plastic_strain)
    if width >= limit:
        return []
    return [f"JC-p transition band PC + PT = {width:.3g} kPa is narrower than its stability "
            f"limit 2 (R- - R+)/3 = {limit:.3g} kPa at the largest plastic strain of the curve "
            f"({float(plastic_strain):.3g}): the return can have several roots there and the "
            "plane-stress material can soften (ill-posed). The fibre beam still gives one "
            "converged curve; the FE curve can fold and is then a viscous path that depends on "
            f"the relaxation time. Use PC + PT >= {limit:.3g} kPa (docs/jcp.md)"]
