"""Replays real-Robocode traces through the batched arena and measures the disagreement.

A trace (format ``paltorch-robocode-trace/1``, see ``tests/data/robocode/README.md``) holds the
engine's per-turn snapshots of a battle whose robots ran fixed scripts. ``run_conformance`` runs
every robot's script as the real ``ScriptBot`` did (robot-side semantics included), all traces
in one batch, in float64, on the torch engine or the compiled (numba) one, and compares every
recorded turn and every event.

Robocode processes bullets and robots in a random order (spec §16). Where that order can change
what the trace shows, the replay names the moment (``TraceReport.order_effects``), found from the
trace and the arena themselves: a robot hit by two or more bullets in one turn (the energies in the
BulletHit events; if the robot dies, which bullets hit and everything after) and a ram whose victim
moved in the same turn (who is at fault, positions, energies). A trace that disagrees only inside
such effects gets the verdict ``ORDER`` instead of ``FAIL``; ``passed`` stays strict.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import torch

from paltorch.arena import Commands, new_state, start_round, step
from paltorch.arena.constants import DEGREES_TO_RADIANS, ROUND_TAIL_HALT_TURNS, ROUND_TAIL_TURNS, STATE_NAMES
from paltorch.arena.rules.bullets import clamp_power, gun_heat

TRACE_FORMAT = "paltorch-robocode-trace/1"
ROW_QUANTITIES = ("x", "y", "heading", "velocity", "energy", "gunHeat")
_ROW_INDEX = {
    "x": 2,
    "y": 3,
    "heading": 4,
    "gunHeading": 5,
    "radarHeading": 6,
    "velocity": 7,
    "energy": 8,
    "gunHeat": 9,
}
_REQUIRED = ("battle", "robots", "row_columns")
BACKENDS = ("torch", "numba")

# Event fields compared, per type (numbers to the tolerance, the rest exactly). HitRobot energies
# depend on the order in which Robocode moved the robots (trace README, d t=11): not compared.
_EVENT_FIELDS = {
    "ScannedRobot": ("name", "bearing", "distance", "energy", "heading", "velocity"),
    "HitWall": ("bearing",),
    "HitRobot": ("name", "bearing", "atFault"),
    "HitByBullet": ("name", "bearing", "power"),
    "BulletHit": ("name", "energy", "bx", "by"),
    "BulletMissed": ("power",),
    "BulletHitBullet": ("power",),
    "RobotDeath": ("name",),
    "Death": (),
    "Win": (),
    "RoundEnded": ("turns", "totalTurns"),
    "Message": ("sender", "message"),
}
# Event fields that depend on Robocode's bullet order when a robot is hit more than once in a turn.
_ORDER_FIELDS = {"BulletHit": "energy"}


def _num(v):
    if isinstance(v, str):
        return {"inf": math.inf, "-inf": -math.inf}[v]
    return v


def _number(text: str) -> float:
    """A script number; ``inf`` / ``-inf`` are Java's infinities."""
    return _num(text) if text in ("inf", "-inf") else float(text)


def load_trace(path: str | Path) -> dict:
    """Reads and checks one trace; a missing or malformed file raises ``ValueError`` naming it."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"trace file {str(path)!r} does not exist")
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ValueError(f"trace file {str(path)!r} is not valid JSON: {err}") from None
    if not isinstance(data, dict) or data.get("format") != TRACE_FORMAT:
        raise ValueError(f"trace file {str(path)!r}: 'format' must be {TRACE_FORMAT!r}")
    for key in _REQUIRED:
        if key not in data:
            raise ValueError(f"trace file {str(path)!r}: missing key {key!r}")
    battle = data["battle"]
    for key in ("width", "height", "gunCoolingRate", "inactivityTime", "initialPositions", "recorded_turns"):
        if key not in battle:
            raise ValueError(f"trace file {str(path)!r}: missing key 'battle.{key}'")
    for i, robot in enumerate(data["robots"]):
        for key in ("name", "script", "rows", "events"):
            if key not in robot:
                raise ValueError(f"trace file {str(path)!r}: missing key 'robots[{i}].{key}'")
        parse_script(robot["script"], f"{path}: robots[{i}].script")
    data["_path"] = str(path)
    return data


def parse_script(script: str, where: str = "script") -> list[tuple[int, int, list[tuple[str, list[str]]]]]:
    """``"T: cmd, cmd; T1-T2: cmd"`` -> ``[(t1, t2, [(verb, args), ...]), ...]`` (trace README)."""
    out = []
    for stmt in filter(None, (s.strip() for s in script.split(";"))):
        head, sep, body = stmt.partition(":")
        if not sep:
            raise ValueError(f"{where}: statement {stmt!r} has no 'T:'")
        lo, _, hi = head.partition("-")
        try:
            t1, t2 = int(lo), int(hi or lo)
        except ValueError:
            raise ValueError(f"{where}: bad time {head!r}") from None
        cmds = []
        for cmd in filter(None, (c.strip() for c in body.split(","))):
            verb, *args = cmd.split()
            if verb not in _VERBS:
                raise ValueError(f"{where}: unknown command {verb!r} (allowed: {sorted(_VERBS)})")
            cmds.append((verb, args))
        out.append((t1, t2, cmds))
    return out


_VERBS = {
    "ahead", "back", "right", "left", "gunright", "gunleft", "radarright", "radarleft", "fire", "fireseq",
    "maxvel", "maxturn", "adjgun", "adjradar", "adjradarbody", "bcast", "nop",
}  # fmt: skip


class ScriptBot:
    """The robot side of one scripted robot: its setters, fire queue and adjust-flag logic."""

    def __init__(self, script: str, messages: dict[str, int]) -> None:
        self.program = parse_script(script)
        self.messages = messages
        self.reset()

    def reset(self) -> None:
        """A new robot instance (every round, spec §13.4)."""
        self.queue: list[float] = []
        self.radar_body_set = False

    def act(self, t: int, energy: float, heat: float, cmd: dict) -> None:
        """Runs time ``t``'s commands into ``cmd`` (field -> value) given the robot's view."""
        for t1, t2, cmds in self.program:
            if not t1 <= t <= t2:
                continue
            for verb, args in cmds:
                value = _number(args[0]) if args and verb not in ("bcast", "fireseq") else None
                if verb in ("ahead", "back"):
                    cmd["distance"] = value if verb == "ahead" else -value
                elif verb in ("right", "left", "gunright", "gunleft", "radarright", "radarleft"):
                    part = (
                        "gun_turn"
                        if verb.startswith("gun")
                        else "radar_turn"
                        if verb.startswith("radar")
                        else "body_turn"
                    )
                    sign = 1.0 if verb.endswith("right") else -1.0
                    cmd[part] = sign * value * DEGREES_TO_RADIANS
                elif verb == "fire":
                    heat = self._fire(value, energy, heat, cmd)
                elif verb == "fireseq":
                    self.queue.extend(float(p) for p in args[0].split("/"))
                elif verb == "maxvel":
                    cmd["max_velocity"] = value
                elif verb == "maxturn":
                    cmd["max_turn_rate"] = value * DEGREES_TO_RADIANS
                elif verb == "adjgun":
                    cmd["adjust_gun_for_body"] = bool(int(args[0]))
                elif verb == "adjradar":
                    cmd["adjust_radar_for_gun"] = bool(int(args[0]))
                    if not self.radar_body_set:  # StandardRobotProxy.setAdjustRadarForGunTurn
                        cmd["adjust_radar_for_body"] = bool(int(args[0]))
                elif verb == "adjradarbody":
                    cmd["adjust_radar_for_body"] = bool(int(args[0]))
                    self.radar_body_set = True
                elif verb == "bcast":
                    text = " ".join(args)
                    cmd["message"] = self.messages.setdefault(text, len(self.messages))
        if self.queue and heat == 0:
            self._fire(self.queue.pop(0), energy, heat, cmd)

    @staticmethod
    def _fire(power: float, energy: float, heat: float, cmd: dict) -> float:
        """``setFireBullet``: refused robot-side if the gun is hot or the energy is 0."""
        if heat > 0 or energy == 0:
            return heat
        cmd["fire_power"] = power
        p = min(energy, float(clamp_power(torch.tensor(power, dtype=torch.float64))))
        return heat + float(gun_heat(torch.tensor(p, dtype=torch.float64)))


@dataclass
class TraceReport:
    """Disagreement of one trace with the arena."""

    name: str
    max_error: dict[str, float] = field(default_factory=lambda: dict.fromkeys(ROW_QUANTITIES, 0.0))
    rows_compared: int = 0
    state_mismatches: int = 0
    events_expected: int = 0
    events_matched: int = 0
    events_extra: int = 0
    bullet_rows: int = 0
    bullet_max_error: float = 0.0
    bullet_mismatches: int = 0
    first_problems: list[str] = field(default_factory=list)
    order_effects: list[str] = field(default_factory=list)  # order-dependent moments of the replay
    order_explained: int = 0  # disagreements within the reach of an order effect
    unexplained: int = 0  # disagreements outside every order effect

    def passed(self, tolerance: float) -> bool:
        return (
            all(e <= tolerance for e in self.max_error.values())
            and self.state_mismatches == 0
            and self.events_matched == self.events_expected
            and self.events_extra == 0
            and self.bullet_mismatches == 0
            and self.bullet_max_error <= tolerance
        )

    def verdict(self, tolerance: float) -> str:
        """``PASS``; ``ORDER`` if every disagreement lies within an order effect; else ``FAIL``."""
        if self.passed(tolerance):
            return "PASS"
        return "ORDER" if self.order_effects and self.unexplained == 0 else "FAIL"

    def note(self, text: str) -> None:
        if len(self.first_problems) < 8:
            self.first_problems.append(text)


def _event_key(ev: dict) -> tuple:
    bullet = ev.get("bullet") or {}
    flat = {**ev, "bx": bullet.get("x"), "by": bullet.get("y")} if bullet else ev
    if "power" not in ev and "power" in bullet:
        flat["power"] = bullet["power"]
    return tuple(flat.get(f) for f in _EVENT_FIELDS.get(ev["type"], ()))


def _events_match(a: tuple, b: tuple, tol: float) -> bool:
    for x, y in zip(a, b, strict=True):
        if isinstance(x, float) or isinstance(y, float):
            if x is None or y is None or not (x == y or abs(_num(x) - _num(y)) <= tol):
                return False
        elif x != y:
            return False
    return True


def _without(key: tuple, typ: str) -> tuple:
    """An event key with its order-dependent field (``_ORDER_FIELDS``) blanked."""
    i = _EVENT_FIELDS[typ].index(_ORDER_FIELDS[typ])
    return key[:i] + (None,) + key[i + 1 :]


def _compare_events(rep: _Replay, expected: list[dict], got: list[dict], tol: float, who: str) -> None:
    """Multiset comparison per (round, t, type), numbers to ``tol``.

    An event left unmatched is matched again without its order-dependent field where the replay
    found that field order dependent (``_Replay.order_fields``); such a match is an order disagreement.
    """
    report = rep.report
    groups: dict[tuple, list] = defaultdict(lambda: [[], []])
    for ev in expected:
        if ev["type"] in _EVENT_FIELDS:
            groups[(ev.get("round", 0), ev["t"], ev["type"])][0].append(_event_key(ev))
    for ev in got:
        groups[(ev.get("round", 0), ev["t"], ev["type"])][1].append(_event_key(ev))
    for key in sorted(groups):
        r, t, typ = key
        exp, have = groups[key]
        report.events_expected += len(exp)
        left = list(have)
        unmatched = []
        for e in exp:
            for i, h in enumerate(left):
                if _events_match(e, h, tol):
                    report.events_matched += 1
                    del left[i]
                    break
            else:
                unmatched.append(e)
        for e in unmatched:
            if typ in _ORDER_FIELDS and (r, t, e[0]) in rep.order_fields:
                for i, h in enumerate(left):
                    if h[0] == e[0] and _events_match(_without(e, typ), _without(h, typ), tol):
                        rep.disagree(r, t, f"{who}: {key} {_ORDER_FIELDS[typ]} {e} (arena {h})", order=True)
                        del left[i]
                        break
                else:
                    rep.disagree(r, t, f"{who}: missing {key} {e} (got {have})")
            else:
                rep.disagree(r, t, f"{who}: missing {key} {e} (got {have})")
        report.events_extra += len(left)
        for h in left:
            rep.disagree(r, t, f"{who}: unexpected {key} {h}")


def _expected_bullets(trace: dict) -> dict[tuple, tuple]:
    """(round, t, owner, bullet id) -> (state, x, y) of every real bullet row."""
    cols = trace["bullet_columns"]
    out = {}
    for row in trace.get("bullets", []):
        r = dict(zip(cols, row, strict=True))
        if r["bulletId"] == 0:  # leader-death marker rows, not bullets
            continue
        out[(r.get("round", 0), r["t"], r["owner"], r["bulletId"])] = (r["state"], r["x"], r["y"])
    return out


class _Replay:
    """Book-keeping of one trace inside the batch."""

    def __init__(self, trace: dict, messages: dict[str, int]) -> None:
        self.trace = trace
        self.messages = messages
        self.name = Path(trace["_path"]).stem
        b = trace["battle"]
        self.rounds = int(b.get("numRounds", 1))
        self.recorded = int(b["recorded_turns"])
        self.natural = b.get("round_ended_naturally_at_turn") is not None
        self.bots = [ScriptBot(r["script"], messages) for r in trace["robots"]]
        self.names = [r["name"] for r in trace["robots"]]
        cols = trace["row_columns"]
        self.round_col = cols.index("round") if "round" in cols else None
        self.rows = [
            {(row[self.round_col] if self.round_col is not None else 0, row[0]): row for row in r["rows"]}
            for r in trace["robots"]
        ]
        self.events: list[list[dict]] = [[] for _ in self.bots]
        self.bullets: dict[tuple, tuple] = {}
        self.next_bullet_id = [2] * len(self.bots)
        self.slot_id: dict[int, int] = {}
        self.round = 0
        self.turns_before = 0  # battle turns of the earlier rounds
        self.finished = False
        self.report = TraceReport(self.name)
        self.diverge: dict[int, int] = {}  # round -> first turn whose outcome depends on Robocode's order
        self.order_fields: set[tuple] = set()  # (round, t, victim name): BulletHit energies order dependent
        self.effects: dict[tuple, str] = {}  # (round, t, what, who...) -> description
        # from the trace: (round, t, victim) -> bullets that hit it, {(owner, power, heading)}; death turns
        self.trace_hits, self.trace_deaths = _trace_hits_and_deaths(trace)
        _trace_order_effects(self)

    def order_effect(self, key: tuple, text: str, diverges: bool, victim: str | None = None) -> None:
        """Records the order-dependent moment ``key = (round, t, ...)`` (a later record replaces the text):
        ``diverges`` = everything from that turn on, else only ``victim``'s BulletHit energies of that turn."""
        r, t = key[0], key[1]
        if diverges:
            self.diverge[r] = min(self.diverge.get(r, t), t)
        if victim is not None:
            self.order_fields.add((r, t, victim))
        self.effects[key] = text

    def effect_lines(self) -> list[str]:
        out = []
        for key in sorted(self.effects, key=lambda k: (k[0], k[1])):
            where = f"r{key[0]} t={key[1]}" if self.rounds > 1 else f"t={key[1]}"
            out.append(f"{where}: {self.effects[key]}")
        return out

    def disagree(self, r: int, t: int, text: str, order: bool = False) -> None:
        """Counts and notes one disagreement, attributed to an order effect if it lies within one."""
        if order or (r in self.diverge and t >= self.diverge[r]):
            self.report.order_explained += 1
            self.report.note("(order) " + text)
        else:
            self.report.unexplained += 1
            self.report.note(text)

    def last_turn(self, decided: int) -> int:
        """The round's last turn: the end of the 150-turn tail, or where the recording stopped."""
        if decided >= 0:
            return min(decided + ROUND_TAIL_TURNS, 10**9 if self.natural else self.recorded)
        return 10**9 if self.natural else self.recorded


def _trace_hits_and_deaths(trace: dict) -> tuple[dict, set]:
    """The trace's bullet hits per (round, t, victim name) and its (round, t, name) deaths."""
    hits: dict[tuple, list] = defaultdict(list)
    deaths = set()
    for robot in trace["robots"]:
        for ev in robot["events"]:
            r, t, typ = ev.get("round", 0), ev["t"], ev["type"]
            bullet = ev.get("bullet") or {}
            if typ == "HitByBullet":
                _add_bullet(hits[(r, t, robot["name"])], (ev["name"], bullet.get("power"), bullet.get("heading")))
            elif typ == "BulletHit":
                _add_bullet(hits[(r, t, ev["name"])], (robot["name"], bullet.get("power"), bullet.get("heading")))
            elif typ == "Death":
                deaths.add((r, t, robot["name"]))
            elif typ == "RobotDeath":
                deaths.add((r, t, ev["name"]))
    return hits, deaths


def _add_bullet(bullets: list, bullet: tuple) -> None:
    """Adds (owner, power, heading) unless the same bullet is there already (numbers to 1e-6; a
    missing number matches any)."""
    for known in bullets:
        if known[0] == bullet[0] and all(
            a is None or b is None or abs(a - b) < 1e-6 for a, b in zip(known[1:], bullet[1:], strict=True)
        ):
            return
    bullets.append(bullet)


def _bullet_effect(rep: _Replay, r: int, t: int, victim: str, bullets: list, died: bool) -> None:
    """Two or more bullets hit ``victim`` in one turn: Robocode's random bullet order decides the energies
    in the BulletHit events (each reports the energy after its own hit) and, if the victim dies, which
    bullets hit at all (spec §6.4, §6.5, §16)."""
    owners = ", ".join(sorted({b[0] for b in bullets}))
    if died:
        text = (f"{victim} was hit by {len(bullets)} bullets ({owners}) and died: which of them hit, the "
                "BulletHit energies and everything from this turn on depend on the order in which Robocode "
                "updates the bullets (spec §6.4, §16)")  # fmt: skip
    else:
        text = (f"{victim} was hit by {len(bullets)} bullets ({owners}): the energies in their BulletHit "
                "events depend on the order in which Robocode updates the bullets (spec §6.4, §16)")  # fmt: skip
    rep.order_effect((r, t, "bullets", victim), text, diverges=died, victim=victim)


def _ram_effect(rep: _Replay, r: int, t: int, rammer: str, victim: str, mutual: bool) -> None:
    """A ram whose victim moved in the same turn: Robocode's random robot order decides which robot is at
    fault, where both end up and their energies (spec §8, §16)."""
    first, second = sorted((rammer, victim))
    what = f"{first} and {second} rammed each other" if mutual else f"{rammer} rammed {victim}, which moved too"
    text = (f"{what}: who is at fault, the positions and the energies from this turn on depend on the order in "
            "which Robocode moves the robots (spec §8, §16)")  # fmt: skip
    rep.order_effect((r, t, "ram", first, second), text, diverges=True)


def _trace_order_effects(rep: _Replay) -> None:
    """The order effects that the trace alone shows: several bullets on one robot in one turn, and rams
    (``HitRobot`` with ``atFault``) whose victim's row moved in that turn or which was at fault too."""
    for (r, t, victim), bullets in rep.trace_hits.items():
        if len(bullets) >= 2:
            _bullet_effect(rep, r, t, victim, bullets, (r, t, victim) in rep.trace_deaths)
    index = {name: j for j, name in enumerate(rep.names)}
    at_fault = set()
    for j, robot in enumerate(rep.trace["robots"]):
        for ev in robot["events"]:
            if ev["type"] == "HitRobot" and ev.get("atFault"):
                at_fault.add((ev.get("round", 0), ev["t"], j, index.get(ev["name"], -1)))
    for r, t, j, v in sorted(at_fault):
        if v < 0:
            continue
        now, before = rep.rows[v].get((r, t)), rep.rows[v].get((r, t - 1))
        moved = now is not None and before is not None and (now[2] != before[2] or now[3] != before[3])
        if moved or any(a[:3] == (r, t, v) for a in at_fault):
            _ram_effect(rep, r, t, rep.names[j], rep.names[v], (r, t, v, j) in at_fault)


def _build_batch(replays: list[_Replay]) -> tuple:
    b = len(replays)
    n = max(len(r.bots) for r in replays)
    team = torch.arange(n).repeat(b, 1)
    is_leader = torch.zeros(b, n, dtype=torch.bool)
    is_droid = torch.zeros(b, n, dtype=torch.bool)
    present = torch.zeros(b, n, dtype=torch.bool)
    positions = torch.full((b, n, 3), float("nan"), dtype=torch.float64)
    for i, rep in enumerate(replays):
        tr = rep.trace
        names = {}
        for j, robot in enumerate(tr["robots"]):
            present[i, j] = True
            if robot.get("team"):
                team[i, j] = names.setdefault(robot["team"], j)
            is_leader[i, j] = bool(robot.get("leader"))
            is_droid[i, j] = bool(robot.get("droid"))
            px, py, ph = tr["battle"]["initialPositions"][j]
            positions[i, j] = torch.tensor([px, py, ph * DEGREES_TO_RADIANS], dtype=torch.float64)
    battle = [r.trace["battle"] for r in replays]
    state = new_state(
        width=torch.tensor([float(x["width"]) for x in battle], dtype=torch.float64),
        height=torch.tensor([float(x["height"]) for x in battle], dtype=torch.float64),
        team=team,
        is_leader=is_leader,
        is_droid=is_droid,
        present=present,
        gun_cooling_rate=torch.tensor([float(x["gunCoolingRate"]) for x in battle], dtype=torch.float64),
        inactivity_time=torch.tensor([int(x["inactivityTime"]) for x in battle]),
        round_tail_turns=torch.full((b,), ROUND_TAIL_TURNS),
        seed=torch.tensor([int(x.get("randomSeed", 0)) for x in battle]),
        battle_id=torch.arange(b),
        dtype=torch.float64,
        positions=positions,
    )
    return state, positions


def _compare_rows(rep: _Replay, i: int, snap: dict, tol: float) -> None:
    """Compares the arena's snapshot of battle ``i`` with the trace rows of this (round, t)."""
    t = int(snap["time"][i])
    for j, rows in enumerate(rep.rows):
        row = rows.get((rep.round, t))
        if row is None:
            continue
        rep.report.rows_compared += 1
        for q in ROW_QUANTITIES:
            keys = ("heading", "gunHeading", "radarHeading") if q == "heading" else (q,)
            for k in keys:
                err = abs(snap[k][i][j] - _num(row[_ROW_INDEX[k]]))
                if err > rep.report.max_error[q]:
                    rep.report.max_error[q] = err
                if err > tol:
                    rep.disagree(
                        rep.round,
                        t,
                        f"{rep.names[j]} r{rep.round} t={t} {k}: arena {snap[k][i][j]!r} trace {row[_ROW_INDEX[k]]!r}",
                    )
        if STATE_NAMES[snap["state"][i][j]] != row[1]:
            rep.report.state_mismatches += 1
            rep.disagree(
                rep.round,
                t,
                f"{rep.names[j]} r{rep.round} t={t} state: arena {STATE_NAMES[snap['state'][i][j]]} trace {row[1]}",
            )


def _record_events(rep: _Replay, i: int, t: int, ev, state, alive0: list[bool], decided_now: bool, before,
                   halted: bool = False) -> None:  # fmt: skip
    """Turns battle ``i``'s TurnEvents of turn ``t`` into Robocode-like per-robot events and notes the turn's
    order effects (``before``: the snapshot before the turn). ``halted``: the robots' programs were
    stopped in the round tail (spec 14.2): they get no events, but their bullets fly on and are recorded."""
    nb = len(rep.bots)
    names = rep.names
    r = rep.round
    running = [alive0[j] and not halted for j in range(nb)]
    out = rep.events

    def add(j: int, typ: str, **fields_) -> None:
        if running[j]:
            out[j].append({"round": r, "t": t, "type": typ, **fields_})

    g = {k: ev[k][i] for k in _EVENT_TENSORS}
    energy, heading, velocity = state["energy"][i], state["heading"][i], state["velocity"][i]
    alive, team = state["alive"][i], state["team"][i]
    for j in range(nb):
        for k in range(nb):
            if g["scanned"][j][k]:
                add(j, "ScannedRobot", name=names[k], bearing=g["scan_bearing"][j][k],
                    distance=g["scan_distance"][j][k], energy=energy[k], heading=heading[k], velocity=velocity[k])  # fmt: skip
        if g["wall_hit"][j]:
            add(j, "HitWall", bearing=g["wall_bearing"][j])
        v = g["ram_victim"][j]
        if v >= 0:
            add(j, "HitRobot", name=names[v], bearing=g["ram_bearing"][j], atFault=True)
            add(v, "HitRobot", name=names[j], bearing=g["ram_victim_bearing"][j], atFault=False)
    per = state["per"]
    for j in range(nb):  # new bullets get the robot's next bullet id
        slot = g["fired_slot"][j]
        if slot >= 0:
            rep.slot_id[slot] = rep.next_bullet_id[j]
            rep.next_bullet_id[j] += 1
    for k in range(nb * per):
        if not g["bullet_flew"][k]:
            continue
        o = g["bullet_owner"][k]
        p = g["bullet_power"][k]
        v = g["bullet_victim"][k]
        if v >= 0:
            add(o, "BulletHit", name=names[v], energy=g["bullet_hit_energy"][k], bx=g["bullet_hit_x"][k],
                by=g["bullet_hit_y"][k])  # fmt: skip
            add(v, "HitByBullet", name=names[o], bearing=g["bullet_hit_bearing"][k], power=p)
            st = "HIT_VICTIM"
        elif g["bullet_missed"][k]:
            add(o, "BulletMissed", power=p)
            st = "HIT_WALL"
        elif g["bullet_hit_bullet"][k] >= 0:
            add(o, "BulletHitBullet", power=p)
            st = "HIT_BULLET"
        else:
            st = "MOVING"
        rep.bullets[(r, t, o, rep.slot_id.get(k, -1))] = (st, g["bullet_x"][k], g["bullet_y"][k])
    for j in range(nb):
        m = g["message"][j]
        if m >= 0:
            text = next(s for s, c in rep.messages.items() if c == m)
            for k in range(nb):
                if k != j and team[k] == team[j] and alive[k]:
                    add(k, "Message", sender=names[j], message=text)
    for j in range(nb):
        if g["died"][j]:
            add(j, "Death")
            for k in range(nb):
                if k != j and alive[k]:
                    add(k, "RobotDeath", name=names[j])
    if decided_now:
        for j in range(nb):
            if running[j]:
                add(j, "RoundEnded", turns=t, totalTurns=rep.turns_before + t)
                if alive[j]:
                    add(j, "Win")
    _arena_order_effects(rep, i, t, g, state, before)


def _arena_order_effects(rep: _Replay, i: int, t: int, g: dict, state, before) -> None:
    """The order effects of the arena's turn ``t`` (joined with the trace's view of the same turn)."""
    r, names, nb = rep.round, rep.names, len(rep.bots)
    hits: dict[int, list] = defaultdict(list)
    for k in range(nb * state["per"]):
        v = g["bullet_victim"][k]
        if v >= 0:
            _add_bullet(hits[v], (names[g["bullet_owner"][k]], g["bullet_power"][k], g["bullet_heading"][k]))
    for v, bullets in hits.items():
        both = list(rep.trace_hits.get((r, t, names[v]), []))
        for bullet in bullets:
            _add_bullet(both, bullet)
        if len(both) >= 2:
            _bullet_effect(rep, r, t, names[v], both, g["died"][v] or (r, t, names[v]) in rep.trace_deaths)
    x, y = state["x"][i], state["y"][i]
    for j in range(nb):
        v = g["ram_victim"][j]
        if v >= 0 and (x[v] != before["x"][i][v] or y[v] != before["y"][i][v] or g["ram_victim"][v] >= 0):
            _ram_effect(rep, r, t, names[j], names[v], g["ram_victim"][v] == j)


_EVENT_TENSORS = (
    "scanned", "scan_bearing", "scan_distance", "wall_hit", "wall_bearing", "ram_victim", "ram_bearing",
    "ram_victim_bearing", "bullet_victim", "bullet_owner", "bullet_power", "bullet_heading", "bullet_hit_bearing",
    "bullet_missed", "bullet_hit_bullet", "bullet_hit_x", "bullet_hit_y", "bullet_hit_energy", "bullet_x",
    "bullet_y", "bullet_flew", "fired_slot", "message", "died",
)  # fmt: skip


def _snapshot(state) -> dict:
    return {
        "time": state.time.tolist(),
        "x": state.x.tolist(),
        "y": state.y.tolist(),
        "heading": state.heading.tolist(),
        "gunHeading": state.gun_heading.tolist(),
        "radarHeading": state.radar_heading.tolist(),
        "velocity": state.velocity.tolist(),
        "energy": state.energy.tolist(),
        "gunHeat": state.gun_heat.tolist(),
        "state": state.robot_state.tolist(),
    }


def _engine(backend: str) -> tuple:
    """(step, start_round) of ``backend``: the torch engine or the compiled one (``paltorch.compiled.arena``)."""
    if backend == "torch":
        return step, start_round
    if backend == "numba":
        from paltorch.compiled.arena.spawn import start_round_state
        from paltorch.compiled.arena.step import step_state

        return step_state, start_round_state
    raise ValueError(f"unknown backend {backend!r} (allowed: {', '.join(BACKENDS)})")


def run_conformance(paths: list[str | Path], tolerance: float = 1e-9, backend: str = "torch") -> list[TraceReport]:
    """Replays the traces ``paths`` in one batch on ``backend`` (``BACKENDS``); one report per trace.

    An unknown backend, no paths or a bad trace file raise ``ValueError``.
    """
    step_fn, start_round_fn = _engine(backend)
    traces = [load_trace(p) for p in paths]
    if not traces:
        raise ValueError("no trace files given")
    messages: dict[str, int] = {}  # broadcast text -> int64 code, shared by the batch
    replays = [_Replay(t, messages) for t in traces]
    state, positions = _build_batch(replays)
    b, n = state.num_battles, state.num_robots
    fields_ = ("distance", "body_turn", "gun_turn", "radar_turn", "max_velocity", "max_turn_rate", "fire_power",
               "adjust_gun_for_body", "adjust_radar_for_gun", "adjust_radar_for_body", "message")  # fmt: skip
    masks = {"fire_power": "fire", "message": None}
    while not all(r.finished for r in replays):
        snap = _snapshot(state)
        decided = state.decided_turn.tolist()
        for i, rep in enumerate(replays):
            if not rep.finished:
                _compare_rows(rep, i, snap, tolerance)
        # robot side: every running robot executes its script for time t
        values = {f: [[0.0] * n for _ in range(b)] for f in fields_}
        values["message"] = [[-1] * n for _ in range(b)]
        given = {f: [[False] * n for _ in range(b)] for f in fields_}
        for i, rep in enumerate(replays):
            t = snap["time"][i]
            halted = decided[i] >= 0 and t > decided[i] + ROUND_TAIL_HALT_TURNS
            if rep.finished or halted:
                continue
            for j, bot in enumerate(rep.bots):
                if snap["state"][i][j] == STATE_NAMES.index("DEAD"):
                    continue
                cmd: dict = {}
                bot.act(t, snap["energy"][i][j], snap["gunHeat"][i][j], cmd)
                for f, v in cmd.items():
                    values[f][i][j] = v
                    given[f][i][j] = True
        c = Commands.idle(b, n)
        for f in fields_:
            dtype = torch.int64 if f == "message" else (torch.bool if f.startswith("adjust") else torch.float64)
            setattr(c, f, torch.tensor(values[f], dtype=dtype))
            mask = masks.get(f, "set_" + f)
            if mask:
                setattr(c, mask, torch.tensor(given[f]))
        alive0 = state.alive.tolist()
        was_over = state.round_over.tolist()
        state, ev = step_fn(state, c)
        now = state.time.tolist()
        ev_lists = {k: getattr(ev, k).tolist() for k in _EVENT_TENSORS}
        st_lists = {k: getattr(state, k).tolist() for k in ("energy", "heading", "velocity", "alive", "team", "x", "y")}
        st_lists["per"] = state.bullets_per_robot
        decided_now = state.round_over.tolist()
        for i, rep in enumerate(replays):
            if rep.finished:
                continue
            d = state.decided_turn[i].item()
            halted = d >= 0 and now[i] > d + ROUND_TAIL_HALT_TURNS  # programs stopped: no events (spec 10.5)
            _record_events(rep, i, now[i], ev_lists, st_lists, alive0[i], decided_now[i] and not was_over[i], snap,
                           halted)  # fmt: skip
        restart = torch.zeros(b, dtype=torch.bool)
        for i, rep in enumerate(replays):
            if rep.finished:
                continue
            d = state.decided_turn[i].item()
            if now[i] >= rep.last_turn(d):
                _compare_rows(rep, i, _snapshot(state), tolerance)
                rep.turns_before += now[i]
                if rep.round + 1 < rep.rounds and d >= 0:
                    rep.round += 1
                    restart[i] = True
                    for bot in rep.bots:
                        bot.reset()
                else:
                    rep.finished = True
        if bool(restart.any()):
            state = start_round_fn(state, restart, positions)
    for rep in replays:
        for j, robot in enumerate(rep.trace["robots"]):
            _compare_events(rep, robot["events"], rep.events[j], tolerance, rep.names[j])
        _compare_bullets(rep, tolerance)
        rep.report.order_effects = rep.effect_lines()
    return [r.report for r in replays]


def _compare_bullets(rep: _Replay, tol: float) -> None:
    """Bullet-table rows of the trace against the arena's, keyed by (round, t, owner, bullet id)."""
    expected = _expected_bullets(rep.trace)
    recorded_t = {(k[0], k[1]) for k in expected}
    for key, (st, x, y) in expected.items():
        rep.report.bullet_rows += 1
        got = rep.bullets.get(key)
        if got is None or got[0] != st:
            rep.report.bullet_mismatches += 1
            rep.disagree(key[0], key[1], f"bullet {key}: trace {st} ({x}, {y}) arena {got}")
            continue
        err = max(abs(got[1] - x), abs(got[2] - y))
        rep.report.bullet_max_error = max(rep.report.bullet_max_error, err)
        if err > tol:
            rep.disagree(key[0], key[1], f"bullet {key}: trace ({x}, {y}) arena ({got[1]}, {got[2]})")
    for key in rep.bullets:
        if (key[0], key[1]) in recorded_t and key not in expected:
            rep.report.bullet_mismatches += 1
            rep.disagree(key[0], key[1], f"bullet {key}: arena {rep.bullets[key]} not in trace")


def format_reports(reports: list[TraceReport], tolerance: float) -> str:
    """A table: per trace the largest errors, event and bullet agreement, PASS / ORDER / FAIL; under a trace
    that does not pass, its order effects and first problems."""
    head = f"{'trace':24s} {'x':>8s} {'y':>8s} {'heading':>8s} {'velocity':>8s} {'energy':>8s} {'gunHeat':>8s}  {'events':>11s} {'bullets':>11s}  result"
    lines = [head, "-" * len(head)]
    for r in reports:
        e = r.max_error
        verdict = r.verdict(tolerance)
        lines.append(
            f"{r.name:24s} "
            + " ".join(f"{e[q]:8.1e}" for q in ROW_QUANTITIES)
            + f"  {r.events_matched:>5d}/{r.events_expected:<5d} {r.bullet_rows - r.bullet_mismatches:>5d}/{r.bullet_rows:<5d}  {verdict}"
            + (f" (+{r.events_extra} extra events)" if r.events_extra else "")
            + (f" (state mismatches: {r.state_mismatches})" if r.state_mismatches else "")
        )
        if verdict != "PASS":
            lines.extend(f"    Robocode order effect: {e}" for e in r.order_effects)
            if verdict == "ORDER":
                lines.append(
                    f"    all {r.order_explained} disagreements lie within these effects: Robocode's random order "
                    "decides them (spec §16), a deterministic engine cannot replay them"
                )
            elif r.order_explained:
                lines.append(f"    ({r.order_explained} disagreements within order effects, {r.unexplained} outside)")
            lines.extend("    " + p for p in r.first_problems)
    return "\n".join(lines)
