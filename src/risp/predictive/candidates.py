"""Candidate strategies of the PRISM decision tree (paper 2.2, Fig. 3).

A candidate is a small tuple of modifier actions applied to the remaining trajectory at a
decision point. Values are SI/radians inside; knots and degrees appear only in ``describe``.
Candidates know nothing about the helicopter model: ``to_replan_kwargs`` turns them into the
keyword arguments of ``risp.manoeuvres.replan`` (docs/architecture.md).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Mapping, Optional

from risp.units import mps_to_kt, rad_to_deg

MODIFIERS = ("speed", "heading", "constraint", "geometry")
GEOMETRY_KINDS = ("height", "offset", "distance")
CONSTRAINTS = ("heading", "sideslip")


@dataclass(frozen=True)
class Action:
    """One modifier change.

    speed: delta flight speed, m/s (eq. 14); heading: delta heading, rad (eq. 15);
    constraint: the constraint switched to ("heading" | "sideslip");
    geometry: (kind, factor) with kind in height/offset/distance, factor scales the target.
    """

    modifier: str
    value: Any

    def __post_init__(self):
        m, v = self.modifier, self.value
        if m not in MODIFIERS:
            raise ValueError(f"unknown modifier {m!r} (one of {', '.join(MODIFIERS)})")
        if m in ("speed", "heading"):
            if not isinstance(v, (int, float)) or v == 0:
                raise ValueError(f"{m} action needs a non-zero number, got {v!r}")
            object.__setattr__(self, "value", float(v))
        elif m == "constraint":
            if v not in CONSTRAINTS:
                raise ValueError(f"constraint action needs 'heading' or 'sideslip', got {v!r}")
        else:
            if not (isinstance(v, tuple) and len(v) == 2 and v[0] in GEOMETRY_KINDS):
                raise ValueError(f"geometry action needs (kind, factor), kind in {GEOMETRY_KINDS}, got {v!r}")
            if not (isinstance(v[1], (int, float)) and v[1] > 0 and v[1] != 1):
                raise ValueError(f"geometry factor must be > 0 and != 1, got {v[1]!r}")
            object.__setattr__(self, "value", (v[0], float(v[1])))

    @property
    def key(self) -> str:
        """Finer modifier name: geometry actions are keyed by kind ("geometry.offset")."""
        return f"geometry.{self.value[0]}" if self.modifier == "geometry" else self.modifier


@dataclass(frozen=True)
class Candidate:
    """A set of actions on distinct modifiers (at most one action per modifier)."""

    actions: tuple[Action, ...] = ()

    def __post_init__(self):
        mods = [a.modifier for a in self.actions]
        if len(set(mods)) != len(mods):
            raise ValueError(f"a candidate changes each modifier at most once, got {mods}")

    @classmethod
    def of(cls, *actions: Action) -> "Candidate":
        return cls(tuple(actions))

    @property
    def modifiers(self) -> tuple[str, ...]:
        return tuple(a.modifier for a in self.actions)

    def get(self, modifier: str) -> Optional[Action]:
        return next((a for a in self.actions if a.modifier == modifier), None)

    def __len__(self) -> int:
        return len(self.actions)

    def to_replan_kwargs(self, base_speed_mps: float, base_heading_rad: float, t_dp: float,
                         t_end: float, manoeuvre_geometry: Mapping[str, float]) -> dict:
        """Keyword arguments for ``replan``. Only the modified quantities appear.

        Speed and heading change over the whole remaining time (tau_m = t_end - t_dp), as in
        the paper's Figs. 4 and 5; geometry factors scale ``manoeuvre_geometry["<kind>_m"]``.
        """
        tau_m = t_end - t_dp
        if tau_m <= 0:
            raise ValueError(f"decision point {t_dp} s is not before the end {t_end} s")
        kw: dict = {}
        for a in self.actions:
            if a.modifier == "speed":
                kw.update(speed_end_mps=base_speed_mps + a.value, speed_change_s=tau_m)
            elif a.modifier == "heading":
                kw.update(heading_end_rad=base_heading_rad + a.value, heading_change_s=tau_m)
            elif a.modifier == "constraint":
                kw["constraint"] = a.value
            else:
                kind, factor = a.value
                name = f"{kind}_m"
                if manoeuvre_geometry.get(name) is None:
                    raise ValueError(f"manoeuvre has no {name} to scale for {self.describe()}")
                kw[name] = manoeuvre_geometry[name] * factor
        return kw

    def describe(self, base_speed_mps: Optional[float] = None, base_heading_rad: float = 0.0,
                 change_s: Optional[float] = None,
                 manoeuvre_geometry: Optional[Mapping[str, float]] = None) -> str:
        """Readable text, e.g. "speed 140.0 -> 137.5 kt over 4.2 s"; relative without a base."""
        if not self.actions:
            return "no change"
        over = f" over {change_s:.1f} s" if change_s is not None else ""
        parts = []
        for a in self.actions:
            if a.modifier == "speed":
                if base_speed_mps is None:
                    parts.append(f"speed {mps_to_kt(a.value):+.1f} kt{over}")
                else:
                    v1, v2 = mps_to_kt(base_speed_mps), mps_to_kt(base_speed_mps + a.value)
                    parts.append(f"speed {v1:.1f} -> {v2:.1f} kt{over}")
            elif a.modifier == "heading":
                h1, h2 = rad_to_deg(base_heading_rad), rad_to_deg(base_heading_rad + a.value)
                parts.append(f"heading {h1:.1f} -> {h2:.1f} deg{over}")
            elif a.modifier == "constraint":
                parts.append(f"constraint -> {a.value}")
            else:
                kind, factor = a.value
                base = (manoeuvre_geometry or {}).get(f"{kind}_m")
                if base is None:
                    parts.append(f"{kind} x{factor:g}")
                else:
                    parts.append(f"{kind} {base:.1f} -> {base * factor:.1f} m")
        return " + ".join(parts)


@dataclass(frozen=True)
class Plan:
    """The current plan at a decision point: what the candidates modify.

    ``apply`` carries an accepted candidate forward, so a later decision point searches from
    the modified manoeuvre (nested decision points).
    """

    speed_mps: float
    heading_rad: float = 0.0
    constraint: str = "heading"
    height_m: Optional[float] = None
    offset_m: Optional[float] = None
    distance_m: Optional[float] = None
    accepted: tuple[Candidate, ...] = ()  # history of accepted candidates, oldest first

    @property
    def geometry(self) -> dict:
        return {"height_m": self.height_m, "offset_m": self.offset_m, "distance_m": self.distance_m}

    def apply(self, candidate: Candidate) -> "Plan":
        kw = candidate.to_replan_kwargs(self.speed_mps, self.heading_rad, 0.0, 1.0, self.geometry)
        return replace(
            self,
            speed_mps=kw.get("speed_end_mps", self.speed_mps),
            heading_rad=kw.get("heading_end_rad", self.heading_rad),
            constraint=kw.get("constraint", self.constraint),
            height_m=kw.get("height_m", self.height_m),
            offset_m=kw.get("offset_m", self.offset_m),
            distance_m=kw.get("distance_m", self.distance_m),
            accepted=self.accepted + (candidate,),
        )

    def replan_kwargs(self, candidate: Candidate, t_dp: float, t_end: float) -> dict:
        return candidate.to_replan_kwargs(self.speed_mps, self.heading_rad, t_dp, t_end, self.geometry)

    def describe(self, candidate: Candidate, t_dp: float, t_end: float) -> str:
        return candidate.describe(self.speed_mps, self.heading_rad, t_end - t_dp, self.geometry)
