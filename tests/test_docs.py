"""The README and the docs site: short README with the two commands, dates instead of work stages,
and the site builds in strict mode (real mkdocs + mkdocstrings; skipped where the docs extra is absent)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README_MAX_LINES = 220


def test_the_readme_is_short_and_holds_the_two_commands():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= README_MAX_LINES
    assert 'pip install -e ".[dev]" && python scripts/train.py' in text and "python -m pytest" in text


def tracked_files() -> list[Path]:
    out = subprocess.run(["git", "ls-files"], capture_output=True, text=True, cwd=ROOT)
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.stdout.splitlines() if not p.startswith("tests/data/")]


def test_no_file_dates_a_figure_by_a_stage_of_the_work():
    stage = re.compile(r"\bsessions? [0-9]+", re.IGNORECASE)
    hits = []
    for path in tracked_files():
        if path.suffix in (".md", ".py", ".yaml", ".toml", ".json", ".txt", ".csv") and path.is_file():
            hits += [f"{path.relative_to(ROOT)}:{i}" for i, line in enumerate(path.read_text().splitlines(), 1)
                     if stage.search(line)]  # fmt: skip
    assert not hits, hits


@pytest.mark.skipif(shutil.which("mkdocs") is None and not Path(sys.executable).with_name("mkdocs").exists(),
                    reason="the docs extra is not installed (pip install -e '.[docs]')")  # fmt: skip
def test_the_docs_site_builds_in_strict_mode(tmp_path):
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT, env={"NO_MKDOCS_2_WARNING": "1", "PATH": ""})  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    assert (tmp_path / "reference" / "pal" / "index.html").read_text().count("PersonalityReward") > 3
    assert (tmp_path / "agent-models" / "index.html").is_file()
