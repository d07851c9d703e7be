"""The paper's own system rebuilt: PAL robots learning from empty tables in real Robocode 1.9.3.9, against
the same case learning in paltorch.

    python scripts/robocode_learn.py --replications 10 --rounds 200                       # the default case
    python scripts/robocode_learn.py --replications 10 --rounds 200 opponent=learning commander=FN --json

The train.py overrides choose one case (its personalities, opponent, learner and tactics). The Java PAL
robots (``scripts/export_robocode.py --learn`` with empty tables) play ``--replications`` battles of
``--rounds`` rounds headless, one battle per replication as the paper ran them, ``--jobs`` JVMs at once;
the tables persist across a battle's rounds. paltorch plays the same case with as many battles on the
compiled engine. Compared: the per-round team ED of the first and the last ``--window`` rounds (KS and
Welch on the pooled rounds; Welch on the replications' means), all rounds, the opponent's ED and the win
rate, at 1 % (``paltorch.robocode.compare``). Exit status 0 when the first and last windows agree, else 1.
``--json`` prints one object: ``real.team_ed`` and ``paltorch.team_ed`` (R lists of M numbers), the
opponent's EDs, decided turns and winners likewise, Robocode's skipped turns, the robots' error lines,
and ``tests``. Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.config import ConfigError  # noqa: E402
from paltorch.robocode.battle import RobocodeBattleError  # noqa: E402
from paltorch.robocode.compare import format_tests, robocode_health  # noqa: E402
from paltorch.robocode.export import ExportError  # noqa: E402
from paltorch.robocode.tools import RobocodeMissing, find_tools  # noqa: E402

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def compose_case(overrides: list[str]):
    """The ``TrainConfig`` of ``conf/config.yaml`` with ``overrides`` (checked as train.py checks them)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from paltorch.cli import check_overrides
    from paltorch.config import validate
    from paltorch.config_store import register_configs

    problem = check_overrides(overrides, CONF_DIR)
    if problem:
        raise ConfigError(problem)
    register_configs(CONF_DIR)
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=[*overrides, f"out_dir={tempfile.gettempdir()}"])
        cfg = validate(OmegaConf.to_object(cfg))
    except (HydraException, OmegaConfBaseException) as exc:
        raise ConfigError(str(exc).splitlines()[0]) from None
    cases = cfg.cases()
    if len(cases) != 1:
        raise ConfigError(f"the overrides give {len(cases)} cases; robocode_learn.py plays one (e.g. commander=FN)")
    return cfg, cases[0]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--replications", type=int, required=True, help="battles R (one per replication)")
    p.add_argument("--rounds", type=int, required=True, help="rounds M per battle")
    p.add_argument("--window", type=int, default=40, help="rounds of the first / last window (default 40)")
    p.add_argument("--jobs", type=int, default=2, help="real Robocode JVMs at once (default 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of both systems' random numbers")
    p.add_argument("--plot", type=Path, default=None, help="also draw the comparison into this PNG")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args, overrides = p.parse_known_args(argv)
    for key in ("replications", "rounds", "window", "jobs"):
        if getattr(args, key) < 1:
            print(f"robocode_learn.py: --{key} must be >= 1, got {getattr(args, key)}", file=sys.stderr)
            return 2
    try:
        cfg, case = compose_case(overrides)
        find_tools()
        from paltorch.robocode.evaluate import learn
        from paltorch.robocode.export import fresh_case

        out = learn(fresh_case(cfg, case), cfg, args.replications, args.rounds, args.seed, args.jobs, args.window)
    except (ExportError, RobocodeMissing, ConfigError, RobocodeBattleError) as exc:
        print(f"robocode_learn.py: {exc}", file=sys.stderr)
        return 2
    if args.plot is not None:
        from paltorch.robocode.figures import learning_curves

        learning_curves(out, args.plot)
    if args.json:
        print(json.dumps(out))
    else:
        real, pal = out["real"], out["paltorch"]
        print(f"{out['case']}: {args.replications} x {args.rounds} rounds learning; real {real['seconds']:.0f} s, "
              f"paltorch {pal['seconds']:.1f} s")  # fmt: skip
        print(format_tests(out["tests"]))
        print(robocode_health(real, left_out=False))
    return 0 if out["passed"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
