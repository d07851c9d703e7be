#!/usr/bin/env python
"""Draw one round played with a finished run's final Q-tables or networks, as an animated GIF.

    python scripts/replay.py RUN_DIR [--case NAME] [--replication I] [--seed S] [--out PATH]
                             [--max-turns T] [--epsilon E] [--every K] [--size PX] [--fps F]

RUN_DIR is a finished run folder of ``scripts/train.py``: one case (``case.json`` and
``qtables.pt``, or a neural learner's ``networks.pt``, in it) or an experiment (one such folder per
case; choose one with ``--case``). The round is played by both teams with the tables or networks of
replication I (greedy unless ``--epsilon``; ``learner=ppo`` samples its policy), in
battle I's random streams (``--seed`` defaults to the run's), so it starts as that replication's
first round did. The GIF goes to ``--out`` (default ``replay.gif`` in the case folder; a ``.mp4``
name needs the optional package imageio-ffmpeg; a ``.png`` name saves only the last frame, e.g.
``--max-turns 48 --out frame.png``). Bad input: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.arena.config import BACKENDS  # noqa: E402
from paltorch.cases import case_battle_ids, case_from_info  # noqa: E402
from paltorch.compiled.threads import set_threads  # noqa: E402
from paltorch.outputs import CASE_FILE, NETWORKS_FILE, QTABLES_FILE  # noqa: E402
from paltorch.pal.personality import ROLES  # noqa: E402
from paltorch.render import frames_to_gif, frames_to_mp4, mp4_available  # noqa: E402
from paltorch.replay import case_folders, play_round, replay_env, replication_networks  # noqa: E402

DEFAULT_MAX_TURNS = 1000


class UsageError(ValueError):
    """Bad command-line input; the message names the argument and what is allowed."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line instead of argparse's usage block
        raise UsageError(message)


def parse(argv: list[str]) -> argparse.Namespace:
    p = _Parser(prog="replay.py", description=__doc__.splitlines()[0])
    p.add_argument("run_dir", metavar="RUN_DIR", help="a finished run folder of scripts/train.py")
    p.add_argument("--case", default=None, help="case name (required when RUN_DIR holds several cases)")
    p.add_argument("--replication", type=int, default=0, help="which replication's tables and battle (default 0)")
    p.add_argument("--seed", type=int, default=None, help="stream seed (default: the run's seed)")
    p.add_argument(
        "--out", default=None, help="output: .gif, .mp4, or .png (last frame); default replay.gif in the case folder"
    )
    p.add_argument("--max-turns", type=int, default=DEFAULT_MAX_TURNS, help=f"stop after T turns ({DEFAULT_MAX_TURNS})")
    p.add_argument("--epsilon", type=float, default=0.0, help="exploration rate of both teams (default 0: greedy)")
    p.add_argument("--every", type=int, default=1, help="draw every K-th turn (default 1)")
    p.add_argument("--size", type=int, default=None, help="frame width in px (default: the field's width)")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second of the animation (default 25)")
    p.add_argument(
        "--backend", default=None, help=f"engine, one of {list(BACKENDS)} (default: the run's arena.backend)"
    )
    args = p.parse_args(argv)
    if args.max_turns < 1:
        raise UsageError(f"--max-turns must be an integer >= 1, got {args.max_turns}")
    if not 0.0 <= args.epsilon <= 1.0:
        raise UsageError(f"--epsilon must be a number in [0, 1], got {args.epsilon}")
    if args.every < 1:
        raise UsageError(f"--every must be an integer >= 1, got {args.every}")
    if args.size is not None and not 16 <= args.size <= 5000:
        raise UsageError(f"--size must be an integer in [16, 5000] px, got {args.size}")
    if not args.fps > 0:
        raise UsageError(f"--fps must be a number > 0, got {args.fps}")
    return args


def load_case(args: argparse.Namespace) -> tuple[Path, dict, dict[str, torch.Tensor]]:
    """The case folder, its ``case.json`` and its Q-tables, checked against the arguments."""
    run_dir = Path(args.run_dir)
    cases = case_folders(run_dir)
    if not cases:
        raise UsageError(
            f"RUN_DIR {str(run_dir)!r} is not a finished paltorch run folder "
            f"(no {CASE_FILE} with {QTABLES_FILE} or {NETWORKS_FILE} in it or in a case folder below it)"
        )
    if args.case is None:
        if len(cases) > 1:
            raise UsageError(f"--case is required: RUN_DIR holds {len(cases)} cases; choose one of {sorted(cases)}")
        args.case = next(iter(cases))
    if args.case not in cases:
        raise UsageError(f"--case {args.case!r} is not a case of RUN_DIR; choose one of {sorted(cases)}")
    folder = cases[args.case]
    try:
        info = json.loads((folder / CASE_FILE).read_text())
        tabular = (folder / QTABLES_FILE).is_file()
        tables = torch.load(
            folder / (QTABLES_FILE if tabular else NETWORKS_FILE), map_location="cpu", weights_only=True
        )
        for key in ("opponent", "arena", "tactics", "seed", *ROLES, *(() if tabular else ("learner", "replications"))):
            info[key]  # noqa: B018 - fail here, with the folder named, if case.json lacks a key
        reps = tables[ROLES[0]].shape[0] if tabular else int(info["replications"])
    except (OSError, ValueError, KeyError, RuntimeError) as exc:
        raise UsageError(f"RUN_DIR: cannot read the case in {str(folder)!r} ({type(exc).__name__}: {exc})") from None
    if not 0 <= args.replication < reps:
        raise UsageError(
            f"--replication must be an integer in [0, {reps - 1}] (the case has {reps} replications), "
            f"got {args.replication}"
        )
    return folder, info, tables


def main(argv: list[str] | None = None) -> int:
    try:
        args = parse(sys.argv[1:] if argv is None else argv)
        folder, info, tables = load_case(args)
        out = Path(args.out) if args.out else folder / "replay.gif"
        if not out.parent.is_dir():
            raise UsageError(f"--out {str(out)!r}: the folder {str(out.parent)!r} does not exist")
        if args.backend is not None and args.backend not in BACKENDS:
            raise UsageError(f"--backend must be one of {list(BACKENDS)}, got {args.backend!r}")
        if out.suffix.lower() == ".mp4" and not mp4_available():
            raise UsageError(f"--out {str(out)!r}: MP4 needs the package imageio-ffmpeg; use a .gif name")
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    torch.set_num_threads(1)  # one small battle: more threads only add overhead
    set_threads(1)
    case = case_from_info(info)
    i = args.replication
    neural = "learner" in info and info["learner"].get("name", "tabular") != "tabular"
    reps = int(info["replications"]) if neural else tables[ROLES[0]].shape[0]
    battle_id = case_battle_ids(info["name"], reps)[i : i + 1]
    seed = info["seed"] if args.seed is None else args.seed
    arena = {**info["arena"], **({} if args.backend is None else {"backend": args.backend})}
    shown = replication_networks(tables, reps, i) if neural else {r: t[i : i + 1] for r, t in tables.items()}
    env, policy = replay_env(
        [case.opponent], {r: [getattr(case, r)] for r in ROLES}, shown, battle_id, arena, info["tactics"], seed=seed,
        epsilon=args.epsilon, learner=info["learner"] if neural else None,
        observation=info.get("env", {}).get("observation", "table2"),
    )  # fmt: skip
    title = f"{info['name']} rep {i}"
    frames = play_round(env, policy, max_turns=args.max_turns, every=args.every, size=args.size, titles=[title])[0]
    if out.suffix.lower() == ".mp4":
        frames_to_mp4(frames, out, args.fps)
    elif out.suffix.lower() == ".png":
        Image.fromarray(frames[-1]).save(out)
    else:
        frames_to_gif(frames, out, args.fps)
    state = env.base_env.state
    print(f"{out}: {len(frames)} frames, {int(state.time[0])} turns of round 0 ({info['name']}, replication {i})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
