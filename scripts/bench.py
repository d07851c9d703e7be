"""Battle-turns per second of paltorch's hot paths, as a table or JSON.

    python scripts/bench.py                       # every part and size, 1 and 2 torch threads
    python scripts/bench.py --parts arena --sizes 600 --threads 1 --json
    python scripts/bench.py --parts arena --sizes 1,25 --threads 1 --backend torch,pymunk
    python scripts/bench.py --backend numba,torch --parts arena,env,train,paper   # the two engines side by side
    python scripts/bench.py --parts startup       # cold (empty numba cache) and cached start of the compiled engine
    python scripts/bench.py --parts train,paper --loop fused,torchrl   # the two training loops side by side

Rows: ``part`` (arena: the engine alone with random commands for 10 robots; env: a full
``BattleEnv`` step against the static opponent with a random policy, actions drawn outside the
timed region's env call but inside the loop; train: the full PAL training step, env +
``PersonalityReward`` + epsilon-greedy policy + in-place Q update + the round metric; paper: the
loop of ``experiment=paper``, the 24 cases of Table 6 in one batch), ``B`` battles,
``threads`` threads (torch's and the compiled engine's), ``device``, ``backend`` (the engine: ``numba``,
the compiled per-battle engine of ``paltorch/compiled``; ``torch``, the batched tensor engine; or
``pymunk``, the torch engine with the reference geometry of ``paltorch/arena/pymunk_backend.py``). The
numba arena rows step the compiled kernel on its own buffers (no torch conversion per turn). The
``startup`` part times, in fresh processes, building a 25-battle env, its reset and one step: first
with an empty numba cache (the cold compile), then with that cache (a cached start). Each row is the median of ``--repeats`` timed runs of
``--turns`` turns after a warm-up (train and paper: 300 turns, so that rounds are under way as in a
real run); a battle-turn is one turn of one battle. ``--loop`` picks the training loop of the train and
paper parts (``fused``: the compiled loop of ``paltorch/compiled/loop.py``, one call per timed run;
``torchrl``: the TorchRL modules, one step per turn; default: the backend's, ``training.loop=null``);
their rows carry ``"loop"``. ``dqn`` / ``ppo``: a neural learner's whole training step with the keys
of ``conf/learner/<name>.yaml``, its rows carrying the update-to-data figures (minibatch size,
gradient steps per turn, the measured replay ratio); ``--observation`` picks ``env.observation``
for env (default ``table2``), dqn and ppo (default ``features``).

    python scripts/bench.py --parts env,train,dqn --sizes 600 --threads 2 --observation features
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.arena import Arena, ArenaConfig, Commands  # noqa: E402
from paltorch.arena.config import BACKENDS  # noqa: E402
from paltorch.loops import LOOPS, default_loop  # noqa: E402

PARTS = ("arena", "env", "train", "paper", "dqn", "ppo", "startup")
DEFAULT_SIZES_BY_PART = {
    "arena": (1, 25, 600, 4096), "env": (1, 25, 600), "train": (1, 25, 600), "paper": (24, 600), "dqn": (25, 600),
    "ppo": (25, 600), "startup": (25,),
}  # fmt: skip
CONF_LEARNER = Path(__file__).resolve().parents[1] / "conf" / "learner"
_POOL = 32  # distinct random command sets, cycled (their generation is not timed)


def random_commands(b: int, n: int, generator: torch.Generator, device: str, dtype: torch.dtype) -> list[Commands]:
    """A pool of random AdvancedRobot commands: moves, turns, radar sweeps and shots of random power."""
    pool = []
    for _ in range(_POOL):
        c = Commands.idle(b, n, dtype=dtype, device=device)

        def u(lo: float, hi: float) -> torch.Tensor:
            return (lo + (hi - lo) * torch.rand(b, n, generator=generator, dtype=torch.float64)).to(device, dtype)

        def coin(p: float) -> torch.Tensor:
            return (torch.rand(b, n, generator=generator) < p).to(device)

        c.distance, c.set_distance = u(-300, 300), coin(0.1)
        c.body_turn, c.set_body_turn = u(-3.2, 3.2), coin(0.1)
        c.gun_turn, c.set_gun_turn = u(-3.2, 3.2), coin(0.2)
        c.radar_turn, c.set_radar_turn = u(-6.3, 6.3), coin(0.2)
        c.fire_power, c.fire = u(0.1, 3.0), coin(0.5)
        pool.append(c)
    return pool


WARMUP_TURNS = 300  # play this long before timing: bullets in flight, robots lost, as in a real round


def _timed(run, b: int, turns: int, repeats: int, device: str, warmup: int | None = None) -> list[float]:
    """Battle-turns/s of ``repeats`` timed calls ``run(turns)`` after ``warmup`` turns."""

    def once(k: int) -> None:
        run(k)
        if device != "cpu":
            torch.cuda.synchronize()

    once(max(5, turns // 5) if warmup is None else warmup)
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        once(turns)
        rates.append(b * turns / (time.perf_counter() - t0))
    return rates


def bench_arena(
    b: int,
    turns: int,
    repeats: int,
    device: str,
    dtype: str = "float64",
    warmup: int = WARMUP_TURNS,
    backend: str = "torch",
) -> list[float]:
    """Battle-turns/s of ``Arena.step`` (rounds restart as they end), one value per repeat."""
    if backend == "numba":
        return _bench_compiled_arena(b, turns, repeats)
    arena = Arena(ArenaConfig(num_battles=b, device=device, dtype=dtype, seed=1, backend=backend))
    state = arena.reset()
    pool = random_commands(b, 10, torch.Generator().manual_seed(0), device, arena.dtype)

    def run(k: int):
        nonlocal state
        for i in range(k):
            state, _ = arena.step(state, pool[i % _POOL], validate=False)
            if i % 50 == 49:  # restart finished rounds now and then, as a training loop would
                state = arena.next_round(state)

    return _timed(run, b, turns, repeats, device)


def _bench_compiled_arena(b: int, turns: int, repeats: int) -> list[float]:
    """``bench_arena`` for the compiled engine: its parallel kernel on its own buffers, the same commands."""
    import numpy as np

    from paltorch.compiled import layout
    from paltorch.compiled.arena import make_scratch, start_rounds, step_battles

    state = Arena(ArenaConfig(num_battles=b, seed=1)).reset()
    st = layout.arena_arrays(state)
    n, k = state.num_robots, state.bullet_active.shape[1]
    ev, scratch = layout.empty_events(b, n, k), make_scratch(b, n, k)
    pool = [
        layout.command_arrays(c) for c in random_commands(b, n, torch.Generator().manual_seed(0), "cpu", torch.float64)
    ]
    positions = np.full((b, n, 3), np.nan)

    def run(k_turns: int):
        for i in range(k_turns):
            step_battles(st, pool[i % _POOL], ev, scratch)
            if i % 50 == 49:  # restart finished rounds now and then, as bench_arena does
                done = st.round_over & (st.time >= st.decided_turn + st.round_tail_turns)
                start_rounds(st, done, positions, False)

    return _timed(run, b, turns, repeats, "cpu")


def bench_env(
    b: int,
    turns: int,
    repeats: int,
    device: str,
    dtype: str = "float64",
    warmup: int = WARMUP_TURNS,
    backend: str = "torch",
    observation: str = "table2",
) -> list[float]:
    """Battle-turns/s of ``BattleEnv.step_and_maybe_reset`` with uniformly random actions."""
    from paltorch.envs import BattleEnv
    from paltorch.robots.programs import NUM_ACTIONS, ROLES

    env = BattleEnv(num_battles=b, opponent="static", device=device, dtype=dtype, seed=1, backend=backend,
                    observation=observation)  # fmt: skip
    g = torch.Generator(device=device).manual_seed(0)
    td = env.reset()

    def run(k: int):
        nonlocal td
        for _ in range(k):
            for role in ROLES:
                td[role, "action"] = torch.randint(
                    NUM_ACTIONS[role], td[role, "mask"].shape, generator=g, device=device
                )
            _, td = env.step_and_maybe_reset(td)

    return _timed(run, b, turns, repeats, device)


def bench_train(
    b: int,
    turns: int,
    repeats: int,
    device: str,
    dtype: str = "float64",
    warmup: int = WARMUP_TURNS,
    backend: str = "torch",
    loop: str = "torchrl",
) -> list[float]:
    """Battle-turns/s of the full training step: env + PersonalityReward + policy + in-place update +
    the round metric (team ED of finished rounds), as in ``paltorch.training.learn``; with
    ``loop="fused"``, the compiled loop (with its ``RoundRecorder``) in calls of ``turns`` turns."""
    from paltorch.metrics.energy_derivative import team_ed
    from paltorch.training import build

    env, policy, learner = build(
        b, "static", personality={"commander": "FN"}, seed=1, device=device, dtype=dtype, backend=backend
    )
    td = env.reset()
    if loop == "fused":
        return _timed_fused(env, policy, learner, b, turns, repeats, warmup)
    ed_sum = torch.zeros(b, 2, dtype=env.base_env.float_dtype, device=device)

    def run(k: int):
        nonlocal td, ed_sum
        for _ in range(k):
            policy(td)
            out, td = env.step_and_maybe_reset(td)
            learner.update(out)
            nxt = out.get("next")
            ed_sum = ed_sum + torch.where(nxt.get("done"), team_ed(nxt.get("robots")), 0.0)

    return _timed(run, b, turns, repeats, device, warmup)


def paper_batch(b: int, device: str = "cpu", dtype: str = "float64", backend: str = "torch"):
    """``(env, policy, learner)`` of ``experiment=paper``: the 24 cases of Table 6 x ``B / 24`` replications
    in one batch of B battles, seed 1 (also used by ``scripts/probes/kernel_profile.py``)."""
    from paltorch.cases import CaseBatch
    from paltorch.config import OPPONENTS, CaseSettings
    from paltorch.training import build

    cases = [
        CaseSettings(o, **{role: name})
        for o in OPPONENTS
        for role in ("commander", "gunner", "driver")
        for name in ("TS", "TN", "FS", "FN")
    ]
    batch = CaseBatch(cases, b // 24)
    return build(b, batch.opponents(), batch.personalities(), seed=1,
                 battle_ids=batch.battle_ids(), device=device, dtype=dtype, backend=backend)  # fmt: skip


def bench_paper(
    b: int,
    turns: int,
    repeats: int,
    device: str,
    dtype: str = "float64",
    warmup: int = WARMUP_TURNS,
    backend: str = "torch",
    loop: str = "torchrl",
) -> list[float]:
    """Battle-turns/s of ``experiment=paper``'s loop (``paltorch.training.run`` without its files):
    the 24 cases of Table 6 (half of them against the learning opponent) x ``B / 24`` replications."""
    from paltorch.metrics.rounds import RoundRecorder

    env, policy, learner = paper_batch(b, device, dtype, backend)
    td = env.reset()
    if loop == "fused":
        return _timed_fused(env, policy, learner, b, turns, repeats, warmup)
    rec = RoundRecorder(b, 1500, 2, 5, env.base_env.float_dtype, env.device)
    active = rec.active

    def run(k: int):
        nonlocal td, active
        for _ in range(k):
            policy(td)
            rec.count_choices(td)
            out, td = env.step_and_maybe_reset(td)
            learner.update(out, active)
            if bool(rec.end_rounds(out.get("next")).any()):
                active = rec.active

    return _timed(run, b, turns, repeats, device, warmup)


def _timed_fused(env, policy, learner, b: int, turns: int, repeats: int, warmup: int) -> list[float]:
    """``_timed`` of the fused loop (``paltorch.loops.fused_loop.FusedLoop``): one call per timed run."""
    from paltorch.loops.fused_loop import FusedLoop
    from paltorch.metrics.rounds import RoundRecorder

    rec = RoundRecorder(b, 1500, 2, 5, env.base_env.float_dtype, env.device)
    fused = FusedLoop(env, policy, learner, rec)
    return _timed(fused.play, b, turns, repeats, "cpu", warmup)


_STARTUP = (
    "import time; t0 = time.perf_counter(); "
    "from paltorch.envs import BattleEnv; "
    "env = BattleEnv(num_battles={b}, opponent='static', backend='numba'); td = env.reset(); env.rand_step(td); "
    "print(time.perf_counter() - t0)"
)


def bench_startup(b: int, turns: int, repeats: int, device: str, *args, **kwargs) -> dict[str, float]:
    """Seconds from a fresh process's imports to its first compiled env step: empty cache, then cached."""
    import os
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        root = str(Path(__file__).resolve().parents[1])

        def once() -> float:
            out = subprocess.run([sys.executable, "-c", _STARTUP.format(b=b)], env=env, cwd=root, capture_output=True,
                                 text=True, check=True)  # fmt: skip
            return float(out.stdout.strip().splitlines()[-1])

        cold = once()
        cached = statistics.median(once() for _ in range(max(1, repeats)))
    return {"cold_s": cold, "cached_s": cached}


def learner_keys(name: str) -> dict:
    """The ``learner.*`` keys of ``conf/learner/<name>.yaml`` (the shipped defaults)."""
    from omegaconf import OmegaConf

    return OmegaConf.to_container(OmegaConf.load(CONF_LEARNER / f"{name}.yaml"))


def bench_neural(
    b: int, turns: int, repeats: int, device: str, dtype: str = "float64", warmup: int = WARMUP_TURNS,
    backend: str = "torch", learner: str = "dqn", observation: str = "features", report: dict | None = None,
) -> list[float]:  # fmt: skip
    """Battle-turns/s of a neural learner's whole training step (``learner=dqn`` or ``ppo`` with the
    keys of ``conf/learner``): env + ``PersonalityReward`` + the networks' forward for the choosing
    agents + replay or rollout + gradient steps, against the static opponent. ``report`` receives
    the update-to-data figures: minibatch size, gradient steps per turn, and (dqn) the replay ratio
    measured, transitions drawn per transition stored."""
    from paltorch.training import build

    keys = learner_keys(learner)
    env, policy, lrn = build(b, "static", personality={"commander": "FN"}, learner=learner, neural=keys,
                             gamma=keys["gamma"], epsilon=keys["epsilon"], seed=1, device=device, dtype=dtype,
                             backend=backend, observation=observation)  # fmt: skip
    td = env.reset()

    def run(k: int):
        nonlocal td
        with torch.no_grad():
            for _ in range(k):
                policy(td)
                out, td = env.step_and_maybe_reset(td)
                lrn.update(out)

    rates = _timed(run, b, turns, repeats, device, max(warmup, int(keys.get("warmup") or 0)))
    if report is not None:
        if learner == "dqn":
            stored = sum(int(w.counts.sum()) for w in lrn.writers.values())
            drawn = int(lrn.gradient_steps) * keys["batch_size"] * lrn.agents.groups * len(lrn.writers)
            report.update(batch_size=keys["batch_size"], gradient_steps_per_turn=keys["updates"] / keys["update_every"],
                          replay_ratio=round(drawn / max(1, stored), 2))  # fmt: skip
        else:
            report.update(rollout_turns=keys["rollout_turns"], epochs=keys["epochs"],
                          gradient_steps_per_turn=keys["epochs"] / keys["rollout_turns"])  # fmt: skip
    return rates


BENCHES = {"arena": bench_arena, "env": bench_env, "train": bench_train, "paper": bench_paper, "dqn": bench_neural,
           "ppo": bench_neural}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--parts", default=",".join(PARTS), help=f"comma list of {PARTS}")
    p.add_argument(
        "--sizes", default="", help="comma list of B (default per part: arena 1,25,600,4096; env and train 1,25,600)"
    )
    p.add_argument("--threads", default="1,2", help="comma list of torch thread counts")
    p.add_argument("--device", default="cpu")
    p.add_argument("--dtype", default="float64", choices=("float64", "float32"))
    p.add_argument("--turns", type=int, default=200, help="turns per timed run")
    p.add_argument("--warmup", type=int, default=WARMUP_TURNS, help="turns played before timing (train, paper)")
    p.add_argument("--repeats", type=int, default=5, help="timed runs per row (the median is reported)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.add_argument("--backend", default="numba", help=f"comma list of engines {BACKENDS}")
    p.add_argument(
        "--loop", default="", help=f"comma list of training loops {LOOPS} for train and paper (default: the backend's)"
    )
    p.add_argument("--observation", default="", help="comma list of env.observation values for env (default table2), "
                   "dqn and ppo (default features)")  # fmt: skip
    args = p.parse_args(argv)
    parts = [s for s in args.parts.split(",") if s]
    for part in parts:
        if part not in PARTS:
            p.error(f"--parts: unknown part {part!r} (allowed: {', '.join(PARTS)})")
    backends = [s for s in args.backend.split(",") if s]
    for backend in backends:
        if backend not in BACKENDS:
            p.error(f"--backend: unknown backend {backend!r} (allowed: {', '.join(BACKENDS)})")
    try:
        sizes = [int(s) for s in args.sizes.split(",") if s] or None
        threads = [int(s) for s in args.threads.split(",") if s]
    except ValueError:
        p.error("--sizes and --threads take comma lists of integers")
    loops = [s for s in args.loop.split(",") if s]
    for loop in loops:
        if loop not in LOOPS:
            p.error(f"--loop: unknown training loop {loop!r} (allowed: {', '.join(LOOPS)})")
    observations = [s for s in args.observation.split(",") if s]
    for observation in observations:
        if observation not in ("table2", "features"):
            p.error(f"--observation: unknown observation {observation!r} (allowed: table2, features)")
    if args.device != "cpu" and "numba" in backends:
        p.error("--backend numba runs on the CPU only (use --backend torch with --device cuda)")
    from paltorch.compiled.threads import set_threads

    rows = []
    for part in parts:
        if part == "startup":
            for b in sizes or DEFAULT_SIZES_BY_PART[part]:
                r = {
                    "part": "startup",
                    "B": b,
                    "backend": "numba",
                    "device": "cpu",
                    **bench_startup(b, 0, args.repeats, "cpu"),
                }
                rows.append(r)
                if not args.json:
                    print(
                        f"startup B={b:<5d} numba: cold {r['cold_s']:.1f} s, cached {r['cached_s']:.2f} s", flush=True
                    )
            continue
        for backend in backends:
            part_loops = (loops or [default_loop(backend)]) if part in ("train", "paper") else [None]
            part_observations = [None]
            if part == "env" or part in ("dqn", "ppo"):
                part_observations = observations or ["table2" if part == "env" else "features"]
            for loop in part_loops:
                if loop == "fused" and backend != "numba":
                    print(f"skipped: {part} --loop fused on {backend} (the fused loop is numba's)", file=sys.stderr)
                    continue
                for observation, th in ((o, t) for o in part_observations for t in threads):
                    torch.set_num_threads(th)
                    set_threads(th)
                    for b in sizes or DEFAULT_SIZES_BY_PART[part]:
                        if part == "paper" and b % 24:
                            print(f"skipped: paper B={b} (B must be a multiple of the 24 cases)", file=sys.stderr)
                            continue
                        turns = max(20, min(args.turns, 200_000 // b)) if b > 600 else args.turns
                        extra = {} if loop is None else {"loop": loop}
                        if observation is not None:
                            extra["observation"] = observation
                        figures: dict = {}
                        if part in ("dqn", "ppo"):
                            extra = {**extra, "learner": part, "report": figures}
                        rates = BENCHES[part](b, turns, args.repeats, args.device, args.dtype, args.warmup,
                                              backend=backend, **extra)  # fmt: skip
                        extra.pop("report", None)
                        rows.append({
                            "part": part, "B": b, "threads": th, "device": args.device, "dtype": args.dtype,
                            "battle_turns_per_s": statistics.median(rates), "turns": turns, "repeats": args.repeats,
                            "backend": backend, **extra, **figures,
                        })  # fmt: skip
                        if not args.json:
                            r = rows[-1]
                            tag = ", ".join(str(v) for v in (backend, loop, observation) if v is not None)
                            more = "".join(f", {k} {v}" for k, v in figures.items())
                            print(
                                f"{part:6s} B={b:<5d} threads={th} {args.device} {args.dtype} [{tag}]: "
                                f"{r['battle_turns_per_s']:>12,.0f} battle-turns/s{more}",
                                flush=True,
                            )
    if args.json:
        print(json.dumps({"rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
