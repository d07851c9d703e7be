"""The report of any cases (paltorch.report.factors): one-way ANOVA per factor, Welch against a baseline,
the curves figure; on a synthetic paper sweep (known truth) and on a real run of mixed teams."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from paltorch.report import ReportError, make_report
from tests.report.sweep import write_paper_sweep

ROOT = Path(__file__).resolve().parents[2]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    root = write_paper_sweep(tmp_path_factory.mktemp("sweep"))
    make_report(root, baseline="static-C_TS-D_none-G_none")
    return root, json.loads((root / "report.json").read_text())


def test_one_factor_groups_hold_the_rest(paper):
    """The commander cases of Study I differ in the commander alone: their ANOVA is Figure 6's."""
    _, doc = paper
    f = doc["factors"]
    assert f["varying"] == ["opponent", "commander", "driver", "gunner"]
    groups = [g for g in f["groups"] if g["factor"] == "commander" and g["held"]["opponent"] == "static"]
    group = next(g for g in groups if g["held"]["driver"] == "none" and g["held"]["gunner"] == "none")
    assert sorted(level["value"] for level in group["levels"]) == ["FN", "FS", "TN", "TS"]
    assert group["anova"] == doc["groups"]["fig6"]["anova"]
    # opponent static vs learning with every personality held: 12 groups of two
    assert sum(g["factor"] == "opponent" for g in f["groups"]) == 12


def test_welch_against_the_baseline_is_scipys(paper):
    root, doc = paper
    b = doc["factors"]["baseline"]
    assert b["case"] == "static-C_TS-D_none-G_none" and len(b["tests"]) == 23
    row = next(r for r in b["tests"] if r["case"] == "static-C_FN-D_none-G_none")
    members = doc["groups"]["fig6"]["members"]
    want = stats.ttest_ind(members["FN"]["last_epoch"], members["TS"]["last_epoch"], equal_var=False)
    assert row["welch"]["t"] == pytest.approx(want.statistic, rel=1e-12)
    assert row["welch"]["p_two_sided"] == pytest.approx(want.pvalue, rel=1e-12)
    ci = want.confidence_interval(0.95)
    assert (row["welch"]["ci_low"], row["welch"]["ci_high"]) == pytest.approx((ci.low, ci.high), rel=1e-12)
    p = sorted(r["welch"]["p_two_sided"] for r in b["tests"])  # Holm over the 23 comparisons: the smallest times 23
    assert min(r["p_holm"] for r in b["tests"]) == pytest.approx(min(1.0, 23 * p[0]), rel=1e-12)
    text = (root / "report.md").read_text()
    assert "p (Holm)" in text and "95% CI" in text
    assert "## One factor at a time" in text and "## Against the baseline" in text
    assert (root / "curves.png").read_bytes()[:8] == PNG_MAGIC and "## Figures 4-9" in text


def test_a_bad_baseline_is_one_line(paper, tmp_path):
    root, _ = paper
    with pytest.raises(ReportError, match=r"--baseline 'nope' is not a case of the sweep; its cases: learning-C_FN"):
        make_report(root, tmp_path, baseline="nope")
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), str(root), "--out", str(tmp_path),
                          "--baseline", "nope"], capture_output=True, text=True, cwd=ROOT)  # fmt: skip
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1


def test_the_report_of_a_run_of_mixed_teams(tmp_path):
    """``experiment=leader_fn`` (the leader's commander FN, the rest varied) run for real, then reported."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    from paltorch.config_store import register_configs
    from paltorch.training import run

    register_configs(ROOT / "conf")
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["experiment=leader_fn", "debug=fast", f"out_dir={tmp_path / 'run'}",
                                           "logger.tensorboard=false"])  # fmt: skip
    run(OmegaConf.to_object(cfg))
    md = make_report(tmp_path / "run", tmp_path / "report", baseline="static-C_none-D_none-G_none")
    doc = json.loads((tmp_path / "report" / "report.json").read_text())
    f = doc["factors"]
    assert f["varying"] == ["commander"] and len(f["groups"]) == 1
    levels = {level["value"] for level in f["groups"][0]["levels"]}
    assert levels == {"none", "FN", "FN.nonex4", "FN.TSx4", "FN.TNx4", "FN.FSx4"}
    assert f["groups"][0]["anova"]["df_between"] == 5 and len(f["baseline"]["tests"]) == 5
    rows = {r["name"]: r for r in doc["cases"]}
    assert rows["static-C_FN.TSx4-D_none-G_none"]["commander"] == "FN.TSx4"
    assert np.isfinite(rows["static-C_FN.TSx4-D_none-G_none"]["team_ed_last"])
    assert "FN.TSx4" in md.read_text()
