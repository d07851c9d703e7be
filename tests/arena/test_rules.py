"""Golden values of each rule formula (robocode.Rules, RobotPeer; spec §4-§11)."""

from __future__ import annotations

import math

import pytest
import torch

from paltorch.arena.angles import normal_absolute_angle, normal_near_absolute_angle, normal_relative_angle
from paltorch.arena.rules import bullets, collisions, energy, movement
from paltorch.arena.state import bullet_slots_needed

T = lambda *v: torch.tensor(v, dtype=torch.float64)  # noqa: E731


def test_bullet_formulas():
    p = T(0.1, 0.5, 1.0, 2.0, 3.0)
    assert bullets.bullet_damage(p).tolist() == pytest.approx([0.4, 2.0, 4.0, 10.0, 16.0])
    assert bullets.bullet_speed(p).tolist() == pytest.approx([19.7, 18.5, 17.0, 14.0, 11.0])
    assert bullets.bullet_speed(T(0.05, 5.0)).tolist() == pytest.approx([19.7, 11.0])  # clamped again
    assert bullets.gun_heat(p).tolist() == pytest.approx([1.02, 1.1, 1.2, 1.4, 1.6])
    assert bullets.bullet_hit_bonus(p).tolist() == pytest.approx([0.3, 1.5, 3.0, 6.0, 9.0])
    # min(energy, clamp(p)) with the energy clamp last [T:n]
    assert bullets.fire_power(T(0.1, 5.0, 0.01), T(0.05, 100, 100)).tolist() == pytest.approx([0.05, 3.0, 0.1])


def test_gun_cooling_reaches_zero_one_turn_late():
    """After a power-1 shot: 1.1, 1.0, ..., 0.1, 2.78e-17, 0 (spec §6.3, [T:e t=56..59])."""
    heat = torch.tensor(1.2, dtype=torch.float64)
    seq = []
    for _ in range(13):
        heat = bullets.cool_guns(heat, torch.tensor(0.1, dtype=torch.float64))
        seq.append(float(heat))
    assert 0 < seq[-2] < 1e-16 and seq[-1] == 0.0


def test_wall_damage_and_turn_rate():
    assert collisions.wall_hit_damage(T(0, 1, 2, 4, 6, 8, -8)).tolist() == [0, 0, 0, 1, 2, 3, 3]
    deg = movement.turn_rate(T(0, 2, 4, 6, 8), T(*[math.radians(10)] * 5)) / (math.pi / 180)
    assert deg.tolist() == pytest.approx([10, 8.5, 7, 5.5, 4])
    assert float(movement.turn_rate(T(0), T(math.radians(3))[0]) / (math.pi / 180)) == pytest.approx(3)


def _velocities(v0: float, distance: float, turns: int, vmax: float = 8.0) -> list[float]:
    v, d, out = T(v0), T(distance), []
    for _ in range(turns):
        v = movement.new_velocity(v, d, T(vmax))
        d = d - v
        out.append(float(v))
    return out


def test_velocity_sequences():
    """[T:a]: accelerate 1/turn, brake 2/turn, stop exactly on the distance."""
    assert _velocities(0, 200, 31)[:8] == [1, 2, 3, 4, 5, 6, 7, 8]
    assert _velocities(0, 200, 31)[-4:] == [6, 4, 2, 0]
    assert sum(_velocities(0, 200, 31)) == 200
    assert _velocities(0, 3.5, 3) == [1, 2, 0.5]
    assert _velocities(8, -math.inf, 6) == [6, 4, 2, 0, -1, -2]  # reversal: ..., -0.0, -1
    assert _velocities(1, -100, 1) == [-0.5]
    assert _velocities(8, math.inf, 3, vmax=2.5) == [6, 4, 2.5]


def test_speed_for_distance_and_stop_distance():
    assert movement.speed_for_distance(T(0, 1, 2, 6, 12, math.inf)).tolist() == pytest.approx([0, 1, 2, 4, 6, 8])
    assert movement.distance_to_stop(T(0, 2, 8, -8, 2.5)).tolist() == [0, 0, 12, 12, 0.5]


def test_angle_normalisations():
    assert float(normal_absolute_angle(T(-1e-18))) == 2 * math.pi  # exactly 2 pi (spec §2.3)
    assert float(normal_absolute_angle(T(-math.pi / 2))) == pytest.approx(1.5 * math.pi)
    assert normal_relative_angle(T(math.pi, -math.pi, 3 * math.pi / 2)).tolist() == pytest.approx(
        [-math.pi, -math.pi, -math.pi / 2]
    )
    near = normal_near_absolute_angle(T(2 * math.pi - 1e-6, math.pi / 2 + 1e-6, 1.0))
    assert near.tolist() == [0.0, math.pi / 2, 1.0]


def test_energy_rules():
    e, zeroed = energy.clamp_disabled(T(0.005, 0.01, 5))
    assert e.tolist() == [0, 0.01, 5] and zeroed.tolist() == [True, False, False]
    left, reset = energy.account_activity(T(6.0, 3.0, 0.0), T(3.0, 21.0, 9.0))
    assert left.tolist() == pytest.approx([9.0, 4.0, 9.0]) and reset.tolist() == [False, True, False]
    e, killed, zeroed = energy.zap(T(0.0, 0.15, 50), torch.tensor([True, True, True]))
    assert e.tolist() == pytest.approx([0, 0, 49.9]) and killed.tolist() == [True, False, False]


def test_bullet_slot_bound():
    # 800 x 600, cooling 0.1: a power-3 bullet flies <= 92 turns, one shot per 16 turns at most
    assert 7 <= bullet_slots_needed(800, 600, 0.1) <= 10
    assert bullet_slots_needed(800, 600, 5.0) > bullet_slots_needed(800, 600, 0.1)
