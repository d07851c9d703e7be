"""Robocode-like matches between scripted and PAL teams, outside TorchRL (``scripts/battle.py``).

``play`` runs B battles of ``rounds`` rounds each and reports every round's decisive turn and
winner plus per-team totals: on numba with the compiled match kernel, many turns per call
(``paltorch.compiled.match``), elsewhere all battles advancing together one turn per step
(``play_turn_by_turn``; both give the same numbers on numba). ``"random"`` is a PAL team whose
agents choose uniformly random actions from the battles' EXPLORATION streams.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from paltorch.arena import ArenaConfig, make_geometry, rng, start_round, step
from paltorch.arena.config import check_backend, check_engine, default_backend
from paltorch.robots.lineup import Lineup
from paltorch.robots.programs import NUM_ACTIONS, ROLES, PalPrograms
from paltorch.robots.sample_team import SampleTeamPrograms
from paltorch.robots.tactics import Tactics

TEAMS = ("sample_team", "random")
_PROGRAM = {"sample_team": "sample_team", "random": "pal"}
WINNER_NAMES = ("draw", "a", "b")


@dataclass
class MatchResult:
    """Every round of every battle, and per-team totals (index 0 = team a, 1 = team b)."""

    rounds: list[dict]  # {"battle", "round", "decided_turn", "winner"} in (battle, round) order
    rounds_won: list[int]
    draws: int
    survivors: list[int]  # living robots of the team at the decisive turns, summed over rounds
    bullet_damage: list[float]  # damage its bullets dealt to enemies (capped at the victim's energy)
    shots: list[int]
    hits: list[int]  # its bullets that hit an enemy
    turns: int  # battle-turns simulated


def random_actions(seed: Tensor, battle_id: Tensor, counter: Tensor, n: int, dtype: torch.dtype) -> dict[str, Tensor]:
    """``[B, N]`` uniformly random actions per role from the EXPLORATION streams."""
    lanes = torch.arange(n * len(ROLES), device=seed.device).view(len(ROLES), n)
    u = rng.uniform(seed, battle_id, rng.EXPLORATION, counter, lanes, dtype)  # [B, 3, N]
    return {r: (u[:, i] * NUM_ACTIONS[r]).to(torch.int64).clamp(max=NUM_ACTIONS[r] - 1) for i, r in enumerate(ROLES)}


def _check_teams(team_a: str, team_b: str) -> None:
    for key, name in (("team_a", team_a), ("team_b", team_b)):
        if name not in TEAMS:
            raise ValueError(f"{key} must be one of {list(TEAMS)}, got {name!r}")


def _check_count(key: str, value) -> None:
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{key} must be an integer >= 1, got {value!r}")


class Match:
    """B battles of team a (robots 0..R-1) against team b, advanced one turn per ``step``.

    One ``step`` runs both teams' programs, the arena turn and the programs' perception (on numba all
    in the compiled kernel); ``restart`` starts the next round of the battles whose round is over.
    ``state`` is the battles' ``ArenaState`` after the last step (on numba: views of the engine's
    buffers). ``robocode_names``: sample-team leaders tell teammates as Robocode 1.9.3.9 does
    (``names.py``). ``backend``: ``"numba"``, ``"torch"`` or ``"pymunk"``; None: the arena config's,
    or numba on the CPU when no config is given."""

    def __init__(
        self,
        team_a: str,
        team_b: str,
        battles: int,
        seed: int = 0,
        arena: ArenaConfig | None = None,
        tactics: Tactics | None = None,
        robots_per_team: int = 5,
        robocode_names: bool = True,
        backend: str | None = None,
    ) -> None:
        _check_teams(team_a, team_b)
        _check_count("battles", battles)
        r, b = robots_per_team, battles
        cfg = arena or ArenaConfig(num_battles=b, teams=[0] * r + [1] * r, seed=seed)
        backend = backend or (cfg.backend if arena is not None else default_backend(cfg.device))
        check_backend(backend)
        check_engine(backend, cfg.device, cfg.dtype)
        dev, self.dtype = torch.device(cfg.device), cfg.torch_dtype
        tactics = tactics or Tactics()
        lineup = Lineup.build(([_PROGRAM[team_a]] * b, [_PROGRAM[team_b]] * b), r, dev, robocode_names=robocode_names)
        self.lineup, self.backend, self.battles = lineup, backend, b
        self.state = lineup.new_state(cfg, seed, torch.arange(b, device=dev))
        self.num_robots = self.state.num_robots
        self.pal = PalPrograms(b, self.num_robots, tactics, self.dtype, dev)
        self.sample = SampleTeamPrograms(b, self.num_robots, self.dtype, dev, lineup.believed_mate)
        self.sample.start_round(torch.ones(b, dtype=torch.bool, device=dev), self.state)
        self._choose = {role: self.state.alive & ~lineup.scripted for role in ROLES}
        self._has_pal = bool((~lineup.scripted).any())  # any PAL robot to draw actions for
        self.compiled = None
        self._tally = None  # advance's figures on numba (paltorch.compiled.match.MatchArrays)
        if backend == "numba":  # the compiled engine runs both teams' programs and the arena in one kernel
            from paltorch.compiled.engine import CompiledBattles

            self.compiled = CompiledBattles(self.state, self.pal, self.sample, lineup.scripted, tactics, None)
            self.compiled.reset()
            self.state = self.compiled.state  # views of the engine's buffers: they follow every step
        self._geometry = make_geometry(backend)

    def step(self):
        """One turn of every battle; the PAL robots choose uniformly random actions. Returns the turn's events."""
        s = self.state
        if self.compiled is not None:
            if self._has_pal:  # (the draws are stateless: skipping them changes no number)
                actions = random_actions(s.seed, s.battle_id, s.total_turns, self.num_robots, self.dtype)
                for i, role in enumerate(ROLES):
                    self.compiled.env.actions[i] = actions[role].numpy()
            self.compiled.step()
            return self.compiled.events
        actions = random_actions(s.seed, s.battle_id, s.total_turns, self.num_robots, self.dtype)
        lineup = self.lineup
        commands = lineup.merge(self.sample.commands(s), self.pal.commands(s, actions, self._choose))
        self.state, events = step(s, commands, validate=False, geometry=self._geometry)
        report = self.pal.after_turn(self.state, lineup.pal_view(events))
        self.sample.after_turn(self.state, events)
        self._choose = {role: report.choose[role] & ~lineup.scripted for role in ROLES}
        return events

    def advance(self, turns: int) -> int:
        """``turns`` turns of every battle, each round followed by the next as it ends (``step``, then
        ``restart`` of the battles whose round is over). Returns the number of rounds that ended.

        On numba one kernel call plays them all (``paltorch.compiled.match``), with the same numbers
        as ``turns`` steps; ``events`` then hold the last turn's only."""
        _check_count("turns", turns)
        if self.compiled is None:
            ended = 0
            for _ in range(turns):
                self.step()
                over = self.state.round_done
                n = int(over.sum())
                if n:
                    self.restart(over)
                    ended += n
            return ended
        from paltorch.compiled import match as compiled_match

        if self._tally is None:
            self._tally = compiled_match.match_arrays(self.battles, self.num_robots, 0)
        before = int(self._tally.played.sum())
        compiled_match.play_turns(self.compiled, self._tally, turns, has_pal=self._has_pal)
        return int(self._tally.played.sum()) - before

    def restart(self, over: Tensor) -> None:
        """Starts the next round of the battles in ``over`` ``[B]`` (bool)."""
        if self.compiled is not None:
            self.compiled.reset(over.numpy())
            return
        self.state = start_round(self.state, over)
        self.pal.start_round(over)
        self.sample.start_round(over, self.state)
        alive = self.state.alive & ~self.lineup.scripted
        self._choose = {role: torch.where(over[:, None], alive, self._choose[role]) for role in ROLES}


def play(
    team_a: str,
    team_b: str,
    rounds: int,
    battles: int,
    seed: int = 0,
    arena: ArenaConfig | None = None,
    tactics: Tactics | None = None,
    robots_per_team: int = 5,
    robocode_names: bool = True,
    backend: str | None = None,
) -> MatchResult:
    """Plays ``battles`` battles of ``rounds`` rounds of team a (robots 0..R-1) against team b.

    The keys are ``Match``'s; every battle plays on until all have played ``rounds`` rounds (on
    numba in the compiled match kernel, elsewhere ``play_turn_by_turn``)."""
    _check_teams(team_a, team_b)
    _check_count("rounds", rounds)
    match = Match(team_a, team_b, battles, seed, arena, tactics, robots_per_team, robocode_names, backend)
    if match.compiled is not None:
        return _play_compiled(match, rounds)
    return play_turn_by_turn(match, rounds)


# Turns per kernel call of _play_compiled: a call returns to Python (Ctrl-C) within about a second.
_TURNS_PER_CALL = 1000


def _play_compiled(match: Match, rounds: int) -> MatchResult:
    """``play_turn_by_turn``'s result from the compiled match kernel, many turns per call."""
    from paltorch.compiled import match as compiled_match

    b = match.battles
    m = compiled_match.match_arrays(b, match.num_robots, rounds)
    per_battle = torch.zeros(b, dtype=torch.int64)
    while bool((m.played < rounds).any()):
        compiled_match.play_turns(match.compiled, m, _TURNS_PER_CALL, rounds, match._has_pal)
        per_battle += torch.from_numpy(m.turns)
    turns = int(per_battle.max()) * b
    out = [
        {"battle": i, "round": c, "decided_turn": int(m.decided_turn[i, c]),
         "winner": WINNER_NAMES[int(m.round_winner[i, c])]}
        for i in range(b) for c in range(rounds)
    ]  # fmt: skip
    won = [sum(row["winner"] == w for row in out) for w in ("a", "b")]
    return MatchResult(
        rounds=out, rounds_won=won, draws=sum(row["winner"] == "draw" for row in out),
        survivors=torch.from_numpy(m.survivors).sum(0).tolist(),
        bullet_damage=torch.from_numpy(m.damage).to(match.dtype).sum(0).tolist(),
        shots=torch.from_numpy(m.shots).sum(0).tolist(), hits=torch.from_numpy(m.hits).sum(0).tolist(), turns=turns,
    )  # fmt: skip


def play_turn_by_turn(match: Match, rounds: int) -> MatchResult:
    """``play`` of a fresh ``match``, all battles advancing together one ``Match.step`` at a time."""
    b, dt, dev = match.battles, match.dtype, match.state.alive.device
    team_of = (match.state.team > 0).to(torch.int64)  # [B, N] 0 = team a, 1 = team b
    played = torch.zeros(b, dtype=torch.int64, device=dev)
    winner = torch.zeros(b, dtype=torch.int64, device=dev)  # [B] 0 draw, 1 a, 2 b (at the decisive turn)
    survivors = torch.zeros(b, 2, dtype=torch.int64, device=dev)
    totals = {
        k: torch.zeros(b, 2, dtype=dt if k == "damage" else torch.int64, device=dev)
        for k in ("damage", "shots", "hits")
    }
    rows: list[tuple[Tensor, ...]] = []
    turns = 0
    while bool((played < rounds).any()):
        playing = (played < rounds)[:, None]  # [B, 1]
        energy_before = match.state.energy.clone()
        events = match.step()
        state = match.state
        turns += b
        # team totals of the battles still playing
        victim = events.bullet_victim  # [B, K]
        hit = victim >= 0
        owner_team = torch.gather(team_of, 1, events.bullet_owner)
        enemy_hit = hit & (owner_team != torch.gather(team_of, 1, victim.clamp(min=0)))
        dealt = torch.minimum(events.bullet_damage, torch.gather(energy_before, 1, victim.clamp(min=0)))
        for k, per_slot in (("damage", torch.where(enemy_hit, dealt, 0.0)), ("hits", enemy_hit.to(torch.int64))):
            totals[k] += torch.zeros_like(totals[k]).scatter_add_(1, owner_team, per_slot) * playing
        totals["shots"] += (
            torch.zeros_like(totals["shots"]).scatter_add_(1, team_of, events.fired.to(torch.int64)) * playing
        )
        decided = events.round_decided
        team = events.winner_team
        winner = torch.where(decided, torch.where(team < 0, 0, torch.where(team == 0, 1, 2)), winner)
        alive_by_team = torch.zeros_like(survivors).scatter_add_(1, team_of, state.alive.to(torch.int64))
        survivors += torch.where(decided[:, None] & playing, alive_by_team, 0)
        over = state.round_done
        if bool(over.any()):
            rows.append(
                (
                    torch.nonzero(over & playing[:, 0]).squeeze(-1),
                    played.clone(),
                    state.decided_turn.clone(),
                    winner.clone(),
                )
            )
            played = played + over.to(torch.int64)
            match.restart(over)
    out = []
    for idx, rnd, turn, win in rows:
        for i in idx.tolist():
            out.append(
                {"battle": i, "round": int(rnd[i]), "decided_turn": int(turn[i]), "winner": WINNER_NAMES[int(win[i])]}
            )
    out.sort(key=lambda row: (row["battle"], row["round"]))
    won = [sum(row["winner"] == w for row in out) for w in ("a", "b")]
    return MatchResult(
        rounds=out, rounds_won=won, draws=sum(row["winner"] == "draw" for row in out),
        survivors=survivors.sum(0).tolist(), bullet_damage=totals["damage"].sum(0).tolist(),
        shots=totals["shots"].sum(0).tolist(), hits=totals["hits"].sum(0).tolist(), turns=turns,
    )  # fmt: skip
