"""The result files of a study, in its run folder.

- ``trials.csv``: one row per finished trial (by number): its parameters, each objective with its
  standard error, its battles and where they were played (no times: the same seed gives the same file);
- ``best_overrides.txt``: the best trial (several objectives: every trial of the Pareto front) as a
  ready line of ``scripts/train.py`` overrides, with its numbers (and its re-run's, once done);
- ``history.png``, ``importances.png`` and, for several objectives, ``pareto.png``: Optuna's plots;
- ``tensorboard/trial_NNNNN``: a TensorBoard hparams row per trial (written when it finishes).
"""

from __future__ import annotations

import csv
import io
import json
import warnings
from pathlib import Path

from paltorch.outputs import atomic_write
from paltorch.tune.space import overrides_of

TRIALS_FILE = "trials.csv"
BEST_FILE = "best_overrides.txt"
HISTORY_PLOT = "history.png"
IMPORTANCE_PLOT = "importances.png"
PARETO_PLOT = "pareto.png"
TENSORBOARD_DIR = "tensorboard"
RERUN_FILE = "rerun.json"


def _complete(study) -> list:
    from optuna.trial import TrialState

    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), key=lambda t: t.number)


def _row(s, t) -> dict:
    row = {"number": t.number}
    row.update({p.name: t.params.get(p.name) for p in s.params})
    ses = t.user_attrs.get("se") or [float("nan")] * len(s.names)
    for name, value, se in zip(s.names, t.values, ses, strict=True):
        row[name], row[f"{name}_se"] = value, se
    row["battles"] = t.user_attrs.get("battles")
    row["same_as"] = t.user_attrs.get("same_as", "")
    row["folder"] = t.user_attrs.get("folder", "")
    return row


def best_trials(s) -> list:
    """The best trial, or for several objectives the Pareto front, best first by the first objective."""
    if not _complete(s.study):
        return []
    if len(s.objectives) == 1:
        return [s.study.best_trial]
    sign = 1.0 if s.objectives[0].direction == "minimize" else -1.0
    return sorted(s.study.best_trials, key=lambda t: (sign * t.values[0], t.number))


def ranked(s) -> list:
    """Finished trials, best first: the Pareto front first for several objectives, then by the first objective."""
    sign = 1.0 if s.objectives[0].direction == "minimize" else -1.0
    front = {t.number for t in best_trials(s)}
    return sorted(_complete(s.study), key=lambda t: (t.number not in front, sign * t.values[0], t.number))


def _base_line(s) -> list[str]:
    """The base overrides without those a trial sets or that only the search reads: ``tune.*``,
    ``resume``, ``hydra*``; for a searched role (``commander``, ``opponent.driver``) every override of
    it (``commander=``, ``commander.A=``, ``commander.robots=``); for a searched tactics or learner
    key that key only."""
    roles = {p.key.removesuffix(".robots").removesuffix(".A") for p in s.params if p.team is not None}
    keys = {p.key for p in s.params if p.team is None}
    out = []
    for arg in s.base_overrides:
        key = arg.split("=", 1)[0].lstrip("+~")
        if key.split(".")[0] in ("tune", "resume") or key.startswith("hydra") or key in keys:
            continue
        if key in roles or key.rsplit(".", 1)[0] in roles:
            continue
        out.append(arg)
    return out


def write_results(s) -> tuple[list[dict], list[dict]]:
    """Writes ``trials.csv``, ``best_overrides.txt`` and the plots; returns the rows and the best."""
    run_dir = Path(s.run_dir)
    rows = [_row(s, t) for t in _complete(s.study)]
    columns = ["number", *[p.name for p in s.params]]
    columns += [c for n in s.names for c in (n, f"{n}_se")] + ["battles", "same_as", "folder"]

    def write(f) -> None:
        text = io.StringIO()
        w = csv.DictWriter(text, columns, lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
        f.write(text.getvalue().encode())

    atomic_write(run_dir / TRIALS_FILE, write)
    best = [_row(s, t) for t in best_trials(s)]
    rerun = _read_rerun(run_dir)
    lines = [f"# the best trial{'s (Pareto front)' if len(best) > 1 else ''} of {shown(run_dir)}: "
             "python scripts/train.py <line> plays it again"]  # fmt: skip
    for t in best_trials(s):
        numbers = ", ".join(
            f"{n} {v:+.4f} ± {se:.4f}" for n, v, se in zip(s.names, t.values, t.user_attrs["se"], strict=True)
        )
        lines.append(f"# trial {t.number}: {numbers} (search, seed {s.cfg.seed})")
        again = (rerun or {}).get(str(t.number))
        if again:
            lines.append(f"# re-run on seed {again['seed']}: team_ed {again['team_ed']:+.4f} ± {again['team_ed_se']:.4f}, "
                         f"Welch vs {again['baseline']}: t = {again['welch_t']:+.2f}, p = {again['welch_p']:.3g}")  # fmt: skip
        lines.append(" ".join(_base_line(s) + overrides_of(s.params, dict(t.params))))
    atomic_write(run_dir / BEST_FILE, lambda f: f.write(("\n".join(lines) + "\n").encode()))
    _plots(s, run_dir)
    return rows, best


def shown(path: Path) -> str:
    """``path`` relative to the working directory where it lies below it (result files name no machine's folders)."""
    path = Path(path).absolute()
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def _read_rerun(run_dir: Path) -> dict | None:
    path = Path(run_dir) / RERUN_FILE
    if not path.is_file():
        return None
    return {str(r["trial"]): r for r in json.loads(path.read_text())["rows"] if r.get("trial") is not None}


def _plots(s, run_dir: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna.visualization.matplotlib as vis

    complete = _complete(s.study)
    if not complete:
        return
    first = s.names[0]
    target = (lambda t: t.values[0]) if len(s.names) > 1 else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plots = [(HISTORY_PLOT, lambda: vis.plot_optimization_history(s.study, target=target, target_name=first))]
        varied = [p for p in s.params if len({t.params.get(p.name) for t in complete}) > 1]
        if len(complete) >= 2 and varied:
            plots.append(
                (IMPORTANCE_PLOT, lambda: vis.plot_param_importances(s.study, target=target, target_name=first))
            )
        if len(s.names) > 1:
            plots.append((PARETO_PLOT, lambda: vis.plot_pareto_front(s.study, target_names=s.names)))
        for name, make in plots:
            ax = make()
            fig = ax.figure if hasattr(ax, "figure") else ax.flat[0].figure
            fig.set_size_inches(7, 4.5)
            fig.tight_layout()
            _save(fig, run_dir / name)
            plt.close(fig)
        if len(complete) < 2 or not varied:  # nothing to rank: say so in the image's place
            fig, ax = plt.subplots(figsize=(7, 2))
            ax.axis("off")
            ax.text(0.5, 0.5, "parameter importances need 2 finished trials that differ", ha="center", va="center")
            _save(fig, run_dir / IMPORTANCE_PLOT)
            plt.close(fig)


def _save(fig, path: Path) -> None:
    """The figure as a PNG, written atomically (the processes of a shared study write the same files)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    atomic_write(path, lambda f: f.write(buffer.getvalue()))


def log_trial_hparams(s, number: int) -> None:
    """The trial's TensorBoard hparams row: its parameters and objectives, in ``tensorboard/trial_NNNNN``."""
    from torch.utils.tensorboard import SummaryWriter

    t = next(t for t in s.study.get_trials(deepcopy=False) if t.number == number)
    hparams = {"trial": number}
    for p in s.params:
        v = t.params.get(p.name)
        hparams[p.name] = v if isinstance(v, (int, float, str, bool)) else str(v)
    metrics = {f"hparam/{n}": float(v) for n, v in zip(s.names, t.values, strict=True)}
    metrics.update({f"hparam/{n}_se": float(se) for n, se in zip(s.names, t.user_attrs.get("se") or [], strict=True)})
    w = SummaryWriter(str(Path(s.run_dir) / TENSORBOARD_DIR / f"trial_{number:05d}"))
    try:
        w.add_hparams(hparams, metrics, run_name=".")
    finally:
        w.close()
