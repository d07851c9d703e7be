"""TensorBoard output of one case (DESIGN §6; torchrl-facts §7).

Steps are round numbers (1-based) on every tag, so per-round and per-epoch curves share an axis:

- ``ed/team``, ``ed/opponent``: mean team ED of the round over the replications;
- ``ed/epoch/{mean,lower,upper}`` and ``ed/epoch_opponent/...``: the epoch mean with one standard
  error either side, drawn as margin charts in the Custom Scalars tab;
- ``rounds/length``, ``rounds/win_rate`` per epoch; ``actions/<role>/<action>``: the share of
  each action among the PAL team's choices in the epoch;
- at the end: Q-table heatmaps (images), ``battle/replay`` (an animated GIF of one round played with
  the final tables, ``logger.battle_clip``) and the hparams of the case with its last-epoch ED.

A round is logged once every replication has played it. On resume the writer purges what was
logged after the checkpoint (``purge_step``), so the curves have no duplicates.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tensorboard.compat.proto.summary_pb2 import Summary
from torch import Tensor
from torch.utils.tensorboard import SummaryWriter

from paltorch.pal.personality import ACTION_NAMES, PERSONALITIES, ROLES

MARGIN_TAGS = {
    "PAL team ED per epoch (mean ± s.e.)": "ed/epoch",
    "opponent ED per epoch (mean ± s.e.)": "ed/epoch_opponent",
}


def mean_lower_upper(values: np.ndarray) -> tuple[float, float, float]:
    """Over replications: mean, mean - s.e., mean + s.e. (s.e. = std(ddof=1)/sqrt(n), 0 for n = 1)."""
    n = values.shape[0]
    m = float(values.mean())
    se = float(values.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
    return m, m - se, m + se


def _wait_past_event_files(log_dir: Path) -> None:
    """Waits (under a second) until the clock is past the second in the name of every event file of
    ``log_dir``. Readers take a folder's files in name order, and a name starts with the second of
    its creation, then the process id: a file made in the same second by a process with a smaller
    id (a resume of a killed run) would be read first, and its purge would apply to nothing."""
    stamps = [
        int(p.name.split(".")[3]) for p in log_dir.glob("events.out.tfevents.*") if p.name.split(".")[3].isdigit()
    ]
    while stamps and time.time() < max(stamps) + 1:
        time.sleep(0.02)


class CaseWriter:
    """Writes one case's curves as its battles finish rounds.

    Args:
        log_dir: the case folder. epoch_rounds: rounds per epoch. logged_rounds: rounds already
            logged (from a checkpoint; later events are purged). resumed: the run continues from a
            checkpoint, so events after ``logged_rounds`` are purged even when it is 0 (a run killed
            after logging rounds, before a checkpoint that counted them).
    """

    def __init__(self, log_dir: Path, epoch_rounds: int, logged_rounds: int = 0, resumed: bool = False) -> None:
        self.epoch_rounds = epoch_rounds
        self.logged_rounds = logged_rounds
        purge = logged_rounds + 1 if (resumed or logged_rounds) else None
        if purge is not None:
            _wait_past_event_files(Path(log_dir))
        self.writer = SummaryWriter(str(log_dir), purge_step=purge)
        layout = {
            "PAL": {
                title: ["Margin", [f"{tag}/mean", f"{tag}/lower", f"{tag}/upper"]] for title, tag in MARGIN_TAGS.items()
            }
        }
        layout["PAL"]["team and opponent ED per round"] = ["Multiline", [r"ed/team", r"ed/opponent"]]
        self.writer.add_custom_scalars(layout)

    def log_rounds(self, team_ed: Tensor, decided_turn: Tensor, winner: Tensor, actions: dict[str, Tensor], done: int):
        """Logs the rounds that every replication has now played (up to ``done``).

        Args:
            team_ed: ``[reps, rounds, T]``; decided_turn, winner: ``[reps, rounds]``;
            actions: role -> ``[reps, rounds, T, A]`` choice counts; done: rounds played by all.
        """
        if done <= self.logged_rounds:
            return
        lo, hi = self.logged_rounds, done
        ed = team_ed[:, lo:hi].double().cpu().numpy()  # [reps, k, T]
        w = self.writer
        for i in range(hi - lo):
            step = lo + i + 1
            w.add_scalar("ed/team", float(ed[:, i, 0].mean()), step)
            w.add_scalar("ed/opponent", float(ed[:, i, 1].mean()), step)
        e = self.epoch_rounds
        for end in range((lo // e + 1) * e, hi + 1, e):  # epochs completed by this call
            sl = slice(end - e, end)
            for tag, col in (("ed/epoch", 0), ("ed/epoch_opponent", 1)):
                per_rep = team_ed[:, sl, col].double().mean(1).cpu().numpy()  # [reps]
                for name, value in zip(("mean", "lower", "upper"), mean_lower_upper(per_rep), strict=True):
                    w.add_scalar(f"{tag}/{name}", value, end)
            w.add_scalar("rounds/length", float(decided_turn[:, sl].double().mean()), end)
            w.add_scalar("rounds/win_rate", float((winner[:, sl] == 1).double().mean()), end)
            for role in ROLES:
                counts = actions[role][:, sl, 0].sum((0, 1)).double()  # [A] PAL team's choices
                share = counts / counts.sum().clamp(min=1)
                for name, value in zip(ACTION_NAMES[role], share.tolist(), strict=True):
                    w.add_scalar(f"actions/{role}/{name}", value, end)
        self.logged_rounds = done

    def log_scalars(self, values: dict[str, float], step: int) -> None:
        """Scalars by tag at ``step`` (a neural learner's ``reward/base/<role>``, ``reward/adjusted/<role>``)."""
        for tag, value in values.items():
            self.writer.add_scalar(tag, value, step)

    def log_qtables(self, tables: dict[str, Tensor], step: int) -> None:
        """Heatmaps of the PAL team's Q-tables (mean over replications and robots): ``[S, A]`` per role."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        for role in ROLES:
            q = tables[role][:, 0].double().mean((0, 1)).cpu().numpy()  # [S, A]
            fig, ax = plt.subplots(figsize=(4, 8))
            im = ax.imshow(q, aspect="auto", cmap="RdBu_r", vmin=-abs(q).max() or -1, vmax=abs(q).max() or 1)
            ax.set_xticks(range(q.shape[1]), ACTION_NAMES[role], rotation=60, ha="right", fontsize=7)
            ax.set_ylabel("state (Table 2 index)")
            ax.set_title(f"{role} Q (mean over replications, robots)", fontsize=8)
            fig.colorbar(im, ax=ax)
            fig.tight_layout()
            self.writer.add_figure(f"qtable/{role}", fig, step)
            plt.close(fig)

    def log_clip(self, frames: Sequence[np.ndarray], step: int, fps: float = 12.5, tag: str = "battle/replay") -> None:
        """An animated GIF of ``frames`` (``uint8 [H, W, 3]`` each) as an image summary under ``tag``.

        This is what ``SummaryWriter.add_video`` writes, built here from PIL's GIF bytes, so that no
        moviepy is needed (``add_video`` logs nothing without moviepy < 2: torchrl-facts section 7).
        TensorBoard's Images tab plays it.
        """
        from paltorch.render import gif_bytes

        h, w = np.asarray(frames[0]).shape[:2]
        image = Summary.Image(height=h, width=w, colorspace=3, encoded_image_string=gif_bytes(frames, fps))
        self.writer._get_file_writer().add_summary(Summary(value=[Summary.Value(tag=tag, image=image)]), step)

    def log_hparams(self, hparams: dict, metrics: dict[str, float]) -> None:
        """The case's hparams row (flat scalars or strings: the composition of both teams, the
        learner) with its final metrics. The roles and the opponent get the paper's values as their
        discrete domain where the row's value is one of them (a mixed team or a vector is free text)."""
        domains = {**{role: list(PERSONALITIES) for role in ROLES}, "opponent": ["static", "learning"]}
        self.writer.add_hparams(
            hparams,
            metrics,
            hparam_domain_discrete={k: v for k, v in domains.items() if hparams.get(k) in v},
            run_name=".",
        )

    def flush(self) -> None:
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()
