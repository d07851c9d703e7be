"""Agent models as data (paltorch.pal.models): specs, labels, per-robot Eq. 3 factors, tallies, errors."""

from __future__ import annotations

import pytest
import torch

from paltorch.config import CaseSettings
from paltorch.pal.models import (
    ModelError,
    check_catalog,
    check_tallies,
    paper_catalog,
    resolve_spec,
    role_spec,
    spec_label,
)
from paltorch.pal.personality import PERSONALITIES, TALLIES, reward_factors
from paltorch.pal.transforms import PersonalityReward

CATALOG = paper_catalog()


@pytest.mark.parametrize(
    ("spec", "label"),
    [
        ("FN", "FN"),
        ([0, 1.5, 0, 1], "A0_1.5_0_1"),
        (["FN", "TS", "TS", "TS", "TS"], "FN.TSx4"),
        (["TS", "FN", "TS", "TS", "FN"], "TS.FN.TSx2.FN"),
        (["FN"] * 5, "FN"),  # a uniform list is the personality itself: the same name, the same battles
        (["FN", [0.25, 0, 0, 1], "none", "none", "none"], "FN.A0.25_0_0_1.nonex3"),
    ],
)
def test_labels(spec, label):
    assert spec_label(spec) == label


def test_resolve_gives_one_vector_per_robot():
    assert resolve_spec("k", "TS", 5) == ((1.0, 0.0, 1.0, 0.0),) * 5
    assert resolve_spec("k", [0, 1.5, 0, 1], 3) == ((0.0, 1.5, 0.0, 1.0),) * 3
    got = resolve_spec("k", ["FN", [0, 2, 0, 0], "none"], 3)
    assert got == ((0.0, 1.0, 0.0, 1.0), (0.0, 2.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0))


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("XY", r"^k must be a personality \(none, TS, TN, FS, FN\), a vector .* got 'XY'$"),
        ([0, 1, 0], r"^k must be a vector of 4 numbers \(A_S, A_N, A_T, A_F\), got \[0, 1, 0\]$"),
        ([0, -1, 0, 1], r"^k must have entries >= 0 \(A_S, A_N, A_T, A_F\), got \[0, -1, 0, 1\]$"),
        (["FN", "TS"], r"^k must list one personality per robot of the team \(5\), got 2: \['FN', 'TS'\]$"),
        (["FN", "TS", "XY", "TS", "TS"], r"^k\[2\] must be a personality"),
        (["FN", [0, 1], "TS", "TS", "TS"], r"^k\[1\] must be a vector of 4 numbers"),
        ([["FN"]] * 5, r"^k\[0\] must be a personality"),
        ({"A": 1}, r"^k must be a personality"),
    ],
)
def test_bad_specs_are_one_line_errors(spec, message):
    with pytest.raises(ModelError, match=message):
        resolve_spec("k", spec, 5, CATALOG)


def test_catalog_and_role_nodes():
    catalog = check_catalog("personalities", {**CATALOG, "mine": [0, 0.5, 0, 2]})
    assert resolve_spec("k", "mine", 2, catalog) == ((0.0, 0.5, 0.0, 2.0),) * 2
    with pytest.raises(ModelError, match=r"personalities: a personality name must be a word"):
        check_catalog("personalities", {"my-one": [0, 0, 0, 0]})
    # a role node: robots win; A is labelled by the name only when it is that name's vector
    assert role_spec("FN", [0, 1, 0, 1], None, catalog) == "FN"
    assert role_spec("FN", [0, 1.5, 0, 1], None, catalog) == [0, 1.5, 0, 1]
    assert role_spec("none", [0, 1.5, 0, 1], None, catalog) == [0, 1.5, 0, 1]
    assert role_spec("FN", [0, 1, 0, 1], ["FN", "TS"], catalog) == ["FN", "TS"]
    assert role_spec("TS", None, None, catalog) == "TS"


def test_tallies_are_checked():
    assert check_tallies("tallies", TALLIES)["driver"][3] == (0.0, 2.0, 1.0, 1.0)
    bad = {**TALLIES, "driver": TALLIES["driver"][:4]}
    with pytest.raises(ModelError, match=r"^tallies.driver must be 5 rows \(one per action\) of 4 numbers"):
        check_tallies("tallies", bad)
    with pytest.raises(ModelError, match=r"^tallies.gunner must have entries >= 0"):
        check_tallies("tallies", {**TALLIES, "gunner": [[1, 0, 0, 1]] * 3 + [[0, -1, 1, 0]]})
    with pytest.raises(ModelError, match=r"^tallies must have the roles"):
        check_tallies("tallies", {"commander": TALLIES["commander"]})


def test_factors_per_robot_team_and_tallies():
    """``[B, T, R, A]``: a mixed team, a non-integer vector, an opponent's personality, custom tallies."""
    pers = {
        "commander": [[["FN", "TS", "TS"], "TS"]],
        "driver": [[[0, 1.5, 0, 1], "none"]],
        "gunner": [["none", "none"]],
    }
    f = reward_factors(pers, robots_per_team=3)
    assert f["commander"].shape == (1, 2, 3, 4) and f["driver"].shape == (1, 2, 3, 5)
    assert f["commander"][0, 0, 0].tolist() == [3, 1, 1, 3]  # FN on Table 3
    assert f["commander"][0, 0, 1:].tolist() == [[1, 3, 3, 1]] * 2  # TS
    assert f["commander"][0, 1].tolist() == [[1, 3, 3, 1]] * 3  # the opponent's TS
    # driver A = (0, 1.5, 0, 1) on Table 5's rows (S, N, T, F)
    assert f["driver"][0, 0, 0].tolist() == [2.0, 2.5, 2.5, 5.0, 2.0] and f["driver"][0, 1].eq(1).all()
    custom = {**TALLIES, "commander": [[0, 0, 0, 2], [0, 0, 0, 0], [1, 0, 0, 0], [0, 0.5, 0, 0]]}
    g = reward_factors(pers, robots_per_team=3, tallies=custom)
    assert g["commander"][0, 0, 0].tolist() == [3.0, 1.0, 1.0, 1.5]  # FN = (0, 1, 0, 1) on the custom rows
    assert torch.equal(g["driver"], f["driver"])


def test_transform_applies_each_robots_factor():
    t = PersonalityReward({"commander": [[["FN", "none", "TS"], "none"]], "driver": [["none"] * 2], "gunner": [["none"] * 2]},
                          robots_per_team=3)  # fmt: skip
    f = t.factor("commander", torch.zeros(1, 2, 3, dtype=torch.int64))  # action 0 of every agent
    assert f.tolist() == [[[3.0, 1.0, 1.0], [1.0, 1.0, 1.0]]]


def test_case_names():
    assert CaseSettings("static", "FN").name == "static-C_FN-D_none-G_none"  # the paper's names stay
    assert CaseSettings("static", ["FN"] * 5).name == CaseSettings("static", "FN").name
    mixed = CaseSettings("learning", ["FN", "TS", "TS", "TS", "TS"], "TN", opponent_commander="TS")
    assert mixed.name == "learning-C_FN.TSx4-D_TN-G_none-vs-C_TS-D_none-G_none"
    assert mixed.table6_case is None and mixed.varied_role is None
    assert CaseSettings("learning", gunner="FN").table6_case == 20
    long = CaseSettings("static", *([[0.123456789, 0.2, 0.3, 0.4], "FN", "TS", "TN", "FS"],) * 3)
    assert len(long.name) <= 30 and long.name.startswith("static-")
    assert PERSONALITIES["FN"] == (0, 1, 0, 1)
