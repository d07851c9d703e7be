"""MBTI personalities and the activation tallies of Tables 3-5 (paper/pal2014.yaml), as tensors.

A personality is the preference vector ``A = (A_S, A_N, A_T, A_F)`` (the paper's have entries in
{0, 1}; any numbers >= 0 are allowed); an action's tally counts its S, N, T, F activations. Eq. 3
scales a base reward by ``1 + A . tally[action]``. Personalities are held per battle, team, robot
and role (``[B, T, R]`` per role), so that one batch can hold different cases and mixed teams;
``paltorch.pal.models`` turns specs (names, vectors, per-robot lists) into these vectors.

``ADJUSTMENTS`` are the ways Eq. 3 may treat a negative base reward (``learner.reward_adjustment``):
``scale``, the paper's equation as printed (every reward is multiplied, so a preferred action's
losses grow too); ``gains`` (only positive rewards are scaled); ``bonus`` (a preference makes a loss
smaller: ``r * (2 - factor)``, i.e. ``r + |r| A . tally`` for ``r < 0``). Each is a pair of factors,
one for ``r >= 0`` and one for ``r < 0``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import torch
from torch import Tensor

ROLES = ("commander", "driver", "gunner")
FUNCTIONS = ("S", "N", "T", "F")  # order of the tally columns (paper Tables 3-5)

# Tables 3-5: per role, the tally [S, N, T, F] of each action, in action order.
TALLIES: dict[str, tuple[tuple[int, int, int, int], ...]] = {
    "commander": (  # Table 3
        (0, 1, 0, 1),  # target enemy attacking teammate (People)
        (1, 0, 1, 0),  # target closest enemy (Things)
        (1, 0, 1, 0),  # target last enemy to shoot me (Things)
        (0, 1, 0, 1),  # target teammate's target (People)
    ),
    "driver": (  # Table 5
        (1, 0, 0, 1),  # do not move (Concrete)
        (1, 1, 2, 0),  # advance (Things, Abstract)
        (1, 1, 2, 0),  # retreat (Things, Abstract)
        (0, 2, 1, 1),  # spread out (People, Abstract)
        (1, 0, 0, 1),  # random (Concrete)
    ),
    "gunner": (  # Table 4
        (1, 0, 0, 1),  # do not fire (Concrete)
        (1, 0, 0, 1),  # fire at target (Concrete)
        (0, 1, 1, 0),  # fire at enemy group (Abstract)
        (0, 1, 1, 0),  # lead target (Abstract)
    ),
}

# Short names of the actions, in action order (for logs and figures).
ACTION_NAMES: dict[str, tuple[str, ...]] = {
    "commander": ("attacker_of_teammate", "closest_enemy", "last_shooter", "teammates_target"),
    "driver": ("do_not_move", "advance", "retreat", "spread_out", "random"),
    "gunner": ("do_not_fire", "fire_at_target", "fire_at_group", "lead_target"),
}

# paper/pal2014.yaml `personalities`: A as (A_S, A_N, A_T, A_F)
PERSONALITIES: dict[str, tuple[int, int, int, int]] = {
    "none": (0, 0, 0, 0),
    "TS": (1, 0, 1, 0),
    "TN": (0, 1, 1, 0),
    "FS": (1, 0, 0, 1),
    "FN": (0, 1, 0, 1),
}


ADJUSTMENTS = ("scale", "gains", "bonus")  # learner.reward_adjustment; "scale" is the paper's Eq. 3


def check_adjustment(key: str, name: str) -> None:
    """``ValueError`` naming ``key`` unless ``name`` is one of ``ADJUSTMENTS``."""
    if name not in ADJUSTMENTS:
        raise ValueError(f"{key} must be one of {list(ADJUSTMENTS)}, got {name!r}")


def check_personality(key: str, name: str) -> None:
    """``ValueError`` naming ``key`` unless ``name`` is a known personality."""
    if name not in PERSONALITIES:
        raise ValueError(f"{key} must be one of {list(PERSONALITIES)}, got {name!r}")


def tally(role: str, dtype: torch.dtype = torch.float64, device=None, tallies: Mapping | None = None) -> Tensor:
    """``[A, 4]`` tally of each action of ``role`` (``tallies``: an information model; default Tables 3-5)."""
    return torch.tensor((tallies or TALLIES)[role], dtype=dtype, device=device)


def preference(name: str, dtype: torch.dtype = torch.float64, device=None) -> Tensor:
    """``[4]`` preference vector A of a personality."""
    return torch.tensor(PERSONALITIES[name], dtype=dtype, device=device)


def preferences(
    rows: Sequence[Sequence], robots_per_team: int, catalog: Mapping | None = None, key: str = "personality",
    dtype: torch.dtype = torch.float64, device=None,
) -> Tensor:  # fmt: skip
    """``[B, T, R, 4]`` preference vectors from ``B`` rows of ``T`` personality specs (a name, a vector
    or a per-robot list: ``paltorch.pal.models``); raises ``ModelError`` naming ``key[b][t]``."""
    from paltorch.pal.models import resolve_spec

    vectors = [
        [resolve_spec(f"{key}[{b}][{t}]", spec, robots_per_team, catalog) for t, spec in enumerate(row)]
        for b, row in enumerate(rows)
    ]
    return torch.tensor(vectors, dtype=dtype, device=device).reshape(len(rows), -1, robots_per_team, len(FUNCTIONS))


def reward_factors(
    personalities: Mapping[str, Sequence[Sequence]],
    dtype: torch.dtype = torch.float64,
    device=None,
    robots_per_team: int = 5,
    tallies: Mapping | None = None,
    catalog: Mapping | None = None,
) -> dict[str, Tensor]:
    """Eq. 3 factors ``1 + A . tally[a]`` per role and robot: ``[B, T, R, A]``.

    Args:
        personalities: role -> ``B`` rows of ``T`` personality specs (battle, team), e.g.
            ``[["FN", "none"], ...]``; a spec is a name, a vector or a list of ``R`` of these.
        robots_per_team: ``R``. tallies: role -> ``[A, 4]`` rows (default: Tables 3-5).
        catalog: name -> vector (default: the paper's five).
    """
    out = {}
    for role in ROLES:
        a = preferences(personalities[role], robots_per_team, catalog, role, dtype, device)  # [B, T, R, 4]
        out[role] = 1.0 + a @ tally(role, dtype, device, tallies).T  # [B, T, R, A]
    return out


def loss_factors(factors: Mapping[str, Tensor], adjustment: str = "scale") -> dict[str, Tensor]:
    """The factors that multiply a negative base reward, ``[B, T, R, A]`` per role, for ``adjustment``
    (``factors``: ``reward_factors``' factors, which multiply the others)."""
    check_adjustment("adjustment", adjustment)
    if adjustment == "scale":
        return {role: f.clone() for role, f in factors.items()}
    if adjustment == "gains":
        return {role: torch.ones_like(f) for role, f in factors.items()}
    return {role: 2.0 - f for role, f in factors.items()}
