"""The winner's curse: the best trials played again on a seed the search never used.

The best of many noisy trials is, on average, luckier than it is good: its search numbers are biased
upwards. ``rerun_best`` plays the best ``tune.rerun.top`` trials (the Pareto front first, for several
objectives) and the baselines (``tune.rerun.baselines``; default: the base case with no personality
in the PAL team) on ``tune.rerun.seed`` (default ``seed + 1``) with ``tune.rerun.replications``
battles per case, as one batch per tactics / learner setting, in ``rerun/``. It reports every
objective with its standard error and a Welch test (unequal variances) of the per-battle team ED
and win rate of each entry against the first baseline. Those numbers, not the search's, are the
result: ``rerun.csv`` and ``rerun.json``.

Only one process of a shared study plays the re-run: it claims ``rerun/claim`` first (a process of
this machine that died leaves a claim the next ``resume=true`` takes over).
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from paltorch.config import ConfigError
from paltorch.outputs import atomic_write, write_json
from paltorch.pal.models import ModelError, resolve_spec
from paltorch.pal.personality import ROLES
from paltorch.report.stats import welch
from paltorch.tune.objectives import OBJECTIVES, score
from paltorch.tune.space import check_global, flatten

RERUN_DIR = "rerun"
RERUN_CSV = "rerun.csv"
RERUN_JSON = "rerun.json"
CLAIM_FILE = "claim"


def baseline_values(cfg, mapping: dict, key: str) -> tuple[dict[tuple[int, str], Any], dict[str, Any]]:
    """A baseline's team specs and globals: the base case with no personality in the PAL team (a
    single-case base; an experiment's cases stay as they are), then ``mapping``'s keys (as the
    space's: ``commander``, ``commander.robots``, ``commander.A``, ``opponent.<role>``,
    ``tactics.*``, ``learner.*``), each set to one value."""
    specs: dict[tuple[int, str], Any] = {}
    if not (cfg.experiment.cases or cfg.experiment.teams):
        specs = {(0, role): "none" for role in ROLES}
    globals_: dict[str, Any] = {}
    r, catalog = cfg.arena.robots_per_team, cfg.catalog()
    for name, value in flatten(mapping).items():
        rest = name.removeprefix("opponent.")
        role, _, suffix = rest.partition(".")
        team = 1 if name.startswith("opponent.") else 0
        if role in ROLES and suffix in ("", "robots", "A"):
            if cfg.experiment.cases or cfg.experiment.teams:
                raise ConfigError(f"{key}.{name}: experiment={cfg.experiment.name} sets its cases' personalities")
            try:
                resolve_spec(f"{key}.{name}", value, r, catalog)
            except ModelError as exc:
                raise ConfigError(str(exc)) from None
            specs[team, role] = value
        elif name.partition(".")[0] in ("tactics", "learner"):
            try:
                check_global(name, value)
            except ConfigError as exc:
                raise ConfigError(f"{key}: {exc}") from None
            globals_[name] = value
        else:
            raise ConfigError(
                f"{key}: unknown key {name!r}; allowed: the keys of tune.space (commander, tactics.*, ...)"
            )
    return specs, globals_


def _claim(folder: Path) -> bool:
    """Whether this process may play the re-run (no other live process of this machine has claimed it)."""
    from paltorch.tune.study import WORKER, _alive

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / CLAIM_FILE
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        owner = path.read_text().strip()
        if owner != WORKER and _alive(owner):
            return False
        path.write_text(WORKER)
        return True
    with os.fdopen(fd, "w") as f:
        f.write(WORKER)
    return True


def _welch(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Welch's t and two-sided p (``paltorch.report.stats.welch``); NaN where it is not computable."""
    w = welch(a, b)
    return (float("nan"), float("nan")) if w is None else (w.t, w.p_two_sided)


def rerun_best(s, best: list[dict], rows: list[dict]) -> list[dict] | None:
    """Plays the re-run (or reads a finished one) and writes ``rerun.csv`` / ``rerun.json``."""
    from paltorch.tune.results import _base_line, ranked
    from paltorch.tune.space import assemble, overrides_of
    from paltorch.tune.study import _base_config, play, trial_cases

    cfg = s.cfg
    r = cfg.tune.rerun
    run_dir = Path(s.run_dir)
    if r.top == 0 or not rows:
        return None
    if (run_dir / RERUN_JSON).is_file():
        return json.loads((run_dir / RERUN_JSON).read_text())["rows"]
    if not _claim(run_dir / RERUN_DIR):
        print("the re-run is being played by another process of this study", file=sys.stderr)
        return None
    seed = cfg.seed + 1 if r.seed is None else r.seed
    reps = r.replications or cfg.experiment.replications
    base = _base_config(cfg)
    entries = []  # (label, trial number or None, specs, globals, overrides)
    seen = set()
    for t in ranked(s):
        if len([e for e in entries if e[1] is not None]) >= r.top:
            break
        if t.user_attrs.get("key") in seen:
            continue
        seen.add(t.user_attrs.get("key"))
        specs, globals_ = assemble(s.params, dict(t.params))
        entries.append(
            (f"trial {t.number}", t.number, specs, globals_, " ".join(overrides_of(s.params, dict(t.params))))
        )
    for i, mapping in enumerate(r.baselines):
        specs, globals_ = baseline_values(cfg, mapping, f"tune.rerun.baselines[{i}]")
        default = "the base" if cfg.experiment.cases or cfg.experiment.teams else "no personality"
        text = " ".join(f"{k}={v}" for k, v in flatten(mapping).items()) or default
        entries.append((f"baseline {i}", None, specs, globals_, text))
    groups: dict[str, tuple] = {}
    for _, _, specs, globals_, _ in entries:
        g = json.dumps(sorted(globals_.items()))
        folder = groups.setdefault(g, (run_dir / RERUN_DIR / f"{len(groups):02d}", globals_, []))
        folder[2].extend(trial_cases(base, specs))
    rounds = r.rounds or cfg.experiment.rounds
    summaries = play(base, list(groups.values()), seed, reps, rounds)
    search = {row["number"]: row for row in rows}
    out = []
    per_battle = {}
    for label, number, specs, globals_, text in entries:
        cases = [summaries[json.dumps([sorted(globals_.items()), c.name])] for c in trial_cases(base, specs)]
        row: dict[str, Any] = {"entry": label, "trial": number, "overrides": text, "seed": seed, "replications": reps,
                               "rounds": rounds}  # fmt: skip
        for o in OBJECTIVES.values():
            m, se = score(o, cases, cfg.tune.target)
            row[o.name], row[f"{o.name}_se"] = m, se
        if number is not None:
            row.update({f"search_{n}": search[number][n] for n in s.names})
        per_battle[label] = (
            np.concatenate([c.battle_ed for c in cases]),
            np.concatenate([c.battle_win_rate for c in cases]),
        )
        out.append(row)
    reference = "baseline 0"
    for row in out:
        ed, win = per_battle[row["entry"]]
        ref_ed, ref_win = per_battle[reference]
        row["baseline"] = reference
        same = row["entry"] == reference
        row["welch_t"], row["welch_p"] = (float("nan"),) * 2 if same else _welch(ed, ref_ed)
        row["welch_win_t"], row["welch_win_p"] = (float("nan"),) * 2 if same else _welch(win, ref_win)
    columns = ["entry", "trial", "overrides", "seed", "replications", "rounds"]
    columns += [c for n in OBJECTIVES for c in (n, f"{n}_se")] + [f"search_{n}" for n in s.names]
    columns += ["baseline", "welch_t", "welch_p", "welch_win_t", "welch_win_p"]

    def write(f) -> None:
        text = io.StringIO()
        w = csv.DictWriter(text, columns, lineterminator="\n")
        w.writeheader()
        for row in out:
            w.writerow({k: repr(v) if isinstance(v, float) else ("" if v is None else v) for k, v in row.items()})
        f.write(text.getvalue().encode())

    atomic_write(run_dir / RERUN_CSV, write)
    write_json(
        run_dir / RERUN_JSON,
        {"seed": seed, "replications": reps, "rounds": rounds, "base_overrides": _base_line(s), "rows": out},
    )
    return out
