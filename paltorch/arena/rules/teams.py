"""Team rules: the leader-death penalty, messages, and the end of a round (RobotPeer.kill,
TeamRobotProxy, Battle.oneTeamRemaining; spec §10.3, §12, §14)."""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena.commands import NO_MESSAGE
from paltorch.arena.constants import LEADER_DEATH_DAMAGE


def leader_death_damage(team: Tensor, is_leader: Tensor, died: Tensor, alive: Tensor, energy: Tensor) -> Tensor:
    """Energy each robot loses because its team leader died now: 30 for every living teammate.

    Args:
        team: ``[B, N]`` team ids. is_leader, died, alive: ``[B, N]`` bool. energy: ``[B, N]``
            (gives the dtype).

    Returns:
        ``[B, N]`` damage (0 or 30).
    """
    leader_died = is_leader & died  # [B, N]
    same_team = team[..., :, None] == team[..., None, :]  # [B, N, N]
    hit = (same_team & leader_died[..., None, :]).any(-1) & alive & ~died
    return torch.where(hit, LEADER_DEATH_DAMAGE, torch.zeros_like(energy))


def deliver_messages(message: Tensor, alive: Tensor) -> Tensor:
    """Broadcasts dispatched this turn: a living sender's code, else -1 (spec §12.2).

    The recipients are the sender's living teammates (see ``inbox``).
    """
    return torch.where(alive, message, NO_MESSAGE)


def inbox(message: Tensor, team: Tensor, alive: Tensor) -> Tensor:
    """``[B, N, N]`` codes that recipient i got from sender j this turn (-1 none).

    Args:
        message: ``[B, N]`` ``TurnEvents.message``. team: ``[B, N]``. alive: ``[B, N]`` after the turn.
    """
    n = team.shape[-1]
    eye = torch.eye(n, dtype=torch.bool, device=team.device)
    to = (team[..., :, None] == team[..., None, :]) & ~eye & alive[..., :, None]  # [B, N, N]
    return torch.where(to, message[..., None, :], NO_MESSAGE)


def teams_alive(team: Tensor, alive: Tensor) -> Tensor:
    """``[B]`` number of teams with a living robot."""
    counts = torch.zeros(team.shape, dtype=torch.int64, device=team.device)
    counts.scatter_add_(-1, team, alive.to(torch.int64))
    return (counts > 0).sum(-1)


def surviving_team(team: Tensor, alive: Tensor) -> Tensor:
    """``[B]`` the team of the living robots if exactly one team is left, else -1."""
    first = torch.argmax(alive.to(torch.int8), dim=-1, keepdim=True)
    only = teams_alive(team, alive) == 1
    return torch.where(only, torch.gather(team, -1, first).squeeze(-1), -1)
