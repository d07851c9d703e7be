"""Who plays: two teams of R robots per battle, each run by a program kind (DESIGN §3.2).

``"pal"`` robots run ``PalPrograms`` (their agents choose the role actions); ``"sample_team"``
robots run the MyFirstTeam port (leader + droids). Team 0 holds robots ``0..R-1``, team 1
``R..2R-1``; robot 0 of a team is its leader.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import torch
from torch import Tensor

from paltorch.arena import ArenaConfig, ArenaState, new_state
from paltorch.arena.commands import NO_MESSAGE, Commands
from paltorch.arena.events import TurnEvents
from paltorch.robots.names import believed_teammates, team_classes

PROGRAM_KINDS = ("pal", "sample_team")
NUM_TEAMS = 2


def check_kinds(key: str, kinds: str | Sequence[str], b: int, allowed: Sequence[str]) -> list[str]:
    """One program kind per battle from a name or a list; ``ValueError`` naming ``key`` otherwise."""
    names = [kinds] * b if isinstance(kinds, str) else list(kinds)
    if len(names) != b:
        raise ValueError(f"{key} must be one of {list(allowed)} or a list of {b} of them, got {len(names)} entries")
    for i, name in enumerate(names):
        if name not in allowed:
            where = key if isinstance(kinds, str) else f"{key}[{i}]"
            raise ValueError(f"{where} must be one of {list(allowed)}, got {name!r}")
    return names


@dataclasses.dataclass
class Lineup:
    """The robots of B battles: ``[B, N]`` masks of who is run by which program."""

    team: Tensor  # [B, N] int64 team ids (0 and R: the first member's index)
    is_leader: Tensor  # [B, N] bool
    is_droid: Tensor  # [B, N] bool, MyFirstDroid (robocode.Droid)
    scripted: Tensor  # [B, N] bool, run by the sample team (else by PAL programs)
    believed_mate: Tensor  # [B, N, N] bool, robot i's isTeammate(name of robot j) (see names.py)

    @classmethod
    def build(
        cls, team_kinds: tuple[Sequence[str], Sequence[str]], robots_per_team: int, device, robocode_names: bool = True
    ) -> Lineup:
        """``team_kinds``: per team, one ``PROGRAM_KINDS`` entry per battle. ``robocode_names``: the
        sample team's leaders tell teammates from enemies as Robocode 1.9.3.9 does (by its
        numbered names, ``names.py``), else by the true teams."""
        r = robots_per_team
        n = NUM_TEAMS * r
        robot = torch.arange(n, device=device)
        b = len(team_kinds[0])
        sample = torch.tensor([[k == "sample_team" for k in kinds] for kinds in team_kinds], device=device).T  # [B, 2]
        scripted = sample.repeat_interleave(r, dim=1)  # [B, N]
        is_leader = ((robot % r) == 0).expand(b, n).contiguous()
        team = robot // r * r
        true_mates = (team[:, None] == team[None, :]) & ~torch.eye(n, dtype=torch.bool, device=device)
        views: dict[tuple[str, str], Tensor] = {}  # one per distinct line-up, built once
        rows = []
        for kinds in zip(*team_kinds, strict=True):
            if kinds not in views:
                views[kinds] = (
                    torch.tensor(believed_teammates(team_classes(kinds, r), team.tolist()), device=device)
                    if robocode_names
                    else true_mates
                )
            rows.append(views[kinds])
        return cls(
            team=team.expand(b, n).contiguous(), is_leader=is_leader,
            is_droid=scripted & ~is_leader, scripted=scripted, believed_mate=torch.stack(rows),
        )  # fmt: skip

    def new_state(self, config: ArenaConfig, seed: int, battle_ids: Tensor) -> ArenaState:
        """Round 0 of new battles with this lineup on ``config``'s field."""
        b, dev = self.team.shape[0], self.team.device
        ones = torch.ones(b, device=dev)
        ints = torch.ones(b, dtype=torch.int64, device=dev)
        return new_state(
            width=ones * config.width, height=ones * config.height, team=self.team, is_leader=self.is_leader,
            is_droid=self.is_droid, present=torch.ones_like(self.is_leader),
            gun_cooling_rate=ones * config.gun_cooling_rate, inactivity_time=ints * config.inactivity_time,
            round_tail_turns=ints * config.round_tail_turns, seed=ints * seed, battle_id=battle_ids,
            dtype=config.torch_dtype,
        )  # fmt: skip

    def merge(self, scripted_commands: Commands, pal_commands: Commands) -> Commands:
        """Each robot's commands from its own program."""
        return Commands.where(self.scripted, scripted_commands, pal_commands)

    def pal_view(self, events: TurnEvents) -> TurnEvents:
        """The events as PAL robots read them: a scripted team's message codes mean something else."""
        return dataclasses.replace(events, message=torch.where(self.scripted, NO_MESSAGE, events.message))
