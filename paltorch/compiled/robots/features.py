"""The robots' feature vectors for one range of battles; twin of ``paltorch.robots.features``.

``features_range`` writes ``out [B, N, F]`` float32 in the order of ``feature_names``, expression
by expression as the torch function computes it in float64 before its cast to float32. ``sin`` /
``cos`` are the C library's (``math``) where torch uses SLEEF: they differ in the last float64 bit
for about 0.2 % of arguments, which the cast to float32 almost always hides
(``tests/compiled/robots/test_features.py`` compares both on played turns). The function takes
the arrays it reads, not the layout's namedtuples (``compiled/robots/perception.py`` says why).
"""

from __future__ import annotations

import math

from paltorch.arena.constants import INITIAL_GUN_HEAT, MAX_VELOCITY
from paltorch.compiled.arena.jit import jit, jit_nogil, over_battles
from paltorch.robots.features import AGE_SCALE, ENERGY_SCALE, MAX_DAMAGE, SELF_FEATURES, TRACK_FEATURES

_SELF = len(SELF_FEATURES)  # 16
_TRACK = len(TRACK_FEATURES)  # 9


@jit
def _age(now: int, then: int) -> float:
    """Turns since ``then`` / AGE_SCALE, clipped to [0, 1] (``features._age``)."""
    a = float(now - then) / AGE_SCALE
    return min(max(a, 0.0), 1.0)


@jit_nogil
def features_range(x, y, heading, gun_heading, radar_heading, velocity, energy, gun_heat, time, known, px, py,
                   pheading, pvelocity, penergy, seen_time, last_damage, last_shooter, urgent_time, urgent_attacker,
                   normal_time, named_target, named_time, width: float, height: float, out, lo: int,
                   hi: int) -> None:  # fmt: skip
    """``out[b]`` for battles ``lo..hi-1``: arena arrays ``[B, N]`` (``time [B]``), perception arrays
    ``[B, N, N]`` / ``[B, N]`` (``p*``: a track's fields), the field's size in px."""
    n = x.shape[1]
    r = n // 2
    diagonal = math.hypot(width, height)
    for b in range(lo, hi):
        t = time[b]
        for i in range(n):
            row = out[b, i]
            row[0] = x[b, i] / width
            row[1] = (width - x[b, i]) / width
            row[2] = y[b, i] / height
            row[3] = (height - y[b, i]) / height
            row[4] = math.sin(heading[b, i])
            row[5] = math.cos(heading[b, i])
            row[6] = velocity[b, i] / MAX_VELOCITY
            row[7] = energy[b, i] / ENERGY_SCALE
            row[8] = gun_heat[b, i] / INITIAL_GUN_HEAT
            row[9] = math.sin(gun_heading[b, i])
            row[10] = math.cos(gun_heading[b, i])
            row[11] = math.sin(radar_heading[b, i])
            row[12] = math.cos(radar_heading[b, i])
            row[13] = last_damage[b, i] / MAX_DAMAGE
            row[14] = _age(t, urgent_time[b, i])
            row[15] = _age(t, normal_time[b, i])
            team = i // r
            first_enemy = (1 - team) * r  # enemies of team 0 are robots r..2r-1, of team 1 robots 0..r-1
            for e in range(r):
                row[_SELF + e] = 1.0 if last_shooter[b, i] == first_enemy + e else 0.0
                row[_SELF + r + e] = 1.0 if urgent_attacker[b, i] == first_enemy + e else 0.0
            base = _SELF + 2 * r
            slot = 0
            for pass_ in range(2):  # teammates (without i), then enemies, each in slot order
                for j in range(n):
                    mate = j // r == team
                    if (pass_ == 0 and (not mate or j == i)) or (pass_ == 1 and mate):
                        continue
                    k = base + slot * _TRACK
                    slot += 1
                    if known[b, i, j]:
                        dx = px[b, i, j] - x[b, i]
                        dy = py[b, i, j] - y[b, i]
                        row[k] = 1.0
                        row[k + 1] = dx / width
                        row[k + 2] = dy / height
                        row[k + 3] = math.sqrt(dx * dx + dy * dy) / diagonal
                        row[k + 4] = penergy[b, i, j] / ENERGY_SCALE
                        row[k + 5] = math.sin(pheading[b, i, j])
                        row[k + 6] = math.cos(pheading[b, i, j])
                        row[k + 7] = pvelocity[b, i, j] / MAX_VELOCITY
                        row[k + 8] = _age(t, seen_time[b, i, j])
                    else:
                        for f in range(_TRACK - 1):
                            row[k + f] = 0.0
                        row[k + _TRACK - 1] = 1.0
            base += (n - 1) * _TRACK
            slot = 0
            for j in range(n):  # teammates' messages
                if j // r != team or j == i:
                    continue
                k = base + slot * (r + 1)
                slot += 1
                target = named_target[b, i, j]
                for e in range(r):
                    row[k + e] = 1.0 if target == first_enemy + e else 0.0
                row[k + r] = _age(t, named_time[b, i, j]) if target >= 0 else 1.0


def features_of(c, width: float, height: float, out) -> None:
    """``out [B, N, F]`` float32 of a ``CompiledBattles`` ``c`` after its last turn (threads over battles)."""
    st, per = c.st, c.per
    over_battles(features_range, st.x.shape[0], st.x, st.y, st.heading, st.gun_heading, st.radar_heading,
                 st.velocity, st.energy, st.gun_heat, st.time, per.known, per.x, per.y, per.heading, per.velocity,
                 per.energy, per.seen_time, per.last_damage, per.last_shooter, per.urgent_time, per.urgent_attacker,
                 per.normal_time, per.named_target, per.named_time, float(width), float(height), out)  # fmt: skip
