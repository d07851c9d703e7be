"""compare_sweeps and scripts/compare_sweeps.py on synthetic sweeps whose truth is known (tests/report/sweep.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from paltorch.report import ReportError, ReportWarning
from paltorch.report.compare import compare_sweeps
from tests.report.sweep import DESIGN, epoch_truth, write_case, write_paper_sweep

ROOT = Path(__file__).resolve().parents[2]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
# The variation: Study I commanders all at FN's level (so "FN best, TS worst" fails), the rest unchanged.
FLAT = DESIGN | {("I", "commander"): dict.fromkeys(("TS", "TN", "FS", "FN"), DESIGN[("I", "commander")]["FN"])}


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    first = write_paper_sweep(root / "paper")
    second = write_paper_sweep(root / "flat", design=FLAT)
    md = compare_sweeps(first, second, ("paper", "flat"), root / "out")
    return root / "out", md.read_text(), json.loads((root / "out" / "comparison.json").read_text())


def test_cases_pair_up_in_table6_order_with_the_designed_differences(compared):
    _, _, doc = compared
    assert [row["table6_case"] for row in doc["cases"]] == list(range(1, 25))
    assert doc["only_first"] == doc["only_second"] == []
    for row in doc["cases"]:
        study = row["study"]
        role = next(r for r in ("commander", "driver", "gunner") if f"{r[0].upper()}_none" not in row["name"])
        personality = row["name"].split(f"{role[0].upper()}_")[1].split("-")[0]
        (_, last_a), (_, last_b) = DESIGN[(study, role)][personality], FLAT[(study, role)][personality]
        truth = epoch_truth(0.0, last_a, 4, 2, shift=row["table6_case"])[:, -1]  # [P] replication values
        assert row["first"]["team_ed_last"] == pytest.approx(truth.mean(), abs=1e-12)
        assert row["difference"] == pytest.approx(last_b - last_a, abs=1e-12)
        assert row["first"]["replications"] == row["second"]["replications"] == 4
        if last_a == last_b:
            assert row["welch"]["t"] == pytest.approx(0.0, abs=1e-9) and row["welch"]["p_two_sided"] > 0.99
    ts = next(row for row in doc["cases"] if row["table6_case"] == 1)  # Study I commander TS: -0.28 -> -0.20
    assert ts["difference"] == pytest.approx(0.08, abs=1e-12) and ts["welch"]["p_two_sided"] < 1e-3
    assert ts["welch"]["t"] > 0  # the second sweep is higher


def test_verdicts_side_by_side(compared):
    _, md, doc = compared
    verdicts = {f["key"]: f["verdicts"] for f in doc["findings"]}
    assert verdicts["fig6"] == ["supports", "does not support"]
    assert verdicts["fig4"] == verdicts["fig5"] == ["supports", "supports"]
    assert verdicts["fig9"] == ["does not support", "does not support"]
    assert set(verdicts) == {"fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "studyI", "studyII"}
    assert all(len(f["magnitude"]) == 2 for f in doc["findings"] if f["key"].startswith("fig"))
    assert (
        "| fig6 | FN best, TS much worse, FS and TN close to FN and to each other | supports | does not support |" in md
    )
    assert "| static-C_TS-D_none-G_none | 1 | -0.2800 ± 0.0065 | -0.2000 ± 0.0065 | +0.0800 |" in md


def test_figures_overlay_both_sweeps(compared):
    out, md, doc = compared
    for k in range(4, 10):
        name = doc["figures"][f"fig{k}"]
        assert name == f"compare_fig{k}.png" and (out / name).read_bytes().startswith(PNG_MAGIC)
        assert f"]({name})" in md


def test_partial_overlap_lists_the_rest(tmp_path):
    first = write_paper_sweep(tmp_path / "a", cases=[1, 2, 3, 4, 5])
    second = write_paper_sweep(tmp_path / "b", cases=[1, 2, 3, 4, 13])
    compare_sweeps(first, second, ("a", "b"), tmp_path / "out")
    doc = json.loads((tmp_path / "out" / "comparison.json").read_text())
    assert [row["table6_case"] for row in doc["cases"]] == [1, 2, 3, 4]
    assert doc["only_first"] == ["static-C_none-D_none-G_TS"] and doc["only_second"] == ["learning-C_TS-D_none-G_none"]
    assert doc["figures"]["fig6"] == "compare_fig6.png" and doc["figures"]["fig5"] is None
    assert "Only in a: static-C_none-D_none-G_TS." in (tmp_path / "out" / "comparison.md").read_text()


def test_no_whole_epoch_gives_no_test(tmp_path):
    first = tmp_path / "a"
    write_case(first, "static", "commander", "FN", -0.2, -0.2, rounds=30)  # epoch 55: none whole
    write_case(tmp_path / "b", "static", "commander", "FN", -0.2, -0.2)
    compare_sweeps(first, tmp_path / "b", ("a", "b"), tmp_path / "out")
    row = json.loads((tmp_path / "out" / "comparison.json").read_text())["cases"][0]
    assert row["difference"] is None and row["welch"] is None and row["first"]["team_ed_last"] is None


def test_first_rounds_of_a_long_run_against_a_short_one(tmp_path):
    """A 55-round sweep against the first 55 rounds of a 110-round one: each case's last epoch is
    the long run's first (write_case's truth), and the difference is the designed one."""
    long = write_paper_sweep(tmp_path / "long", cases=[1, 2, 3, 4])
    short = write_paper_sweep(tmp_path / "short", cases=[1, 2, 3, 4], design=FLAT, rounds=55)
    md = compare_sweeps(long, short, ("long", "short"), tmp_path / "out", rounds=55).read_text()
    doc = json.loads((tmp_path / "out" / "comparison.json").read_text())
    assert doc["rounds"] == 55 and "Only the first 55 rounds of every case are compared." in md
    for row in doc["cases"]:
        personality = row["name"].split("C_")[1].split("-")[0]
        first, _ = DESIGN[("I", "commander")][personality]
        truth = epoch_truth(first, 0.0, 4, 2, shift=row["table6_case"])[:, 0]  # [P] the long run's epoch 1
        assert row["first"]["team_ed_last"] == pytest.approx(truth.mean(), abs=1e-12)
        assert row["first"]["rounds"] == row["second"]["rounds"] == 55 and row["first"]["epochs"] == 1
    for bad, most in ((0, 110), (56, 55), (1.5, 110), (True, 110)):  # the first sweep is checked first
        with pytest.raises(ReportError, match=rf"rounds must be an integer in \[1, {most}\] for case folder"):
            compare_sweeps(long, short, ("long", "short"), tmp_path / "out", rounds=bad)


def test_bad_input(tmp_path):
    a = write_paper_sweep(tmp_path / "a", cases=[1])
    b = write_paper_sweep(tmp_path / "b", cases=[2])
    with pytest.raises(ReportError, match="no case in common"):
        compare_sweeps(a, b, ("a", "b"), tmp_path / "out")
    with pytest.raises(ReportError, match="two distinct non-empty names"):
        compare_sweeps(a, a, ("x", "x"), tmp_path / "out")
    with pytest.raises(ReportError, match="two distinct non-empty names"):
        compare_sweeps(a, a, ("x",), tmp_path / "out")
    with pytest.raises(ReportError, match="not an existing folder"):
        compare_sweeps(tmp_path / "missing", a, ("x", "y"), tmp_path / "out")
    write_case(tmp_path / "dup" / "one", "static", "commander", "TS", -0.3, -0.3)
    write_case(tmp_path / "dup" / "two", "static", "commander", "TS", -0.1, -0.1)
    with pytest.warns(ReportWarning, match="repeats") as caught:
        compare_sweeps(a, tmp_path / "dup", ("a", "dup"), tmp_path / "out")
    assert any("repeats case 'static-C_TS-D_none-G_none'" in str(w.message) for w in caught)
    row = json.loads((tmp_path / "out" / "comparison.json").read_text())["cases"][0]
    assert row["second"]["team_ed_last"] == pytest.approx(-0.3, abs=0.01)  # the first folder by path


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "scripts/compare_sweeps.py", *args], cwd=ROOT, capture_output=True, text=True
    )


@pytest.mark.slow
def test_cli(tmp_path):
    a = write_paper_sweep(tmp_path / "a", cases=[1, 2, 3, 4])
    b = write_paper_sweep(tmp_path / "b", cases=[1, 2, 3, 4], design=FLAT)
    ok = run_cli(str(a), str(b), "--labels", "paper,flat")
    assert ok.returncode == 0, ok.stderr
    assert Path(ok.stdout.strip()) == b / "comparison.md" and (b / "compare_fig6.png").is_file()
    assert np.isfinite(json.loads((b / "comparison.json").read_text())["cases"][0]["difference"])
    for args, message in (
        ((str(a), str(tmp_path / "nope")), "not an existing folder"),
        ((str(a), str(b), "--labels", "one"), "two distinct non-empty names"),
        ((str(a), str(b), "--labels", "x,x"), "two distinct non-empty names"),
        ((str(a), str(b), "--rounds", "0"), "rounds must be an integer in [1, 110]"),
    ):
        bad = run_cli(*args)
        assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and message in bad.stderr, bad.stderr
