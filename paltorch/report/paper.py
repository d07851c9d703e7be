"""What the paper claims, as constants: Figures 4-9, the two study notes and the 24 cases of Table 6.

Copied from shared/paper/pal2014.yaml (`figures`, `cases`) so the report never reads that file at
run time. The machine-checkable form of each finding (``claim``, ``close_pairs``) is our reading of
the paper's sentence, not the paper's own words.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

ALPHA = 0.05  # significance level of every test in the report
PERSONALITIES = ("TS", "TN", "FS", "FN")  # one curve per personality in Figures 4-9
ROLES = ("commander", "driver", "gunner")
STUDY_OPPONENT = {"I": "static", "II": "learning"}  # Study I: static opponent, Study II: learning
Claim = Literal["no_difference", "fn_best_ts_worst"]


@dataclass(frozen=True)
class FigureSpec:
    """One of Figures 4-9: team-0 ED per epoch vs round, one curve per personality of ``role``."""

    key: str  # "fig4" ... "fig9", also the PNG's file stem
    number: int
    study: str  # "I" or "II"
    role: str  # the role whose personality varies
    y_axis: tuple[float, float]  # the paper's y range, energy/turn
    finding: str  # the paper's sentence, verbatim from the yaml
    claim: Claim  # the main claim, as a test
    close_pairs: tuple[tuple[str, str], ...] = ()  # partial claims "X and Y are close"


# pal2014.yaml figures: fig4 ... fig9
FIGURES = (
    FigureSpec("fig4", 4, "I", "driver", (-0.32, -0.18), "no difference between personalities", "no_difference"),
    FigureSpec("fig5", 5, "I", "gunner", (-0.32, -0.18), "no difference between personalities", "no_difference"),
    FigureSpec(
        "fig6",
        6,
        "I",
        "commander",
        (-0.34, -0.16),
        "FN best, TS much worse, FS and TN close to FN and to each other",
        "fn_best_ts_worst",
        (("FS", "FN"), ("TN", "FN"), ("FS", "TN")),
    ),
    FigureSpec("fig7", 7, "II", "driver", (-0.14, -0.08), "no difference between personalities", "no_difference"),
    FigureSpec("fig8", 8, "II", "gunner", (-0.14, -0.08), "no difference between personalities", "no_difference"),
    FigureSpec(
        "fig9",
        9,
        "II",
        "commander",
        (-0.20, -0.08),
        "FN clearly best, TS worst, little variation between FS and TN",
        "fn_best_ts_worst",
        (("FS", "TN"),),
    ),
)

# pal2014.yaml figures.notes, and the sign of (last-epoch - first-epoch) mean ED each one predicts
STUDY_NOTES = {
    "I": ("Study I curves rise over the battle, approaching a plateau (the team learns).", "greater"),
    "II": (
        "Study II curves fall over the battle (inverted): both teams learn to fight, so survival times shrink; "
        "they flatten by the end.",
        "less",
    ),
}

# pal2014.yaml Tables 3-5: each role's actions (short names, in action order) and their tallies
# [S, N, T, F]; and each personality's A (A_S, A_N, A_T, A_F). Equal to paltorch.pal.personality's
# ACTION_NAMES, TALLIES and PERSONALITIES (tested), copied so that the report imports no torch.
ACTIONS = {
    "commander": ("attacker_of_teammate", "closest_enemy", "last_shooter", "teammates_target"),
    "driver": ("do_not_move", "advance", "retreat", "spread_out", "random"),
    "gunner": ("do_not_fire", "fire_at_target", "fire_at_group", "lead_target"),
}
TALLIES = {
    "commander": ((0, 1, 0, 1), (1, 0, 1, 0), (1, 0, 1, 0), (0, 1, 0, 1)),
    "driver": ((1, 0, 0, 1), (1, 1, 2, 0), (1, 1, 2, 0), (0, 2, 1, 1), (1, 0, 0, 1)),
    "gunner": ((1, 0, 0, 1), (1, 0, 0, 1), (0, 1, 1, 0), (0, 1, 1, 0)),
}
PREFERENCES = {"TS": (1, 0, 1, 0), "TN": (0, 1, 1, 0), "FS": (1, 0, 0, 1), "FN": (0, 1, 0, 1)}


def reward_factors(role: str, personality: str) -> tuple[int, ...]:
    """Eq. 3's factor ``1 + A . tally[a]`` of each action of ``role`` for ``personality`` (1 for none)."""
    a = PREFERENCES.get(personality, (0, 0, 0, 0))
    return tuple(1 + sum(x * y for x, y in zip(a, t, strict=True)) for t in TALLIES[role])


# pal2014.yaml cases (Table 6): case number -> (opponent, role, personality)
TABLE6 = {
    1 + 12 * s + 4 * r + p: (opponent, role, personality)
    for s, opponent in enumerate(("static", "learning"))
    for r, role in enumerate(("commander", "gunner", "driver"))
    for p, personality in enumerate(PERSONALITIES)
}


def table6_case(opponent: str, role: str, personality: str) -> int | None:
    """The Table 6 case number of (opponent, varied role, personality), or None if it is not one."""
    for case, key in TABLE6.items():
        if key == (opponent, role, personality):
            return case
    return None
