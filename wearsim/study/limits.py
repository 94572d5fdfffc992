"""Reprofiling limits and the mileage at which a run crosses one (``run.until``).

The intervention limits of the flange dimensions (docs/methods.md §11) for a wheel
in service, by wheel diameter class, are those of EN 15313:2016 (in-service wheelset
operation requirements), which carries the values of the TSI LOC&PAS (Commission
Regulation (EU) No 1302/2014, 4.2.3.5.2.2, "in-service limits of the geometric
dimensions of wheels") for standard gauge:

| wheel diameter D (mm) | Sd min (mm) | Sh max (mm) | qR min (mm) |
|---|---|---|---|
| 840 < D <= 1000 | 22.0 | 36.0 | 6.5 |
| 760 < D <= 840  | 25.0 | 36.0 | 6.5 |
| 630 < D <= 760  | 27.5 | 36.0 | 6.5 |
| 330 <= D <= 630 | 27.5 | 36.0 | 6.5 |

The equivalent conicity has no limit by default: its admissible value depends on the
vehicle's stability and speed (EN 14363 / UIC 518 test conditions), so it is opt-in
(``run.until.conicity_max``).

A limit is crossed at the first step whose worn profile is beyond it; the mileage of
the crossing is interpolated linearly in running distance between that step and the
one before (the measures change little within a step, docs/methods.md §10).
"""

from __future__ import annotations

from dataclasses import dataclass

from wearsim.conventions import GROUPS

# (largest diameter of the class (m), Sd min, Sh max, qR min (m)): EN 15313:2016 / TSI LOC&PAS
EN15313_CLASSES: tuple[tuple[float, float, float, float], ...] = (
    (0.630, 27.5e-3, 36.0e-3, 6.5e-3),
    (0.760, 27.5e-3, 36.0e-3, 6.5e-3),
    (0.840, 25.0e-3, 36.0e-3, 6.5e-3),
    (1.000, 22.0e-3, 36.0e-3, 6.5e-3),
)


@dataclass(frozen=True)
class Limits:
    """The limits a run stops at (m, or none); ``source`` says where they come from."""

    Sd_min: float | None
    Sh_max: float | None
    qR_min: float | None
    conicity_max: float | None
    conicity_amplitude: float
    distance: float | None
    source: str


def en15313_limits(diameter: float) -> tuple[float, float, float]:
    """(Sd min, Sh max, qR min) in m of EN 15313 for a wheel of ``diameter`` (m).

    Raises ValueError outside 330 mm .. 1000 mm, where the table has no class.
    """
    if not 0.330 <= diameter <= 1.000:
        raise ValueError(f"wheel diameter {diameter * 1e3:.0f} mm is outside EN 15313's "
                         "classes (330 mm to 1000 mm)")
    for upper, sd, sh, qr in EN15313_CLASSES:
        if diameter <= upper:
            return sd, sh, qr
    raise AssertionError("unreachable")  # the bounds check above covers the table


def case_limits(case) -> Limits:
    """The limits of a case's ``run.until`` (EN 15313 values unless given or ``none``)."""
    u = case.run.until
    diameter = 2.0 * case.profiles.nominal_radius
    if u.limits == "en15313":
        sd, sh, qr = en15313_limits(diameter)
        source = f"EN 15313:2016, wheel diameter {diameter * 1e3:.0f} mm"
    else:
        sd = sh = qr = None
        source = "run.until"
    given = [name for name in ("Sd_min", "Sh_max", "qR_min") if getattr(u, name) is not None]
    if given:
        source += " (" + ", ".join(given) + " from run.until)"
    return Limits(Sd_min=u.Sd_min if u.Sd_min is not None else sd,
                  Sh_max=u.Sh_max if u.Sh_max is not None else sh,
                  qR_min=u.qR_min if u.qR_min is not None else qr,
                  conicity_max=u.conicity_max, conicity_amplitude=u.conicity_amplitude,
                  distance=u.distance, source=source)


@dataclass(frozen=True)
class Measures:
    """The limited measures of both wheel groups after a given running distance (m)."""

    distance: float
    values: dict[str, dict[str, float]]   # measure (Sd, Sh, qR, conicity) -> group -> value


@dataclass(frozen=True)
class Crossing:
    """A limit crossed: which, by which group, at which interpolated mileage (m)."""

    measure: str
    group: str
    limit: float
    distance: float

    def describe(self) -> str:
        """``Sd outer < 22.00 mm at 123.4 km`` (conicity without unit)."""
        sign = ">" if self.measure in ("Sh", "conicity") else "<"
        value = f"{self.limit:.3f}" if self.measure == "conicity" else f"{self.limit * 1e3:.2f} mm"
        return f"{self.measure} {self.group} {sign} {value} at {self.distance / 1e3:.1f} km"


def _bounds(limits: Limits) -> list[tuple[str, float, int]]:
    """(measure, limit, sign): a measure is beyond its limit when sign * (value - limit) > 0."""
    out = [("Sd", limits.Sd_min, -1), ("Sh", limits.Sh_max, 1), ("qR", limits.qR_min, -1),
           ("conicity", limits.conicity_max, 1)]
    return [(m, v, s) for m, v, s in out if v is not None]


def crossing_distance(d0: float, v0: float, d1: float, v1: float, limit: float) -> float:
    """Running distance where a measure going from v0 (at d0) to v1 (at d1) reaches ``limit``.

    Linear interpolation, d = d0 + (limit - v0) / (v1 - v0) (d1 - d0); d1 if v1 = v0.
    """
    if v1 == v0:
        return d1
    return d0 + (limit - v0) / (v1 - v0) * (d1 - d0)


def first_crossing(limits: Limits, before: Measures, after: Measures) -> Crossing | None:
    """The earliest limit crossed between two consecutive states, or None.

    A measure already beyond its limit before the step (a profile that starts worn
    out) counts as crossed at ``before.distance``.
    """
    found: list[Crossing] = []
    for measure, limit, sign in _bounds(limits):
        for g in GROUPS:
            v0, v1 = before.values[measure][g], after.values[measure][g]
            if sign * (v0 - limit) > 0:
                found.append(Crossing(measure, g, limit, before.distance))
            elif sign * (v1 - limit) > 0:
                d = crossing_distance(before.distance, v0, after.distance, v1, limit)
                found.append(Crossing(measure, g, limit, d))
    return min(found, key=lambda c: c.distance) if found else None


def measures_of(profiles, tables, amplitude: float, distance: float,
                known: tuple | None = None) -> Measures:
    """Sd, Sh, qR (m) and the equivalent conicity at ``amplitude`` (m) of both groups.

    ``profiles`` and ``tables`` map the group names to the worn profiles and their
    contact tables (of the first track section). ``known``: (amplitudes, conicity per
    group) already computed from those tables (a wear step's), used where they hold
    ``amplitude``.
    """
    import numpy as np

    from wearsim.contact.geometry import table_conicity
    from wearsim.profiles.profile import flange_metrics

    values: dict[str, dict[str, float]] = {"Sd": {}, "Sh": {}, "qR": {}, "conicity": {}}
    at = None if known is None else np.flatnonzero(np.asarray(known[0]) == amplitude)
    for g in GROUPS:
        m = flange_metrics(profiles[g])
        values["Sd"][g], values["Sh"][g], values["qR"][g] = m.sd, m.sh, m.qr
        values["conicity"][g] = (float(known[1][g][at[0]]) if at is not None and at.size
                                 else float(table_conicity(tables[g], np.array([amplitude]))[0]))
    return Measures(distance, values)
