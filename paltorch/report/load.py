"""Reads a sweep: every ``case.json`` + ``metrics.npz`` folder below SWEEP_DIR.

Layout of ``metrics.npz`` (written by the training run), one row per (replication, round),
replication-major (row = rep * rounds + round); P = replications, Q = rounds:
``replication``, ``round`` [P*Q]; ``team_ed`` [P*Q, 2] (0 = PAL team, 1 = opponent);
``robot_ed`` [P*Q, 10]; ``decided_turn``, ``winner`` [P*Q] (0 draw, 1 team 0, 2 team 1);
``shots``, ``hits``, ``teammate_hits``, ``turns_fought`` [P*Q, 10];
``actions_commander`` [P*Q, 2, 4], ``actions_driver`` [P*Q, 2, 5], ``actions_gunner`` [P*Q, 2, 4].
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from paltorch.report.errors import ReportError, ReportWarning
from paltorch.report.paper import ACTIONS, ROLES, STUDY_OPPONENT, table6_case

# metrics.npz arrays the report reads, with their trailing shape
REQUIRED_ARRAYS = {"replication": (), "round": (), "team_ed": (2,), "decided_turn": (), "winner": ()}
REQUIRED_KEYS = ("name", "opponent", *ROLES, "replications", "rounds", "epoch_rounds")
ACTION_ARRAYS = {role: f"actions_{role}" for role in ROLES}  # optional: [P*Q, 2, A] counts of chosen actions


@dataclass
class Case:
    """One case of the sweep. P = replications, Q = rounds."""

    path: Path  # the case folder
    meta: dict  # case.json, with study, varied_role and table6_case filled in when absent
    team_ed: np.ndarray  # [P, Q, 2] float64
    decided_turn: np.ndarray  # [P, Q] int64
    winner: np.ndarray  # [P, Q] int64
    actions: dict[str, np.ndarray] = field(default_factory=dict)  # role -> [P, Q, 2, A] int64, where present

    @property
    def name(self) -> str:
        return self.meta["name"]

    @property
    def study(self) -> str:
        return self.meta["study"]

    @property
    def varied_role(self) -> str | None:
        return self.meta["varied_role"]

    @property
    def personality(self) -> str | None:
        """The varied role's personality, or None when no single role varies."""
        return self.meta[self.varied_role] if self.varied_role else None

    @property
    def replications(self) -> int:
        return self.team_ed.shape[0]

    @property
    def rounds(self) -> int:
        return self.team_ed.shape[1]

    @property
    def epoch_rounds(self) -> int:
        return int(self.meta["epoch_rounds"])


def load_sweep(sweep_dir: str | Path) -> tuple[list[Case], list[Path]]:
    """Every complete case below ``sweep_dir`` (sorted by path), and the incomplete folders skipped.

    Raises:
        ReportError: ``sweep_dir`` is not a folder, holds no complete case, or a case is malformed.
    """
    root = Path(sweep_dir)
    if not root.is_dir():
        raise ReportError(f"SWEEP_DIR '{sweep_dir}' is not an existing folder")
    cases, skipped = [], []
    for meta_path in sorted(root.rglob("case.json")):
        folder = meta_path.parent
        if not (folder / "metrics.npz").is_file():
            warnings.warn(
                f"skipping incomplete case folder '{folder}' (case.json without metrics.npz)",
                ReportWarning,
                stacklevel=2,
            )
            skipped.append(folder)
            continue
        cases.append(load_case(folder))
    if not cases:
        raise ReportError(f"SWEEP_DIR '{sweep_dir}' holds no case outputs (no */case.json with metrics.npz)")
    return cases, skipped


def load_case(folder: Path) -> Case:
    """Reads and checks one case folder (``case.json`` + ``metrics.npz``)."""
    meta = _read_meta(folder / "case.json")
    p, q = meta["replications"], meta["rounds"]
    try:
        with np.load(folder / "metrics.npz") as npz:
            arrays = {key: npz[key] for key in (*REQUIRED_ARRAYS, *ACTION_ARRAYS.values()) if key in npz}
    except Exception as exc:  # a truncated or foreign file: np.load raises several types
        raise ReportError(f"cannot read '{folder / 'metrics.npz'}': {exc}") from None
    for key, tail in REQUIRED_ARRAYS.items():
        if key not in arrays:
            raise ReportError(f"'{folder / 'metrics.npz'}' has no array '{key}'")
        if arrays[key].shape != (p * q, *tail):
            raise ReportError(
                f"'{folder / 'metrics.npz'}': {key} has shape {arrays[key].shape}, expected {(p * q, *tail)} "
                f"for {p} replications x {q} rounds"
            )
    if not np.isfinite(arrays["team_ed"]).all():
        raise ReportError(f"'{folder / 'metrics.npz'}': team_ed holds NaN or inf")
    rep, rnd = np.divmod(np.arange(p * q), q)
    if not (np.array_equal(arrays["replication"], rep) and np.array_equal(arrays["round"], rnd)):
        raise ReportError(f"'{folder / 'metrics.npz'}': rows are not replication-major (row = rep * rounds + round)")
    actions = {}
    for role, key in ACTION_ARRAYS.items():
        if key not in arrays:
            continue
        shape = (p * q, 2, len(ACTIONS[role]))
        if arrays[key].shape != shape:
            raise ReportError(f"'{folder / 'metrics.npz'}': {key} has shape {arrays[key].shape}, expected {shape}")
        actions[role] = arrays[key].astype(np.int64).reshape(p, q, *shape[1:])
    return Case(
        path=folder,
        meta=meta,
        team_ed=arrays["team_ed"].astype(np.float64).reshape(p, q, 2),
        decided_turn=arrays["decided_turn"].astype(np.int64).reshape(p, q),
        winner=arrays["winner"].astype(np.int64).reshape(p, q),
        actions=actions,
    )


def _read_meta(path: Path) -> dict:
    try:
        meta = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ReportError(f"cannot read '{path}': {exc}") from None
    if not isinstance(meta, dict):
        raise ReportError(f"'{path}' is not a JSON object")
    missing = [key for key in REQUIRED_KEYS if key not in meta]
    if missing:
        raise ReportError(f"'{path}' lacks {', '.join(missing)}")
    for key in ("replications", "rounds", "epoch_rounds"):
        value = meta[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ReportError(f"'{path}': {key} must be an integer >= 1, got {value!r}")
    # fill in what older case.json files may lack, by the same rules the training run uses
    if meta.get("study") is None:
        meta["study"] = {v: k for k, v in STUDY_OPPONENT.items()}.get(meta["opponent"])
    if "varied_role" not in meta:
        varied = [role for role in ROLES if meta[role] != "none"]
        meta["varied_role"] = varied[0] if len(varied) == 1 else None
    if meta["varied_role"] not in (None, *ROLES):
        raise ReportError(f"'{path}': varied_role must be one of {list(ROLES)} or null, got {meta['varied_role']!r}")
    if meta.get("table6_case") is None and meta["varied_role"]:
        meta["table6_case"] = table6_case(meta["opponent"], meta["varied_role"], meta[meta["varied_role"]])
    meta.setdefault("table6_case", None)
    return meta
