"""``Tactics``: the DESIGN [A] parameters of the PAL robot programs, validated by key.

Every value is an assumption where the paper is silent (DESIGN §3.3-3.4); the defaults are the
documented ones. Distances in px, angles in degrees, durations in turns.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from paltorch.arena.constants import MAX_BULLET_POWER, MIN_BULLET_POWER


@dataclass(frozen=True)
class Tactics:
    """How the role actions of Tables 3-5 become Robocode commands (DESIGN §3.3-3.4).

    Attributes:
        commander_turns: a commander action completes after this many turns (or when its target dies).
        radar_lock_factor: radar lock turns the radar by this times the angle to the target's last
            known bearing, so the beam overshoots and scans it every turn (>= 1).
        move_distance: distance of the advance / retreat / spread-out moves, px.
        random_distance_min, random_distance_max: range of the random move's distance, px.
        driver_max_turns: a driver action completes after this many turns at the latest.
        idle_turns: "do not move" / "do not fire" (and a gunner with nothing to aim at) complete
            after this many turns.
        aim_tolerance_deg: the gunner fires once the gun is cool and within this angle of its aim.
        fire_power: bullet power of the gunner (3 -> 16 damage, the paper's "16").
        gunner_max_turns: a gunner action completes after this many turns at the latest.
        recent_turns: a message received fewer than this many turns ago is "recent" (Table 2).
        help_damage: a bullet doing at least this much damage makes the victim cry for help and sets
            BigDamage (Table 2).
    """

    commander_turns: int = 16
    radar_lock_factor: float = 2.0
    move_distance: float = 100.0
    random_distance_min: float = 50.0
    random_distance_max: float = 200.0
    driver_max_turns: int = 40
    idle_turns: int = 10
    aim_tolerance_deg: float = 2.0
    fire_power: float = 3.0
    gunner_max_turns: int = 60
    recent_turns: int = 20
    help_damage: float = 10.0

    def __post_init__(self) -> None:
        for name in ("commander_turns", "driver_max_turns", "idle_turns", "gunner_max_turns", "recent_turns"):
            _check(name, getattr(self, name), 1, None, "an integer >= 1", integer=True)
        _check("radar_lock_factor", self.radar_lock_factor, 1.0, None, ">= 1")
        for name in ("move_distance", "random_distance_min", "random_distance_max", "help_damage"):
            _check(name, getattr(self, name), 0.0, None, ">= 0 px" if "distance" in name else ">= 0")
        if self.random_distance_min > self.random_distance_max:
            raise ValueError(
                f"tactics.random_distance_min ({self.random_distance_min}) must be <= "
                f"tactics.random_distance_max ({self.random_distance_max})"
            )
        _check("aim_tolerance_deg", self.aim_tolerance_deg, 0.0, 180.0, "in [0, 180] degrees")
        _check(
            "fire_power", self.fire_power, MIN_BULLET_POWER, MAX_BULLET_POWER,
            f"in [{MIN_BULLET_POWER}, {MAX_BULLET_POWER}] (Rules.MIN/MAX_BULLET_POWER)",
        )  # fmt: skip

    @classmethod
    def from_dict(cls, values: dict | None) -> Tactics:
        """Builds from a mapping, rejecting unknown keys with the list of allowed ones."""
        values = dict(values or {})
        allowed = [f.name for f in fields(cls)]
        unknown = sorted(set(values) - set(allowed))
        if unknown:
            raise ValueError(f"unknown tactics key(s) {unknown}; allowed: {allowed}")
        return cls(**values)


def _check(name: str, value, lo: float, hi: float | None, allowed: str, integer: bool = False) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value == value
    if ok and integer:
        ok = float(value).is_integer()
    if ok:
        ok = value >= lo and (hi is None or value <= hi)
    if not ok:
        raise ValueError(f"tactics.{name} must be {allowed}, got {value!r}")
