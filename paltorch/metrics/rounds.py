"""``RoundRecorder``: one row of metrics per battle and round, collected on the fly.

Every turn it counts the actions the agents chose (per battle, team, role and action); when a
battle's round ends it stores the round's team and robot energy derivatives (DESIGN §3.7), the
round length, the winner, shots, hits and turns fought per robot, and the action counts. The batch
moves together, but battles finish rounds at different turns: a battle that has played all its
rounds is no longer recorded (``active``).
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDictBase
from torch import Tensor

from paltorch.metrics.energy_derivative import robot_ed
from paltorch.pal.personality import ROLES, TALLIES

NUM_ACTIONS = {role: len(TALLIES[role]) for role in ROLES}
ROBOT_COUNTS = ("shots", "hits", "teammate_hits", "turns_fought")  # per robot, from the env's "robots" group


class RoundRecorder:
    """Per-round metrics of ``B`` battles over ``rounds`` rounds.

    Args:
        num_battles: B. rounds: rounds each battle plays. teams, robots_per_team: T, R.
        dtype, device: of the energy tensors.
    """

    def __init__(self, num_battles: int, rounds: int, teams: int, robots_per_team: int, dtype, device) -> None:
        b, t, r = num_battles, teams, robots_per_team
        n = t * r
        self.rounds, self.teams, self.robots_per_team = rounds, t, r
        self.done_rounds = torch.zeros(b, dtype=torch.int64, device=device)  # [B] rounds finished
        self.team_ed = torch.zeros(b, rounds, t, dtype=dtype, device=device)  # [B, rounds, T]
        self.robot_ed = torch.zeros(b, rounds, n, dtype=dtype, device=device)  # [B, rounds, N]
        self.decided_turn = torch.zeros(b, rounds, dtype=torch.int64, device=device)  # [B, rounds]
        self.winner = torch.zeros(b, rounds, dtype=torch.int64, device=device)  # [B, rounds] 0 draw, 1/2 team
        self.counts = {k: torch.zeros(b, rounds, n, dtype=torch.int32, device=device) for k in ROBOT_COUNTS}
        self.actions = {
            role: torch.zeros(b, rounds, t, a, dtype=torch.int32, device=device) for role, a in NUM_ACTIONS.items()
        }  # role -> [B, rounds, T, A]
        self.round_actions = {
            role: torch.zeros(b, t, a, dtype=torch.int32, device=device) for role, a in NUM_ACTIONS.items()
        }  # role -> [B, T, A] choices in the current round

    _PER_ROUND = ("team_ed", "robot_ed", "decided_turn", "winner")  # [B, rounds, ...] tensors (and counts, actions)

    def __getstate__(self) -> dict:
        """For checkpoints: the per-round tensors only up to the last played round (clones, so that
        ``torch.save`` does not write their whole storage); ``__setstate__`` pads them back with zeros."""
        played = int(self.done_rounds.max()) if self.done_rounds.numel() else 0
        d = dict(self.__dict__)
        cut = lambda t: t[:, :played].clone()  # noqa: E731
        for name in self._PER_ROUND:
            d[name] = cut(d[name])
        d["counts"] = {k: cut(v) for k, v in self.counts.items()}
        d["actions"] = {k: cut(v) for k, v in self.actions.items()}
        d["_played_rounds"] = played
        return d

    def __setstate__(self, d: dict) -> None:
        d = dict(d)
        if d.pop("_played_rounds", None) is not None:  # a cut checkpoint: pad to ``rounds`` with zeros
            rounds = d["rounds"]

            def pad(t: Tensor) -> Tensor:
                full = torch.zeros(t.shape[0], rounds, *t.shape[2:], dtype=t.dtype, device=t.device)
                full[:, : t.shape[1]] = t
                return full

            for name in self._PER_ROUND:
                d[name] = pad(d[name])
            d["counts"] = {k: pad(v) for k, v in d["counts"].items()}
            d["actions"] = {k: pad(v) for k, v in d["actions"].items()}
        self.__dict__.update(d)

    @property
    def active(self) -> Tensor:
        """``[B]`` battles with rounds still to play."""
        return self.done_rounds < self.rounds

    def count_choices(self, td: TensorDictBase) -> None:
        """Adds the choices of one turn (``(role, "action")`` where ``(role, "mask")``) to the round's counts."""
        for role in ROLES:
            action = td.get((role, "action"))  # [B, T, R]
            mask = td.get((role, "mask"))  # [B, T, R]
            b, t, r = action.shape
            self.round_actions[role].view(b * t, -1).scatter_add_(
                1, action.reshape(b * t, r), mask.reshape(b * t, r).to(torch.int32)
            )

    def end_rounds(self, nxt: TensorDictBase) -> Tensor:
        """Stores the rounds that ended at this step (``nxt`` = the step's ``"next"``); returns ``[B]`` done.

        Call once per step; cheap when no round ended (one host sync).
        """
        done = nxt.get("done").squeeze(-1) & self.active  # [B]
        if not bool(done.any()):
            return done
        rows = done.nonzero().squeeze(-1)  # [D] battles whose round ended
        col = self.done_rounds[rows]  # [D] their round index
        robots = nxt.get("robots")[rows]  # [D, T, R]
        d = rows.numel()
        ed = robot_ed(robots.get("energy_final"), robots.get("energy_start"), robots.get("turns_fought"))  # [D, T, R]
        self.robot_ed[rows, col] = ed.reshape(d, -1)
        self.team_ed[rows, col] = ed.mean(-1)
        self.decided_turn[rows, col] = nxt.get("turn")[rows, 0]
        self.winner[rows, col] = nxt.get("winner")[rows, 0]
        for key in ROBOT_COUNTS:
            self.counts[key][rows, col] = robots.get(key).reshape(d, -1).to(torch.int32)
        for role in ROLES:
            self.actions[role][rows, col] = self.round_actions[role][rows]
            self.round_actions[role][rows] = 0
        self.done_rounds[rows] += 1
        return done

    def rows(self, battles: slice) -> dict[str, np.ndarray]:
        """The metrics-file columns of ``battles``: one row per (battle, round), battle-major."""
        sl = slice(battles.start, battles.stop)
        b = sl.stop - sl.start
        rounds = self.rounds
        flat = lambda x: x[sl].reshape(b * rounds, *x.shape[2:]).cpu().numpy()  # noqa: E731
        out = {
            "replication": np.repeat(np.arange(b, dtype=np.int64), rounds),
            "round": np.tile(np.arange(rounds, dtype=np.int64), b),
            "team_ed": flat(self.team_ed),
            "robot_ed": flat(self.robot_ed),
            "decided_turn": flat(self.decided_turn),
            "winner": flat(self.winner),
        }
        out.update({k: flat(v).astype(np.int64) for k, v in self.counts.items()})
        out.update({f"actions_{role}": flat(v).astype(np.int64) for role, v in self.actions.items()})
        return out
