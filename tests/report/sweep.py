"""Writes synthetic sweeps in the training run's exact output format: ``case.json`` + ``metrics.npz``.

Each case's team-0 ED is designed per (replication, epoch): a level moving linearly from ``first``
to ``last`` over the epochs, plus a fixed per-replication offset, plus round noise that averages to
exactly 0 within every epoch. Per-replication epoch means are therefore known exactly. Rounds after
the last whole epoch hold +5.0, so any report that fails to drop them shows it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from paltorch.report.paper import TABLE6

SPREAD = 0.01  # replication offsets are SPREAD * (-1.5, -0.5, 0.5, 1.5) for 4 replications
LEFTOVER = 5.0  # team-0 ED of rounds outside whole epochs

# The truth of the synthetic paper sweep: (study, role) -> personality -> (first-, last-epoch level).
# Built in: Study I commander FN best and TS much worse, FS and TN close to FN; driver and gunner
# identical; Study I rises, Study II falls. Broken on purpose: Study II commander has TS best, FN worst.
DESIGN = {
    ("I", "commander"): {"FN": (-0.24, -0.20), "FS": (-0.245, -0.205), "TN": (-0.25, -0.21), "TS": (-0.32, -0.28)},
    ("I", "driver"): dict.fromkeys(("TS", "TN", "FS", "FN"), (-0.29, -0.25)),
    ("I", "gunner"): dict.fromkeys(("TS", "TN", "FS", "FN"), (-0.29, -0.25)),
    ("II", "commander"): {"TS": (-0.08, -0.10), "TN": (-0.10, -0.12), "FS": (-0.10, -0.12), "FN": (-0.13, -0.15)},
    ("II", "driver"): dict.fromkeys(("TS", "TN", "FS", "FN"), (-0.09, -0.11)),
    ("II", "gunner"): dict.fromkeys(("TS", "TN", "FS", "FN"), (-0.09, -0.11)),
}


def offsets(replications: int, epochs: int, shift: int = 0) -> np.ndarray:
    """``[P, E]`` per-replication offsets: a fixed centred pattern, rotated by epoch (so pairs vary)."""
    base = SPREAD * (np.arange(replications) - (replications - 1) / 2)
    idx = (np.arange(replications)[:, None] + np.arange(epochs)[None, :] + shift) % replications
    return base[idx]


def epoch_truth(first: float, last: float, replications: int, epochs: int, shift: int = 0) -> np.ndarray:
    """``[P, E]`` the exact per-replication epoch means of team-0 ED that write_case produces."""
    levels = np.full(epochs, last) if epochs == 1 else np.linspace(first, last, epochs)
    return levels[None, :] + offsets(replications, epochs, shift)


def write_case(
    root: Path,
    opponent: str,
    role: str,
    personality: str,
    first: float,
    last: float,
    replications: int = 4,
    rounds: int = 110,
    epoch_rounds: int = 55,
    seed: int = 0,
    folder: str | None = None,
) -> Path:
    """One case folder under ``root`` (named after the case unless ``folder``); returns it."""
    roles = {r: "none" for r in ("commander", "driver", "gunner")} | {role: personality}
    name = f"{opponent}-C_{roles['commander']}-D_{roles['driver']}-G_{roles['gunner']}"
    case_no = next(k for k, v in TABLE6.items() if v == (opponent, role, personality))
    meta = {"name": name, "opponent": opponent, **roles, "study": "I" if opponent == "static" else "II",
            "varied_role": role, "table6_case": case_no, "replications": replications, "rounds": rounds,
            "epoch_rounds": epoch_rounds, "seed": seed, "learner": {"alpha": 0.1, "gamma": 0.9, "epsilon": 0.1}}  # fmt: skip
    p, q, k = replications, rounds, epoch_rounds
    e = q // k
    rng = np.random.default_rng(1000 * case_no + seed)
    truth = epoch_truth(first, last, p, e, shift=case_no)  # [P, E]
    noise = rng.normal(0.0, 0.02, size=(p, e, k))
    ed0 = np.full((p, q), LEFTOVER)
    ed0[:, : e * k] = (truth[..., None] + noise - noise.mean(-1, keepdims=True)).reshape(p, e * k)
    ed1 = -0.5 * ed0 - 0.2 + rng.normal(0.0, 0.01, size=(p, q))
    rows = p * q
    spread = np.array([-0.02, -0.01, 0.0, 0.01, 0.02])
    team_ed = np.stack([ed0.reshape(rows), ed1.reshape(rows)], axis=1)
    robot_ed = np.concatenate([team_ed[:, :1] + spread, team_ed[:, 1:] + spread], axis=1)
    ints = lambda *shape, hi=30: rng.integers(0, hi, size=(rows, *shape), dtype=np.int64)  # noqa: E731
    arrays = {
        "replication": np.repeat(np.arange(p, dtype=np.int64), q),
        "round": np.tile(np.arange(q, dtype=np.int64), p),
        "team_ed": team_ed,
        "robot_ed": robot_ed,
        "decided_turn": rng.integers(200, 2000, size=rows, dtype=np.int64),
        "winner": rng.integers(0, 3, size=rows, dtype=np.int64),
        "shots": ints(10),
        "hits": ints(10, hi=10),
        "teammate_hits": ints(10, hi=3),
        "turns_fought": ints(10, hi=2000),
        "actions_commander": ints(2, 4),
        "actions_driver": ints(2, 5),
        "actions_gunner": ints(2, 4),
    }
    out = root / (folder or name)
    out.mkdir(parents=True, exist_ok=True)
    (out / "case.json").write_text(json.dumps(meta))
    np.savez_compressed(out / "metrics.npz", **arrays)
    return out


def write_paper_sweep(root: Path, cases: list[int] | None = None, design: dict = DESIGN, **kwargs) -> Path:
    """The Table 6 cases (all 24 unless ``cases``) under ``root/multirun/<i>``, levels from ``design``."""
    for i, (case_no, (opponent, role, personality)) in enumerate(sorted(TABLE6.items())):
        if cases is not None and case_no not in cases:
            continue
        first, last = design[("I" if opponent == "static" else "II", role)][personality]
        write_case(root / "multirun", opponent, role, personality, first, last, folder=str(i), **kwargs)
    return root
