#!/usr/bin/env python
"""Train PAL teams: ``python scripts/train.py [overrides]`` (Hydra; conf/ holds the groups).

Examples::

    python scripts/train.py commander=FN opponent=learning     # one case, 25 replications x 1500 rounds
    python scripts/train.py -m +sweep=paper24                  # the paper's 24 cases as a multirun
    python scripts/train.py experiment=paper                   # the 24 cases as one batch of 600 battles
    python scripts/train.py debug=fast                         # a few seconds
    python scripts/train.py resume=true ...                    # continue an interrupted run

This is a thin wrapper over ``paltorch.training.run``: the library takes the typed config and never
imports hydra. Bad input exits with status 2 and one line on stderr; an interrupted run exits 130
after writing its checkpoint.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from paltorch.cli import check_overrides
from paltorch.config import ConfigError
from paltorch.config_store import register_configs

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def app(cfg: DictConfig) -> float | None:
    from paltorch.training import RunInterrupted, run

    try:
        result = run(OmegaConf.to_object(cfg), warm_clip=True)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except RunInterrupted as exc:
        print(f"interrupted: {exc}", file=sys.stderr)
        sys.exit(130)
    for case in result.cases:
        print(
            f"{case.name}: last-epoch team ED {case.last_epoch_ed:+.4f} ± {case.last_epoch_ed_se:.4f}  ({case.folder})"
        )
    if result.turns:
        print(f"{result.turns:,} battle-turns in {result.seconds:.1f} s ({result.turns_per_second:,.0f}/s)")
    print(next_steps(result.run_dir, result.cases[0].folder))
    return result.cases[0].last_epoch_ed if len(result.cases) == 1 else None


def next_steps(run_dir: Path, case_dir: Path) -> str:
    """Where the results are and the commands that look at them."""
    lines = [
        f"results in {run_dir}; next:",
        f"  tensorboard --logdir {run_dir}",
        f"  python scripts/report.py {run_dir}",
    ]
    if any((Path(case_dir) / name).is_file() for name in ("qtables.pt", "networks.pt")):
        lines.append(f"  python scripts/replay.py {case_dir}")
    return "\n".join(lines)


def main() -> None:
    problem = check_overrides(sys.argv[1:], CONF_DIR)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)
    register_configs(CONF_DIR)
    app()


if __name__ == "__main__":
    main()
