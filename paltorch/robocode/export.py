"""A paltorch run's PAL team as a Robocode team jar (the Java robot of ``robocode/paltorch/``).

The jar holds what Robocode's own packager writes (``robocode.repository`` ``JarCreator``): the
classes, ``paltorch/PalRobot.properties``, the team file ``paltorch/PalTeam.team`` (five copies of
``paltorch.PalRobot``; the first listed is the leader) and the robot's data folder
``paltorch/PalRobot.data/``, which Robocode copies into the robot's writable folder on first use:

- ``pal_<version>.properties``: the learner (alpha, gamma, epsilon), ``learn``, the [A] tactics, a
  seed, and per team and robot the Eq. 3 factors of every role's actions (``factor`` multiplies a
  base reward >= 0, ``loss_factor`` a negative one, as ``learner.reward_adjustment`` says);
- ``q_<version>_t<T>_r<R>.bin``: robot R of team T's three Q-tables, commander, driver, gunner,
  each ``[72, A]`` row-major big-endian float64 (``Settings.readTables``).

``<version>`` is a digest of the classes and the files' content, also the robot's and the team's ``version``:
Robocode 1.9.3.9 keeps one data folder per robot class (``robots/.data/paltorch/PalRobot.data/``),
shared by every jar of the class, so each export's files carry its version in their names, and
two exports in one ``robots/`` folder (or one battle) never read each other's.

Team 0 is the case's PAL team; a case whose opponent is a PAL team (Study II) adds team 1, played by
a second copy of the team in the same battle (``PalRobot``'s numbering rule). Greedy by default
(epsilon 0, no learning); ``learn=True`` keeps the case's epsilon and learns, writing
``learned_<version>_t<T>_r<R>.bin`` at the battle's end. Robocode's data quota (200,000 bytes per robot
class, ``robocode.robot.filesystem.quota``) must hold the files and, when learning, the learned
tables: an export that would not fit is refused.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from paltorch.outputs import CASE_FILE, NETWORKS_FILE, QTABLES_FILE, RUN_FILE, read_status
from paltorch.pal.personality import loss_factors
from paltorch.robocode.javac import ROBOCODE_VERSION, compile_sources
from paltorch.robots.perception import NUM_STATES
from paltorch.robots.programs import NUM_ACTIONS, ROLES

PACKAGE = "paltorch"
ROBOT_CLASS = f"{PACKAGE}.PalRobot"
TEAM_CLASS = f"{PACKAGE}.PalTeam"
SOURCES = Path(__file__).resolve().parents[2] / "robocode" / PACKAGE  # the Java robot's sources
DATA_QUOTA = 200_000  # bytes per robot class: Robocode's robocode.robot.filesystem.quota default
TACTICS_KEYS = (
    "commander_turns", "radar_lock_factor", "move_distance", "random_distance_min", "random_distance_max",
    "driver_max_turns", "idle_turns", "aim_tolerance_deg", "fire_power", "gunner_max_turns", "recent_turns",
    "help_damage",
)  # fmt: skip


class ExportError(ValueError):
    """A run folder or a choice that cannot be exported; the message is one line."""


@dataclass(frozen=True)
class CaseTables:
    """What an export takes from a run: the case's record and one replication's tables."""

    case_dir: Path | None  # None: not from a run (``fresh_case``)
    case: dict  # case.json
    replication: int
    tables: dict[str, np.ndarray]  # role -> [T, R, S, A] float64 of the chosen replication
    pal_teams: tuple[int, ...]  # teams played by PAL robots (0; and 1 in Study II)


@dataclass(frozen=True)
class ExportInfo:
    """A written team jar."""

    jar: Path
    team: str  # the team's name in Robocode's repository, e.g. ``paltorch.PalTeam 3f2a9c1d``
    version: str
    data_bytes: int  # the data files' size (with the learned tables when learning)
    case: str
    replication: int
    learn: bool


def case_dirs(run_dir: Path) -> list[Path]:
    """The case folders of a run folder (the folder itself for a single case)."""
    if (run_dir / CASE_FILE).is_file():
        return [run_dir]
    return sorted(p.parent for p in run_dir.glob(f"*/{CASE_FILE}"))


def read_case(run_dir: Path | str, replication: int = 0, case: str | None = None) -> CaseTables:
    """The record and one replication's Q-tables of a finished run's case; ``ExportError`` (one line)
    for a folder that is not a finished run, an unknown case, or a replication out of range."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ExportError(f"{run_dir}: no such folder")
    status = read_status(run_dir) or read_status(run_dir.parent)  # a run folder, or a case folder of one
    if status is None:
        raise ExportError(f"{run_dir}: not a run folder (no {RUN_FILE}; scripts/train.py writes one)")
    if status.get("status") != "finished":
        raise ExportError(
            f"{run_dir}: the run is not finished (status {status.get('status')!r}); resume=true finishes it"
        )
    dirs = case_dirs(run_dir)
    if not dirs:
        raise ExportError(f"{run_dir}: the run has no {CASE_FILE}")
    names = [json.loads((d / CASE_FILE).read_text())["name"] for d in dirs]
    if case is None:
        if len(dirs) > 1:
            raise ExportError(f"{run_dir} holds {len(dirs)} cases: choose one with --case (one of {', '.join(names)})")
        index = 0
    elif case in names:
        index = names.index(case)
    else:
        raise ExportError(f"--case {case!r} is not a case of {run_dir} (one of {', '.join(names)})")
    case_dir = dirs[index]
    if (case_dir / NETWORKS_FILE).is_file():
        raise ExportError(
            f"{case_dir}: a neural learner's run ({NETWORKS_FILE}); the Java PAL robot plays Q-tables: export a "
            "run of learner=tabular"
        )
    if not (case_dir / QTABLES_FILE).is_file():
        raise ExportError(f"{case_dir}: no {QTABLES_FILE} (is the run finished?)")
    try:
        record = json.loads((case_dir / CASE_FILE).read_text())
        saved = torch.load(case_dir / QTABLES_FILE, weights_only=True)
    except Exception as exc:  # a damaged or foreign file: JSON, zip, pickle and runtime errors
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise ExportError(
            f"{case_dir}: {CASE_FILE} or {QTABLES_FILE} is damaged ({type(exc).__name__}: {first})"
        ) from None
    replications = int(saved[ROLES[0]].shape[0])
    if not 0 <= replication < replications:
        raise ExportError(
            f"--replication {replication} is out of range: the case has {replications} (0..{replications - 1})"
        )
    tables = {role: saved[role][replication].to(torch.float64).numpy() for role in ROLES}  # [T, R, S, A]
    pal_teams = tuple(t for t, team in enumerate(record["teams"]) if team["program"] == "pal")
    return CaseTables(case_dir, record, replication, tables, pal_teams)


def factors(record: dict, team: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Role -> (Eq. 3 ``factor [R, A]``, ``loss_factor [R, A]``) of a PAL team of a case record:
    ``1 + A . tally[a]`` per robot (``paltorch.pal.personality.reward_factors``' arithmetic)."""
    agents = record["teams"][team]["agents"]
    adjustment = record["learner"]["reward_adjustment"]
    out = {}
    for role in ROLES:
        a = torch.tensor([robot["A"] for robot in agents[role]], dtype=torch.float64)  # [R, 4]
        tally = torch.tensor(record["tallies"][role], dtype=torch.float64)  # [A, 4]
        factor = 1.0 + a @ tally.T  # [R, A]
        loss = loss_factors({role: factor}, adjustment)[role]
        out[role] = (factor.numpy(), loss.numpy())
    return out


def _numbers(values) -> str:
    """Comma list of floats that Java's ``Double.parseDouble`` reads back exactly (``repr``)."""
    return ",".join(repr(float(v)) for v in values)


def settings_text(ct: CaseTables, learn: bool, seed: int) -> str:
    """``pal_<version>.properties`` of an export (``robocode/paltorch/Settings.java`` reads it)."""
    rec = ct.case
    learner = rec["learner"]
    lines = [
        f"# paltorch export: case {rec['name']}, replication {ct.replication}",
        f"teams={len(ct.pal_teams)}",
        f"robots={rec['arena']['robots_per_team']}",
        f"learner.alpha={float(learner['alpha'])!r}",
        f"learner.gamma={float(learner['gamma'])!r}",
        f"learner.epsilon={float(learner['epsilon']) if learn else 0.0!r}",
        f"learn={'true' if learn else 'false'}",
        f"seed={seed}",
    ]
    lines += [f"tactics.{k}={rec['tactics'][k]!r}" for k in TACTICS_KEYS]
    for slot, team in enumerate(ct.pal_teams):
        for role, (factor, loss) in factors(rec, team).items():
            for r in range(factor.shape[0]):
                lines.append(f"t{slot}.r{r}.{role}.factor={_numbers(factor[r])}")
                lines.append(f"t{slot}.r{r}.{role}.loss_factor={_numbers(loss[r])}")
    return "\n".join(lines) + "\n"


def tables_bytes(ct: CaseTables, team: int, robot: int) -> bytes:
    """``q_<version>_t<T>_r<R>.bin``: the three tables of one robot, big-endian float64, roles in ROLES order."""
    return b"".join(np.ascontiguousarray(ct.tables[role][team, robot], dtype=">f8").tobytes() for role in ROLES)


def data_files(ct: CaseTables, learn: bool, seed: int, version: str) -> dict[str, bytes]:
    """The data folder's files, by name."""
    files = {}
    robots = ct.case["arena"]["robots_per_team"]
    for slot, team in enumerate(ct.pal_teams):
        for r in range(robots):
            files[f"q_{version}_t{slot}_r{r}.bin"] = tables_bytes(ct, team, r)
    files[f"pal_{version}.properties"] = settings_text(ct, learn, seed).encode()
    return files


def robot_properties(version: str, description: str) -> str:
    """``PalRobot.properties`` (keys of Robocode's ``RobotItem``)."""
    return (
        f"robot.classname={ROBOT_CLASS}\nrobot.version={version}\nrobot.author.name=paltorch\n"
        f"robot.description={description}\nrobocode.version={ROBOCODE_VERSION}\nrobot.include.data=true\n"
        "robot.include.source=false\n"
    )


def team_file(version: str, robots: int, description: str) -> str:
    """``PalTeam.team`` (keys of Robocode's ``TeamItem``): ``robots`` copies of the PAL robot."""
    members = ",".join([f"{ROBOT_CLASS} {version}"] * robots)
    return (
        f"team.members={members}\nteam.version={version}\nteam.author.name=paltorch\n"
        f"team.description={description}\nrobocode.version={ROBOCODE_VERSION}\n"
    )


def fresh_case(cfg, case) -> CaseTables:
    """A case of a config with empty tables (the paper's system learning from scratch in Robocode:
    ``scripts/robocode_learn.py``); ``cfg``: a ``TrainConfig``, ``case``: one of its ``cases()``."""
    from paltorch.cases import case_info

    a = cfg.arena
    record = {
        **case_info(case, a.robots_per_team, cfg.catalog(), cfg.tally_rows()),
        "learner": dataclasses.asdict(cfg.learner), "arena": dataclasses.asdict(a),
        "tactics": dataclasses.asdict(cfg.tactics),
    }  # fmt: skip
    shape = (2, a.robots_per_team, NUM_STATES)
    tables = {role: np.zeros((*shape, NUM_ACTIONS[role]), np.float64) for role in ROLES}
    pal_teams = tuple(t for t, team in enumerate(record["teams"]) if team["program"] == "pal")
    return CaseTables(None, record, 0, tables, pal_teams)


def export_team(
    run_dir: Path | str, out: Path | str, replication: int = 0, learn: bool = False, case: str | None = None,
    seed: int = 0,
) -> ExportInfo:  # fmt: skip
    """Writes the team jar ``out`` of a run's case and replication (``export_case``)."""
    return export_case(read_case(run_dir, replication, case), out, learn, seed)


def export_case(ct: CaseTables, out: Path | str, learn: bool = False, seed: int = 0) -> ExportInfo:
    """Writes the team jar ``out`` of a case's tables (see the module docstring).

    ``seed``: the Java robots' random streams. Raises ``ExportError`` (one line) for data that would
    not fit Robocode's quota, and ``RobocodeMissing`` without a JDK or Robocode.
    """
    if not ct.pal_teams:
        raise ExportError(f"case {ct.case['name']}: it has no PAL team to export")
    probe = data_files(ct, learn, seed, "")
    robots = ct.case["arena"]["robots_per_team"]
    learned = sum(len(v) for k, v in probe.items() if k.startswith("q_")) if learn else 0
    size = sum(len(v) for v in probe.values()) + learned
    if size > DATA_QUOTA:
        raise ExportError(
            f"the data files need {size:,} bytes ({len(ct.pal_teams)} team(s) x {robots} robots"
            f"{', with the learned tables' if learn else ''}), above Robocode's data quota of {DATA_QUOTA:,}"
        )
    classes = compile_sources(sorted(SOURCES.glob("*.java")))
    digest = hashlib.sha256()
    for name, data in [*sorted(classes.items()), *sorted(probe.items())]:
        digest.update(name.encode() + data)
    version = "x" + digest.hexdigest()[:8]  # one version per program and tables: two exports can meet in one battle
    files = data_files(ct, learn, seed, version)
    description = f"PAL team of paltorch: {ct.case['name']}, replication {ct.replication}" + (
        ", learning" if learn else ""
    )
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as jar:
        jar.writestr("META-INF/MANIFEST.MF", f"Manifest-Version: 1.0\nrobots: {TEAM_CLASS}\n")
        for rel, data in sorted(classes.items()):
            jar.writestr(rel, data)
        jar.writestr(f"{PACKAGE}/PalRobot.properties", robot_properties(version, description))
        jar.writestr(f"{PACKAGE}/PalTeam.team", team_file(version, robots, description))
        for name, data in sorted(files.items()):
            jar.writestr(f"{PACKAGE}/PalRobot.data/{name}", data)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_bytes(buf.getvalue())
    tmp.replace(out)
    return ExportInfo(out, f"{TEAM_CLASS} {version}", version, size, ct.case["name"], ct.replication, learn)
