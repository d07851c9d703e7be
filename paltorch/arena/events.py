"""What happened in one turn, as tensors: the engine's events (spec §6-§14).

Robot programs and the env read these instead of Robocode's event queue. Index fields use -1
for "none". Every field is written once, here, with its shape.
"""

from __future__ import annotations

from dataclasses import dataclass

from torch import Tensor


@dataclass
class TurnEvents:
    """Events of one turn for B battles (``[B, N]`` robots, ``[B, K]`` bullet slots)."""

    # --- firing (spec §6.2) -----------------------------------------------------------------
    fired: Tensor  # [B, N] bool, a bullet left the gun
    fired_power: Tensor  # [B, N] its power (0 where none)
    fired_slot: Tensor  # [B, N] int64 bullet slot of the new bullet, -1
    bullet_overflow: Tensor  # [B, N] bool, a shot was lost because all of the robot's slots were busy
    # --- bullets (spec §6.4-6.5); per slot, for the bullets that flew this turn ---------------
    bullet_owner: Tensor  # [B, K] int64 shooter of the slot
    bullet_power: Tensor  # [B, K]
    bullet_heading: Tensor  # [B, K]
    bullet_x: Tensor  # [B, K] position reported for this turn (snapshot)
    bullet_y: Tensor  # [B, K]
    bullet_flew: Tensor  # [B, K] bool, the slot held a bullet that moved this turn
    bullet_victim: Tensor  # [B, K] int64 robot hit (BulletHit / HitByBullet), -1
    bullet_damage: Tensor  # [B, K] damage dealt to the victim (full, not capped)
    bullet_hit_x: Tensor  # [B, K] bullet position carried by the hit events
    bullet_hit_y: Tensor  # [B, K]
    bullet_hit_energy: Tensor  # [B, K] victim's energy right after this bullet (BulletHit event), 0 where none
    bullet_hit_bearing: Tensor  # [B, K] HitByBullet bearing, relative to the victim's body
    bullet_missed: Tensor  # [B, K] bool, hit a wall (BulletMissed)
    bullet_hit_bullet: Tensor  # [B, K] int64 slot of the other bullet (BulletHitBullet), -1
    # --- robot collisions (spec §7, §8) -----------------------------------------------------
    wall_hit: Tensor  # [B, N] bool (HitWall)
    wall_bearing: Tensor  # [B, N] HitWall bearing
    wall_damage: Tensor  # [B, N] energy lost to the wall
    ram_victim: Tensor  # [B, N] int64 robot this robot rammed at fault, -1 (HitRobot atFault)
    ram_bearing: Tensor  # [B, N] bearing of the victim from the rammer
    ram_victim_bearing: Tensor  # [B, N] bearing of the rammer from its victim (victim's event)
    # --- radar (spec §9) --------------------------------------------------------------------
    scanned: Tensor  # [B, N, N] bool, scanner i saw robot j (ScannedRobot)
    scan_bearing: Tensor  # [B, N, N] bearing of j relative to i's body (0 where not scanned)
    scan_distance: Tensor  # [B, N, N] centre distance, px (0 where not scanned)
    # --- team messages (spec §12.2): sent at t, delivered now, at t+1 ------------------------
    message: Tensor  # [B, N] int64 code broadcast by sender n to its living teammates, -1
    # --- energy, deaths, rounds (spec §10, §11, §14) ------------------------------------------
    died: Tensor  # [B, N] bool, killed this turn (Death / RobotDeath)
    disabled: Tensor  # [B, N] bool, alive at energy 0 after this turn (cannot move or fire)
    zapped: Tensor  # [B, N] bool, lost energy to the inactivity rule
    round_decided: Tensor  # [B] bool, this is the decisive turn (RoundEnded, Win)
    winner_team: Tensor  # [B] int64 team left alive at the decisive turn, -1 (draw or undecided)
