"""Real Robocode 1.9.3.9 and paltorch side by side: MyFirstTeam against MyFirstTeam, 5 v 5 on 800 x 600.

    python scripts/bench_robocode.py                                  # 20 real rounds; B = 1 and 600 on every backend
    python scripts/bench_robocode.py --rounds 100 --backend numba --json
    python scripts/bench_robocode.py --threads 1 --sizes 1,25,600 --seconds 30

Real Robocode runs headless (Java 17 with the ``--add-opens`` flags of spec 18) in one JVM for
``--rounds`` rounds, after an untimed 1-round battle (a new working dir's first battle builds the
robot database), timed by ``scripts/robocode/BenchRounds.java`` through the public control API:
**overall** (BattleStarted to BattleCompleted, so with the time between rounds), **inside rounds**
(the sum of RoundStarted to RoundEnded) and the process (JVM start included). Its turns are the sum
of ``RoundEndedEvent.getTurns()``. ``--cpu-constant-ms`` sets the robots' per-turn CPU allowance
(``robocode.cpu.constant``; ``auto``, the default: Robocode measures its own at start, as a fresh
install does; the validation runs of ``run_myfirstteam.sh`` use 50). It is skipped, with a message,
where Java, javac or the Robocode jar is missing (``apt-get install robocode``).

paltorch plays the same battle, the MyFirstTeam port against itself with Robocode 1.9.3.9's naming rule
(``paltorch.robots.match.Match``), B battles at a time, on every ``--backend``: after a warm-up of
``--warmup`` turns it plays whole turns, rounds restarting as they end, until ``--seconds`` have passed
(``Match.advance``). A battle-turn is one turn of one battle; rounds/s counts the rounds completed in
that time ("-" when none was). The ratios divide paltorch's battle-turns/s by real Robocode's turns/s,
overall and inside rounds. On numba one kernel call plays ``20,000 // B`` turns of every battle (at
least 1; ``paltorch.compiled.match``, with no PAL robot in the battle no actions are drawn); torch and
pymunk step one turn per call.

**The PAL team** (``--pal-rounds``, 0 skips it): the paper's system rebuilt, the Java PAL robots
(``robocode/paltorch``) learning from empty tables in the default case (``python scripts/train.py``:
personality none against MyFirstTeam) in one real battle of ``--pal-rounds`` rounds, one battle at a
time as the paper ran it (``paltorch.robocode.play_battle``: a fresh working dir, 50 ms CPU constant), against
paltorch's fused loop (``training.loop=fused``, numba) on the same case at ``--pal-sizes`` (B = 1, 25,
600), for ``--seconds`` each after ``--warmup`` turns. Real Robocode's turns include the ~150 tail turns it
plays after each decisive turn (the robots no longer act in them); paltorch plays none
(``arena.round_tail_turns: 0``), so rounds/s is the ratio a user feels and turns/s the engines'.
These rows have ``case: "pal"`` (the MyFirstTeam rows ``case: "myfirstteam"``) and ``x_turns`` /
``x_rounds`` (paltorch over the rebuilt system).

Rows (``--json``): ``engine`` (``robocode 1.9.3.9`` or ``paltorch``), ``backend``, ``B``, ``threads``,
``seconds``, ``battle_turns``, ``rounds``, ``rounds_per_s``, ``battle_turns_per_s`` and, for paltorch
when the real engine ran, ``x_overall`` and ``x_in_rounds``. A benchmark, not a test. Bad input: one
line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.arena.config import BACKENDS  # noqa: E402

ROBOCODE_JAR = "/usr/share/java/robocode.jar"
ROBOCODE_DATA = "/usr/share/games/robocode"  # the Debian package's battles/, config/, robots/
JAVA_OPTS = [
    "-Xmx512M", "-Djava.awt.headless=true",
    "--add-opens", "java.base/sun.net.www.protocol.jar=ALL-UNNAMED",
    "--add-opens", "java.base/java.lang.reflect=ALL-UNNAMED",
    "--add-opens", "java.desktop/javax.swing.text=ALL-UNNAMED",
    "--add-opens", "java.desktop/sun.awt=ALL-UNNAMED",
    "--add-opens", "java.base/java.lang=ALL-UNNAMED",
    "--add-opens", "java.base/java.util=ALL-UNNAMED",
    "-Dsun.io.useCanonCaches=false", "-DNOSECURITY=true",
]  # fmt: skip
BATTLE_FILE = """#Battle Properties
robocode.battleField.width=800
robocode.battleField.height=600
robocode.battle.numRounds={rounds}
robocode.battle.gunCoolingRate=0.1
robocode.battle.rules.inactivityTime=450
robocode.battle.hideEnemyNames=false
robocode.battle.selectedRobots=sampleteam.MyFirstTeam,sampleteam.MyFirstTeam
"""
LISTENER = Path(__file__).resolve().parent / "robocode" / "BenchRounds.java"


class Skip(Exception):
    """Real Robocode cannot run here; the message says what is missing."""


def robocode_workdir(workdir: Path, cpu_constant_ms: float | None) -> Path:
    """The Robocode working dir (created once from the package's data). ``cpu_constant_ms``: the robots'
    per-turn CPU allowance (``robocode.cpu.constant``); None lets Robocode measure its own at start."""
    if not (workdir / "robots" / "sampleteam").is_dir():
        if not Path(ROBOCODE_DATA, "robots", "sampleteam").is_dir():
            raise Skip(f"no Robocode sample robots in {ROBOCODE_DATA} (apt-get install robocode)")
        shutil.copytree(ROBOCODE_DATA, workdir, dirs_exist_ok=True)
        for path in [workdir, *workdir.rglob("*")]:
            path.chmod(path.stat().st_mode | 0o200)
    (workdir / "battles").mkdir(parents=True, exist_ok=True)
    props = workdir / "config" / "robocode.properties"
    props.parent.mkdir(parents=True, exist_ok=True)
    lines = [
        ln
        for ln in (props.read_text().splitlines() if props.exists() else [])
        if not ln.startswith("robocode.cpu.constant=")
    ]
    if cpu_constant_ms is not None:
        lines.append(f"robocode.cpu.constant={round(cpu_constant_ms * 1e6)}")
    props.write_text("\n".join(lines) + "\n")
    return workdir


def bench_real_robocode(rounds: int, seed: int, jar: str, workdir: Path, cpu_constant_ms: float | None) -> dict:
    """One headless battle of ``rounds`` rounds in real Robocode, timed by BenchRounds.java."""
    for tool in ("java", "javac"):
        if shutil.which(tool) is None:
            raise Skip(f"'{tool}' not found (a JDK 17 is needed: apt-get install robocode default-jdk)")
    if not Path(jar).is_file():
        raise Skip(f"Robocode jar {jar} not found (apt-get install robocode)")
    wd = robocode_workdir(workdir, cpu_constant_ms)
    with tempfile.TemporaryDirectory(prefix="bench_robocode.") as tmp:
        subprocess.run(["javac", "-nowarn", "-cp", jar, "-d", tmp, str(LISTENER)], check=True)

        def battle(n: int) -> tuple[dict, float]:
            path = wd / "battles" / f"bench_myfirstteam_{n}.battle"
            path.write_text(BATTLE_FILE.format(rounds=n))
            out = Path(tmp) / "out.json"
            out.unlink(missing_ok=True)
            cmd = ["java", *JAVA_OPTS, f"-DWORKINGDIRECTORY={wd}", f"-DRANDOMSEED={seed}", "-cp", f"{jar}:{tmp}",
                   "BenchRounds", str(path), str(out)]  # fmt: skip
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True)
            seconds = time.perf_counter() - t0
            if proc.returncode != 0 or not out.exists():
                raise RuntimeError(f"real Robocode failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")
            return json.loads(out.read_text()), seconds

        battle(1)  # untimed: a new working dir's first battle also builds Robocode's robot database
        r, process_s = battle(rounds)
    return {
        "engine": "robocode 1.9.3.9", "backend": "java", "B": 1, "threads": None, "seconds": r["battle_s"],
        "battle_turns": r["turns"], "rounds": r["rounds"], "rounds_per_s": r["rounds"] / r["battle_s"],
        "battle_turns_per_s": r["turns"] / r["battle_s"], "in_rounds_s": r["in_rounds_s"],
        "turns_per_s_in_rounds": r["turns"] / r["in_rounds_s"], "process_s": process_s, "engine_s": r["engine_s"],
        "round_stamps_s": r["round_stamps_s"], "cpu_constant_ms": cpu_constant_ms,
    }  # fmt: skip


def bench_paltorch(backend: str, b: int, threads: int, seconds: float, warmup: int, seed: int) -> dict:
    """B battles of the MyFirstTeam port against itself, stepped for ``seconds`` after ``warmup`` turns."""
    from paltorch.compiled.threads import set_threads
    from paltorch.robots.match import Match

    torch.set_num_threads(threads)
    set_threads(threads)
    match = Match("sample_team", "sample_team", b, seed=seed, backend=backend)
    per_call = max(1, 20_000 // b) if match.compiled is not None else 1  # turns of every battle per call

    if warmup:
        match.advance(warmup)
    turns = rounds = 0
    t0 = time.perf_counter()
    while (elapsed := time.perf_counter() - t0) < seconds:
        rounds += match.advance(per_call)
        turns += b * per_call
    return {
        "engine": "paltorch", "backend": backend, "B": b, "threads": threads, "seconds": elapsed,
        "battle_turns": turns, "rounds": rounds, "rounds_per_s": rounds / elapsed if rounds else None,
        "battle_turns_per_s": turns / elapsed,
    }  # fmt: skip


def bench_pal_real(rounds: int, seed: int) -> dict:
    """The rebuilt paper system: one real battle of the Java PAL team learning from empty tables
    (the default case) against MyFirstTeam."""
    from paltorch.config import TrainConfig
    from paltorch.robocode.evaluate import play_real
    from paltorch.robocode.export import fresh_case

    cfg = TrainConfig()
    (results,), _, process_s = play_real(fresh_case(cfg, cfg.cases()[0]), True, [(rounds, seed)], 1, seed)
    r = results
    return {
        "engine": "robocode 1.9.3.9", "backend": "java", "case": "pal", "B": 1, "threads": None,
        "seconds": r.battle_s, "battle_turns": r.total_turns, "rounds": len(r.rounds),
        "rounds_per_s": len(r.rounds) / r.battle_s, "battle_turns_per_s": r.total_turns / r.battle_s,
        "in_rounds_s": r.in_rounds_s, "turns_per_s_in_rounds": r.total_turns / r.in_rounds_s,
        "process_s": process_s, "skipped_turns": r.skipped_turns, "robot_errors": r.errors,
    }  # fmt: skip


def bench_pal_paltorch(b: int, threads: int, seconds: float, warmup: int, seed: int) -> dict:
    """The default case's fused loop (``training.loop=fused``) at B battles, for ``seconds`` after
    ``warmup`` turns."""
    from paltorch.cases import CaseBatch
    from paltorch.compiled.threads import set_threads
    from paltorch.config import TrainConfig
    from paltorch.loops.fused_loop import FusedLoop
    from paltorch.robocode.paltorch_side import case_config
    from paltorch.training import _build_run

    torch.set_num_threads(threads)
    set_threads(threads)
    base = TrainConfig()
    cfg = case_config(base, base.cases()[0].name, b, 1500, seed, greedy=False)
    env, policy, learner, rec = _build_run(cfg, CaseBatch(cfg.cases(), b))
    env.reset()
    fused = FusedLoop(env, policy, learner, rec)
    per_call = max(1, 20_000 // b)
    if warmup:
        fused.play(warmup)
    rounds0 = int(rec.done_rounds.sum())
    turns = 0
    t0 = time.perf_counter()
    with torch.no_grad():
        while (elapsed := time.perf_counter() - t0) < seconds:
            played = fused.play(per_call)
            if played == 0:  # every battle has played its 1500 rounds (B = 1 on a fast machine)
                elapsed = time.perf_counter() - t0
                break
            turns += played
    rounds = int(rec.done_rounds.sum()) - rounds0
    return {
        "engine": "paltorch", "backend": "numba", "case": "pal", "B": b, "threads": threads, "seconds": elapsed,
        "battle_turns": turns, "rounds": rounds, "rounds_per_s": rounds / elapsed if rounds else None,
        "battle_turns_per_s": turns / elapsed,
    }  # fmt: skip


def pal_table(rows: list[dict]) -> str:
    """The PAL rows as a table: paltorch over the rebuilt paper system in turns/s and rounds/s."""
    lines = [f"{'PAL team (default case)':26s}{'B':>6s}{'rounds':>8s}{'rounds/s':>10s}{'turns/s':>12s}"
             f"{'x turns':>10s}{'x rounds':>10s}"]  # fmt: skip
    for r in rows:
        rps = "-" if r["rounds_per_s"] is None else f"{r['rounds_per_s']:.2f}"
        line = f"{r['engine'] + ' ' + r['backend']:26s}{r['B']:>6d}{r['rounds']:>8d}{rps:>10s}"
        line += f"{r['battle_turns_per_s']:>12,.0f}"
        if "x_turns" in r:
            xr = "-" if r["x_rounds"] is None else f"{r['x_rounds']:.0f}x"
            line += f"{r['x_turns']:>9.0f}x{xr:>10s}"
        lines.append(line)
    return "\n".join(lines)


def table(rows: list[dict]) -> str:
    """The rows as a fixed-width table, the ratios against the real engine last."""
    head = f"{'engine':18s}{'backend':>8s}{'B':>6s}{'thr':>4s}{'rounds':>8s}{'rounds/s':>10s}{'turns/s':>12s}"
    lines = [head + f"{'x overall':>11s}{'x in rounds':>12s}"]
    for r in rows:
        rps = "-" if r["rounds_per_s"] is None else f"{r['rounds_per_s']:.2f}"
        thr = "-" if r["threads"] is None else str(r["threads"])
        line = f"{r['engine']:18s}{r['backend']:>8s}{r['B']:>6d}{thr:>4s}{r['rounds']:>8d}{rps:>10s}"
        line += f"{r['battle_turns_per_s']:>12,.0f}"
        if "x_overall" in r:
            line += f"{r['x_overall']:>10.1f}x{r['x_in_rounds']:>11.1f}x"
        lines.append(line)
    real = next((r for r in rows if r["engine"] != "paltorch"), None)
    if real is not None:
        lines.append(
            f"real Robocode: {real['battle_turns']:,} turns in {real['seconds']:.1f} s overall, "
            f"{real['in_rounds_s']:.1f} s inside rounds ({real['turns_per_s_in_rounds']:,.0f} turns/s), "
            f"{real['process_s']:.1f} s with the JVM's start"
        )
    return "\n".join(lines)


def _int_list(p: argparse.ArgumentParser, key: str, text: str) -> list[int]:
    try:
        values = [int(s) for s in text.split(",") if s]
    except ValueError:
        values = []
    if not values or min(values) < 1:
        p.error(f"{key} takes a comma list of integers >= 1, got {text!r}")
    return values


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=20, help="rounds of the real Robocode battle (one JVM)")
    p.add_argument("--sizes", default="1,600", help="comma list of B, the paltorch battles run together")
    p.add_argument("--backend", default=",".join(BACKENDS), help=f"comma list of paltorch engines {BACKENDS}")
    p.add_argument("--threads", default="2", help="threads of torch and of the compiled engine (paltorch rows)")
    p.add_argument("--seconds", type=float, default=20.0, help="timed seconds per paltorch row")
    p.add_argument("--warmup", type=int, default=5, help="untimed turns before each paltorch row")
    p.add_argument("--seed", type=int, default=1, help="RANDOMSEED of real Robocode and paltorch's seed")
    p.add_argument("--jar", default=ROBOCODE_JAR, help="the Robocode 1.9.3.9 jar")
    p.add_argument(
        "--workdir", default=str(Path.home() / ".local/share/robocode/1.9.3.9"), help="Robocode's working dir"
    )
    p.add_argument(
        "--cpu-constant-ms", default="auto",
        help="robots' per-turn CPU allowance in ms (robocode.cpu.constant); auto: Robocode measures its own",
    )  # fmt: skip
    p.add_argument("--pal-rounds", type=int, default=40, help="rounds of the rebuilt PAL system's battle (0: none)")
    p.add_argument("--pal-sizes", default="1,25,600", help="comma list of B of paltorch's PAL rows")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    args = p.parse_args(argv)
    cpu_constant_ms = None
    if args.cpu_constant_ms != "auto":
        try:
            cpu_constant_ms = float(args.cpu_constant_ms)
        except ValueError:
            cpu_constant_ms = -1.0
        if not cpu_constant_ms > 0:
            p.error(f"--cpu-constant-ms must be 'auto' or a number > 0, got {args.cpu_constant_ms!r}")
    if args.rounds < 1:
        p.error(f"--rounds must be >= 1, got {args.rounds}")
    if args.seconds <= 0 or args.warmup < 0:
        p.error("--seconds must be > 0 and --warmup >= 0")
    backends = [s for s in args.backend.split(",") if s]
    for backend in backends:
        if backend not in BACKENDS:
            p.error(f"--backend: unknown backend {backend!r} (allowed: {', '.join(BACKENDS)})")
    sizes, threads = _int_list(p, "--sizes", args.sizes), _int_list(p, "--threads", args.threads)
    pal_sizes = _int_list(p, "--pal-sizes", args.pal_sizes)
    if args.pal_rounds < 0:
        p.error(f"--pal-rounds must be >= 0, got {args.pal_rounds}")

    rows, skipped = [], None
    try:
        rows.append(
            bench_real_robocode(args.rounds, args.seed, args.jar, Path(args.workdir).resolve(), cpu_constant_ms)
        )
    except Skip as why:
        skipped = f"real Robocode skipped: {why}"
        print(skipped, file=sys.stderr)
    real = rows[0] if rows else None
    for backend in backends:
        for th in threads:
            for b in sizes:
                r = bench_paltorch(backend, b, th, args.seconds, args.warmup, args.seed)
                if real is not None:
                    r["x_overall"] = r["battle_turns_per_s"] / real["battle_turns_per_s"]
                    r["x_in_rounds"] = r["battle_turns_per_s"] / real["turns_per_s_in_rounds"]
                rows.append(r)
                if not args.json:
                    print(f"  {backend} B={b} threads={th}: {r['battle_turns_per_s']:,.0f} battle-turns/s", flush=True)
    for r in rows:
        r.setdefault("case", "myfirstteam")
    pal_rows, pal_skipped = pal_benchmark(args, pal_sizes, threads[0])
    if args.json:
        print(
            json.dumps({"rows": rows, "pal_rows": pal_rows, "skipped": skipped, "pal_skipped": pal_skipped}, indent=1)
        )
    else:
        print(table(rows))
        if pal_rows:
            print(pal_table(pal_rows))
    return 0


def pal_benchmark(args, sizes: list[int], threads: int) -> tuple[list[dict], str | None]:
    """The PAL rows: the rebuilt system's battle (skipped, with the reason, without Robocode) and the fused loop."""
    if args.pal_rounds == 0:
        return [], None
    from paltorch.robocode import RobocodeMissing

    rows, skipped = [], None
    try:
        rows.append(bench_pal_real(args.pal_rounds, args.seed))
    except RobocodeMissing as why:
        skipped = f"the rebuilt PAL system skipped: {why}"
        print(skipped, file=sys.stderr)
    real = rows[0] if rows else None
    for b in sizes:
        r = bench_pal_paltorch(b, threads, args.seconds, args.warmup, args.seed)
        if real is not None:
            r["x_turns"] = r["battle_turns_per_s"] / real["battle_turns_per_s"]
            r["x_rounds"] = None if r["rounds_per_s"] is None else r["rounds_per_s"] / real["rounds_per_s"]
        rows.append(r)
        if not args.json:
            print(f"  PAL fused B={b} threads={threads}: {r['battle_turns_per_s']:,.0f} battle-turns/s", flush=True)
    return rows, skipped


if __name__ == "__main__":
    sys.exit(main())
