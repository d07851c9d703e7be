"""Replays rounds with trained Q-tables or networks and draws them: what ``scripts/replay.py`` and the
TensorBoard clip at the end of training (``logger.battle_clip``) show.

``replay_env`` builds a small env of the cases to show (one battle each) with the tables loaded
(or a neural learner's networks) into its policy; ``play_round`` plays one round in every battle without learning and returns each
battle's frames (``paltorch.render.draw_frame``). The replay runs on the CPU and never touches the
training run's env, policy or learner, so it cannot change any result.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch
from torch import Tensor
from torchrl.envs import TransformedEnv

from paltorch.config import CaseSettings
from paltorch.learning import build
from paltorch.outputs import CASE_FILE, NETWORKS_FILE, QTABLES_FILE
from paltorch.pal.dqn import NeuralEpsilonGreedyPolicy
from paltorch.pal.personality import ROLES
from paltorch.pal.ppo import NeuralSamplingPolicy
from paltorch.pal.qtable import EpsilonGreedyPolicy
from paltorch.render import draw_frame
from paltorch.robots.tactics import Tactics


def replay_env(
    opponents: Sequence[str],
    personalities: dict[str, Sequence[str]],
    tables: dict[str, Tensor],
    battle_ids: Tensor,
    arena: dict,
    tactics: dict,
    seed: int = 0,
    epsilon: float = 0.0,
    learner: dict | None = None,
    observation: str = "table2",
) -> tuple[TransformedEnv, EpsilonGreedyPolicy | NeuralEpsilonGreedyPolicy | NeuralSamplingPolicy]:
    """A CPU env of ``len(opponents)`` battles whose policy acts with trained ``tables``.

    Args:
        opponents: the opponent kind of each battle. personalities: role -> team 0's personality
            per battle. tables: the tabular learner's role -> ``[B, T, R, S, A]`` Q-tables, or a
            neural learner's parameters in ``networks.pt``'s form for these ``B`` battles
            (``replication_networks``); copied, any device.
        battle_ids: ``[B]`` battle ids (the random streams of the spawn and of the policy).
        arena: the ``ArenaSettings`` fields as a mapping (``case.json``'s ``arena``); its
            ``device`` is ignored. tactics: the ``Tactics`` fields as a mapping.
        seed: stream seed. epsilon: exploration rate (0 = greedy; ``ppo`` samples its policy).
        learner: ``case.json``'s ``learner`` entry (None: the tabular learner).
        observation: ``case.json``'s ``env.observation`` (what a neural learner's networks read).
    """
    kwargs = {k: v for k, v in arena.items() if k != "device"}
    name = "tabular" if learner is None else learner.get("name", "tabular")
    # a neural replay runs on the CPU and never learns: one-transition rings, not the run's (~26 MB a battle at 4,000)
    neural = None if name == "tabular" else {**learner, "epsilon_start": epsilon, "device": "cpu", "buffer_size": 1}
    env, policy, trained = build(
        len(opponents), list(opponents), {r: list(v) for r, v in personalities.items()}, epsilon=epsilon, seed=seed,
        tactics=Tactics(**tactics), battle_ids=torch.as_tensor(battle_ids, dtype=torch.int64), device="cpu",
        learner=name, neural=neural, observation=observation, **kwargs,
    )  # fmt: skip
    if neural is not None:
        trained.load_networks(tables)
        return env, policy
    for role in ROLES:
        target = policy.tables.tables[role]
        source = tables[role].detach().to(device=target.device, dtype=target.dtype)
        if source.shape != target.shape:
            raise ValueError(f"tables[{role!r}] must have shape {tuple(target.shape)}, got {tuple(source.shape)}")
        target.data.copy_(source)
    return env, policy


def replication_networks(networks: dict[str, Tensor], replications: int, i: int) -> dict[str, Tensor]:
    """The networks of replication ``i`` of a case's ``networks.pt`` (every parameter holds the same
    number of networks per replication, replication-major)."""
    out = {}
    for key, value in networks.items():
        per, left = divmod(value.shape[0], replications)
        if left or not 0 <= i < replications:
            raise ValueError(f"networks[{key!r}]: {value.shape[0]} networks do not split into {replications} "
                             f"replications, or replication {i} is not one of them")  # fmt: skip
        out[key] = value[i * per : (i + 1) * per]
    return out


@torch.no_grad()
def play_round(
    env: TransformedEnv,
    policy: EpsilonGreedyPolicy,
    max_turns: int | None = None,
    every: int = 1,
    size: int | None = None,
    titles: Sequence[str] | None = None,
) -> list[list[np.ndarray]]:
    """Plays one round in every battle of ``env`` (no learning) and draws it.

    Args:
        env, policy: from ``replay_env`` (or ``paltorch.learning.build``).
        max_turns: stop after this many turns even if a round goes on (None: until every round ends).
        every: draw every ``every``-th turn (the start and each round's last turn are always drawn).
        size: frame width in px (None: one pixel per battlefield px).
        titles: text for each battle's corner.

    Returns:
        Per battle, its frames (``uint8 [H, W, 3]``), from the start state to the round's last turn.
    """
    if int(every) < 1:
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    base = env.base_env
    b = base.num_battles
    td = env.reset()

    def title(i: int) -> str | None:
        return None if titles is None else titles[i]

    frames = [[draw_frame(base.state, i, size=size, title=title(i))] for i in range(b)]
    playing = np.ones(b, dtype=bool)
    turn = 0
    while playing.any() and (max_turns is None or turn < max_turns):
        last_radar = base.state.radar_heading.clone()
        policy(td)
        out = env.step(td)
        td = env.step_mdp(out)
        turn += 1
        done = out.get(("next", "done")).reshape(b).cpu().numpy()
        last = turn == max_turns
        for i in np.nonzero(playing)[0]:
            if turn % every == 0 or done[i] or last:
                frames[i].append(
                    draw_frame(
                        base.state, int(i), base.last_events, size, last_radar_heading=last_radar, title=title(i)
                    )
                )
        playing &= ~done
    return frames


def case_folders(run_dir: Path) -> dict[str, Path]:
    """The finished cases of a run folder: ``{case name: folder}`` (the folder itself for one case)."""
    run_dir = Path(run_dir)
    if _is_case(run_dir):
        return {_case_name(run_dir): run_dir}
    found = {}
    if run_dir.is_dir():
        for sub in sorted(p for p in run_dir.iterdir() if p.is_dir()):
            if _is_case(sub):
                found[_case_name(sub)] = sub
    return found


def _is_case(folder: Path) -> bool:
    """A finished case: ``case.json`` with the tabular learner's tables or a neural learner's networks."""
    return (folder / CASE_FILE).is_file() and ((folder / QTABLES_FILE).is_file() or (folder / NETWORKS_FILE).is_file())


def _case_name(folder: Path) -> str:
    return json.loads((folder / CASE_FILE).read_text()).get("name", folder.name)


# The TensorBoard clip at the end of a case (``logger.battle_clip``): short and small, so that it
# costs about a second per case batch; 2 turns per frame at 12.5 frames/s is Robocode's 25 turns/s.
CLIP_TURNS = 200
CLIP_EVERY = 2
CLIP_WIDTH = 320
CLIP_FPS = 12.5


def battle_clips(
    cases: Sequence[CaseSettings],
    tables: dict[str, Tensor],
    battle_ids: Tensor,
    arena: dict,
    tactics: dict,
    seed: int = 0,
    max_turns: int = CLIP_TURNS,
    every: int = CLIP_EVERY,
    size: int = CLIP_WIDTH,
    learner: dict | None = None,
    observation: str = "table2",
) -> list[list[np.ndarray]]:
    """One greedy round per case with its final tables or networks, drawn small: the frames of each case.

    Args:
        cases: the cases, one battle each. tables: role -> ``[len(cases), T, R, S, A]`` (each
            case's tables of the replication shown), or a neural learner's networks of those
            battles (``replay_env``). battle_ids: ``[len(cases)]`` their battle ids.
        arena, tactics: the ``ArenaSettings`` and ``Tactics`` fields. seed: stream seed.
        max_turns, every, size: as in ``play_round``. learner, observation: as in ``replay_env``.
    """
    env, policy = replay_env(
        [c.opponent for c in cases], {r: [getattr(c, r) for c in cases] for r in ROLES}, tables, battle_ids,
        arena, tactics, seed=seed, epsilon=0.0, learner=learner, observation=observation,
    )  # fmt: skip
    return play_round(env, policy, max_turns=max_turns, every=every, size=size, titles=[c.name for c in cases])
