"""make_report and scripts/report.py on synthetic sweeps whose truth is known (tests/report/sweep.py)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image

from paltorch.report import CURVE_COLUMNS, ReportError, ReportWarning, make_report
from paltorch.report.markdown import adjustment_sentence
from paltorch.report.paper import FIGURES, TABLE6
from tests.report.sweep import DESIGN, write_case, write_paper_sweep

ROOT = Path(__file__).resolve().parents[2]
FIG_KEYS = [spec.key for spec in FIGURES]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """All 24 cases, 4 replications, 110 rounds, epoch 55; the report written into the sweep."""
    root = write_paper_sweep(tmp_path_factory.mktemp("sweep"))
    md = make_report(root)
    return root, md.read_text(), json.loads((root / "report.json").read_text())


def verdicts(doc: dict) -> dict[str, str]:
    return {f["key"]: f["verdict"] for f in doc["findings"]}


def test_table6_constants():
    assert len(TABLE6) == 24
    assert TABLE6[1] == ("static", "commander", "TS") and TABLE6[8] == ("static", "gunner", "FN")
    assert TABLE6[12] == ("static", "driver", "FN") and TABLE6[21] == ("learning", "driver", "TS")


def test_six_real_pngs(full):
    root, _, doc = full
    for key in FIG_KEYS:
        path = root / f"{key}.png"
        data = path.read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 10_000, key
        assert image.imread(path).shape == (450, 700, 4)
        assert doc["figures"][key] == f"{key}.png"


def test_findings_match_the_built_in_truth(full):
    _, md, doc = full
    expected = dict.fromkeys(["fig4", "fig5", "fig6", "fig7", "fig8", "studyI", "studyII"], "supports")
    expected["fig9"] = "does not support"  # broken on purpose: TS best, FN worst
    assert verdicts(doc) == expected
    fig6 = next(f for f in doc["findings"] if f["key"] == "fig6")
    assert [p["verdict"] for p in fig6["partial"]] == ["supports"] * 3  # FS, TN close to FN and to each other
    for key, verdict in expected.items():
        line = next(line for line in md.splitlines() if line.startswith(f"- **{key}: "))
        assert line.startswith(f"- **{key}: {verdict}.**") and f"This run {verdict}" in line
    assert "Decision rules" in md and "alpha = 0.05" in md


def test_report_json_matches_numpy(full):
    root, _, doc = full
    assert doc["sweep"]["n_cases"] == 24 and doc["sweep"]["replications"] == [4]
    last = {}
    for row in doc["cases"]:
        meta = json.loads((root / row["path"] / "case.json").read_text())
        npz = np.load(root / row["path"] / "metrics.npz")
        p, q, k = meta["replications"], meta["rounds"], meta["epoch_rounds"]
        e = q // k
        ep = npz["team_ed"].reshape(p, q, 2)[:, : e * k].reshape(p, e, k, 2).mean(2)  # [P, E, 2]
        for team, key in ((0, "team_ed_last"), (1, "opponent_ed_last")):
            assert row[key] == pytest.approx(ep[:, -1, team].mean(), abs=1e-12)
            assert row[f"{key}_se"] == pytest.approx(ep[:, -1, team].std(ddof=1) / np.sqrt(p), abs=1e-12)
        assert row["win_rate_last"] == pytest.approx((npz["winner"].reshape(p, q)[:, (e - 1) * k :] == 1).mean())
        assert row["mean_round_length"] == pytest.approx(npz["decided_turn"].mean())
        assert row["curve"]["x"] == [55, 110]
        assert row["curve"]["mean"] == pytest.approx(ep[..., 0].mean(0).tolist(), abs=1e-12)
        last[(meta["study"], meta["varied_role"], meta[meta["varied_role"]])] = ep[:, :, 0]
    # the designed truth holds exactly, and the ANOVA / Welch of Figure 6 match the formulas
    for (study, role), levels in DESIGN.items():
        for personality, (first, final) in levels.items():
            assert last[(study, role, personality)].mean(0) == pytest.approx([first, final], abs=1e-12)
    groups = [last[("I", "commander", p)][:, -1] for p in ("TS", "TN", "FS", "FN")]
    pooled = np.concatenate(groups)
    ssb = sum(4 * (g.mean() - pooled.mean()) ** 2 for g in groups)
    ssw = sum(((g - g.mean()) ** 2).sum() for g in groups)
    fig6 = doc["groups"]["fig6"]
    assert fig6["anova"]["f"] == pytest.approx((ssb / 3) / (ssw / 12), rel=1e-10)
    fn, ts = groups[3], groups[0]
    t = (fn.mean() - ts.mean()) / np.sqrt(fn.var(ddof=1) / 4 + ts.var(ddof=1) / 4)
    assert fig6["welch_fn_ts"]["test"]["t"] == pytest.approx(t, rel=1e-10)
    assert fig6["welch_fn_ts"]["test"]["mean_difference"] == pytest.approx(0.08, abs=1e-12)
    study1 = np.concatenate([v[:, -1] - v[:, 0] for key, v in last.items() if key[0] == "I"])
    assert doc["trends"]["I"]["test"]["mean_difference"] == pytest.approx(study1.mean(), abs=1e-12)
    assert doc["trends"]["I"]["test"]["n"] == 48


def test_magnitude_against_the_papers_axes(full):
    """Each figure's curves against the paper's y axis: the designed levels lie inside every axis."""
    from paltorch.report.analysis import magnitude

    _, md, doc = full
    for f in doc["findings"][:6]:
        m, spec = f["magnitude"], next(s for s in FIGURES if s.key == f["key"])
        assert m["verdict"] == "supports" and m["inside"] >= 0.75 and m["points"] == 4 * 2
        assert m["paper_axis"] == list(spec.y_axis) and "Magnitude: the curves span" in f["sentence"]
    fig6 = doc["groups"]["fig6"]["magnitude"]
    assert fig6["ours"] == pytest.approx([-0.32, -0.20], abs=1e-12)  # TS's first level, FN's last
    assert "lie inside it (the paper's magnitude)." in md
    far = magnitude((-0.20, -0.08), [np.array([-0.45, -0.40]), np.array([-0.50, -0.10])])
    assert far == {"paper_axis": [-0.20, -0.08], "ours": [-0.50, -0.10], "inside": 0.25, "points": 4}
    assert magnitude((-0.2, -0.1), []) is None and magnitude((-0.2, -0.1), [np.zeros(0)]) is None


def test_epoch_curves_csv_holds_the_report_curves(full):
    import csv

    root, _, doc = full
    with open(root / "epoch_curves.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 24 * 2 and list(rows[0]) == list(CURVE_COLUMNS)
    for c in doc["cases"]:
        mine = [r for r in rows if r["case"] == c["name"]]
        assert [int(r["round"]) for r in mine] == c["curve"]["x"] and [r["epoch"] for r in mine] == ["1", "2"]
        assert [float(r["team_ed_mean"]) for r in mine] == c["curve"]["mean"]  # exact: written with repr
        assert [float(r["team_ed_se"]) for r in mine] == c["curve"]["se"]
        assert {r["study"] for r in mine} == {c["study"]} and {r["replications"] for r in mine} == {"4"}


def test_partial_sweep_draws_what_it_can(tmp_path):
    # Study I complete and case 13 only; 120 rounds (2 whole epochs, 10 rounds of +5.0 dropped)
    root = write_paper_sweep(tmp_path / "sweep", cases=[*range(1, 13), 13], rounds=120)
    out = tmp_path / "out"
    md = make_report(root, out).read_text()
    doc = json.loads((out / "report.json").read_text())
    assert sorted(p.name for p in out.glob("fig*.png")) == ["fig4.png", "fig5.png", "fig6.png", "fig9.png"]
    assert (out / "curves.png").is_file()  # every case, paper or not
    assert doc["figures"]["fig7"] is None and doc["figures"]["fig8"] is None
    assert "Figure 7: Study II, driver: not drawn" in md and "case 21 (learning, driver TS)" in md
    assert "Figure 8: Study II, gunner: not drawn" in md and "case 20 (learning, gunner FN)" in md
    assert [m["table6_case"] for m in doc["groups"]["fig9"]["missing"]] == [14, 15, 16]
    v = verdicts(doc)
    assert v["fig6"] == "supports" and v["studyI"] == "supports"
    assert all(v[key] == "cannot tell" for key in ("fig7", "fig8", "fig9", "studyII"))
    assert doc["groups"]["fig6"]["members"]["FN"]["mean"] == pytest.approx(-0.20, abs=1e-12)
    assert not list(root.glob("*.png"))  # --out, not the sweep


def test_too_few_replications_or_epochs(tmp_path):
    doc_of = lambda root: json.loads((make_report(root).parent / "report.json").read_text())  # noqa: E731
    one_rep = doc_of(write_paper_sweep(tmp_path / "p1", cases=[1, 2, 3, 4], replications=1))
    assert verdicts(one_rep)["fig6"] == "cannot tell"
    assert one_rep["groups"]["fig6"]["reason"] == "too few replications (n = 1 < 2)"
    assert one_rep["cases"][0]["team_ed_last_se"] == 0.0
    one_epoch = doc_of(write_paper_sweep(tmp_path / "e1", cases=range(1, 13), rounds=60))
    assert verdicts(one_epoch)["fig6"] == "supports"  # the last-epoch tests need one whole epoch
    assert (
        one_epoch["trends"]["I"]["reason"] == "fewer than 2 epochs" and verdicts(one_epoch)["studyI"] == "cannot tell"
    )


def test_incomplete_and_duplicate_cases_warn(tmp_path):
    root = write_paper_sweep(tmp_path / "sweep", cases=[1, 2, 3, 4])
    (write_case(root, "static", "gunner", "TS", -0.3, -0.2, folder="running") / "metrics.npz").unlink()
    shutil.copytree(root / "multirun" / "3", root / "zz_again")
    with pytest.warns(ReportWarning) as record:
        md = make_report(root).read_text()
    messages = [str(w.message) for w in record]
    assert any("skipping incomplete case folder" in m and "running" in m for m in messages)
    assert any("repeats fig6 FN" in m and "zz_again" in m for m in messages)
    assert "skipped incomplete case folder" in md and "repeats fig6 FN" in md
    assert json.loads((root / "report.json").read_text())["sweep"]["n_cases"] == 5


def test_action_shares_of_the_last_epoch(full):
    """report.json's last-epoch action shares equal the npz counts, and report.md shows each with its
    Eq. 3 factor (the report's copy of Tables 3-5 is the learner's)."""
    root, md, doc = full
    for row in doc["cases"]:
        npz = np.load(root / row["path"] / "metrics.npz")
        for role in ("commander", "driver", "gunner"):
            counts = npz[f"actions_{role}"].reshape(4, 110, 2, -1)[:, 55:110, 0].sum((0, 1))  # [A]
            assert row["actions_last"][role] == pytest.approx((counts / counts.sum()).tolist(), abs=1e-15)
    fig9 = md.split("### Figure 9: Study II (learning), commander")[2].split("###")[0]  # the actions section's
    assert "| Personality | attacker_of_teammate | closest_enemy | last_shooter | teammates_target |" in fig9
    ts = next(r for r in doc["cases"] if r["table6_case"] == 13)["actions_last"]["commander"]
    assert f"| TS | {ts[0]:.3f} (x1) | {ts[1]:.3f} (x3) | {ts[2]:.3f} (x3) | {ts[3]:.3f} (x1) |" in fig9
    assert "scales its gains and its losses up (learner.reward_adjustment=scale, the paper's Eq. 3)." in md
    gains = {"sweep": {"learner": [{"alpha": 0.1, "reward_adjustment": "gains"}]}}
    assert adjustment_sentence(gains) == (
        "scales its gains up and leaves its losses as they are (learner.reward_adjustment=gains)"
    )


def test_report_tables_are_the_learners():
    import torch

    from paltorch.pal import personality
    from paltorch.report.paper import ACTIONS, PREFERENCES, TALLIES, reward_factors

    assert ACTIONS == personality.ACTION_NAMES and TALLIES == personality.TALLIES
    assert PREFERENCES == {k: v for k, v in personality.PERSONALITIES.items() if k != "none"}
    for role in ACTIONS:
        for name in (*PREFERENCES, "none"):
            learner = personality.reward_factors({r: [[name]] for r in ACTIONS}, torch.float64, robots_per_team=1)[
                role
            ][0, 0, 0]
            assert reward_factors(role, name) == tuple(int(x) for x in learner)


def test_sweep_without_action_counts(tmp_path):
    case = write_case(tmp_path / "s", "static", "commander", "TS", -0.3, -0.2)
    arrays = {k: v for k, v in np.load(case / "metrics.npz").items() if not k.startswith("actions_")}
    np.savez_compressed(case / "metrics.npz", **arrays)
    md = make_report(tmp_path / "s").read_text()
    doc = json.loads((tmp_path / "s" / "report.json").read_text())
    assert doc["cases"][0]["actions_last"] == {"commander": None, "driver": None, "gunner": None}
    assert "### Figure 6" in md and md.count("### Figure 6") == 1  # the tests' section only


def test_bad_input_raises_report_error(tmp_path):
    with pytest.raises(ReportError, match="SWEEP_DIR '.*nope' is not an existing folder"):
        make_report(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ReportError, match=r"holds no case outputs \(no \*/case.json with metrics.npz\)"):
        make_report(tmp_path / "empty")
    case = write_case(tmp_path / "bad", "static", "commander", "TS", -0.3, -0.2)
    arrays = dict(np.load(case / "metrics.npz"))
    np.savez_compressed(case / "metrics.npz", **(arrays | {"team_ed": arrays["team_ed"][:-1]}))
    with pytest.raises(ReportError, match="team_ed has shape"):
        make_report(tmp_path / "bad")
    np.savez_compressed(case / "metrics.npz", **(arrays | {"actions_driver": arrays["actions_driver"][:, :, :4]}))
    with pytest.raises(ReportError, match=r"actions_driver has shape \(440, 2, 4\), expected \(440, 2, 5\)"):
        make_report(tmp_path / "bad")
    team_ed = arrays["team_ed"].copy()
    team_ed[3, 0] = np.nan
    np.savez_compressed(case / "metrics.npz", **(arrays | {"team_ed": team_ed}))
    with pytest.raises(ReportError, match="NaN"):
        make_report(tmp_path / "bad")
    (case / "case.json").write_text("{}")
    with pytest.raises(ReportError, match="lacks name"):
        make_report(tmp_path / "bad")


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "scripts/report.py", *args], cwd=ROOT, capture_output=True, text=True)


def test_cli_success(full, tmp_path):
    root, _, _ = full
    run = run_cli(str(root), "--out", str(tmp_path / "cli"))
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == str(tmp_path / "cli" / "report.md") and run.stderr == ""
    assert len(list((tmp_path / "cli").glob("fig*.png"))) == 6


@pytest.mark.parametrize("kind", ["missing", "empty"])
def test_cli_bad_sweep_dir_exits_2(tmp_path, kind):
    sweep = tmp_path / kind
    if kind == "empty":
        sweep.mkdir()
    run = run_cli(str(sweep))
    assert run.returncode == 2
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: SWEEP_DIR") and str(sweep) in lines[0], run.stderr
    assert "Traceback" not in run.stderr


def test_report_imports_no_hydra():
    code = (
        "import sys, paltorch.report, paltorch.report.figures; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('hydra', 'omegaconf', 'torch')]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr


def test_learning_within_a_case_is_last_minus_first_rounds_paired(tmp_path):
    """The last 55 rounds minus the first 55, per replication, paired: exactly the designed epoch levels
    (110 rounds: the two windows are the two epochs), with scipy's t, p and interval; a case too
    short for two windows says so."""
    from scipy import stats

    from tests.report.sweep import epoch_truth

    write_case(tmp_path / "s", "static", "commander", "TS", -0.3, -0.2)
    write_case(tmp_path / "s", "static", "commander", "FN", -0.25, -0.25, rounds=100, epoch_rounds=50,
               folder="short-but-two")  # fmt: skip
    write_case(tmp_path / "s", "static", "driver", "TS", -0.3, -0.2, rounds=80, folder="too-short")
    md = make_report(tmp_path / "s").read_text()
    doc = json.loads((tmp_path / "s" / "report.json").read_text())
    rows = {Path(r["path"]).name: r["learning"] for r in doc["cases"]}
    truth = epoch_truth(-0.3, -0.2, 4, 2)  # [P, 2]
    want = stats.ttest_rel(truth[:, 1], truth[:, 0])
    got = rows["static-C_TS-D_none-G_none"]
    assert got["first"] == pytest.approx(-0.3, abs=1e-12) and got["last"] == pytest.approx(-0.2, abs=1e-12)
    assert got["test"]["t"] == pytest.approx(want.statistic, rel=1e-9)
    assert got["test"]["p"] == pytest.approx(want.pvalue, rel=1e-9)
    assert got["test"]["ci_low"] == pytest.approx(want.confidence_interval().low, rel=1e-9)
    assert rows["short-but-two"]["rounds"] == 50 and rows["short-but-two"]["test"] is not None  # its own epoch length
    assert rows["too-short"]["test"] is None and rows["too-short"]["reason"] == "fewer than 110 rounds"
    assert "## Learning within each case" in md and "Holm-adjusted over the 3 cases" in md
