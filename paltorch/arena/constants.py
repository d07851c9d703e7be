"""Robocode 1.9.3.9's numbers, named as in ``robocode.Rules`` / ``RobotPeer`` / ``BulletPeer``.

Every value cites the rule it comes from (``spec §x`` = ``shared/spec/robocode-rules.md``).
Change a value only together with the golden tests in ``tests/arena/test_rules.py``.
"""

from __future__ import annotations

import math

# --- angles (java.lang.Math, robocode.util.Utils) -------------------------------------------
PI = math.pi
TWO_PI = 2.0 * math.pi
HALF_PI = math.pi / 2.0  # Utils.PI_OVER_TWO
THREE_HALF_PI = 3.0 * math.pi / 2.0  # Utils.THREE_PI_OVER_TWO
DEGREES_TO_RADIANS = 0.017453292519943295  # Math.toRadians factor on Java 9+ (== math.radians)
RADIANS_TO_DEGREES = 57.29577951308232  # Math.toDegrees factor on Java 9+ (== math.degrees)
NEAR_DELTA = 0.00001  # Utils.NEAR_DELTA: isNear(a, b) = |a - b| < 1e-5 (spec §2.3, §4.3)

# --- field and robot geometry (spec §1) -----------------------------------------------------
MIN_BATTLEFIELD_SIZE = 400  # px, BattlefieldSpecification lower bound (spec §1.1)
MAX_BATTLEFIELD_SIZE = 5000  # px, upper bound (spec §1.1)
DEFAULT_BATTLEFIELD_WIDTH = 800  # px (spec §1.1)
DEFAULT_BATTLEFIELD_HEIGHT = 600  # px
ROBOT_WIDTH = 36.0  # px, RobotPeer.WIDTH: axis-aligned square box (spec §1.2)
ROBOT_HALF_WIDTH = 18.0  # px, RobotPeer.HALF_WIDTH_OFFSET: wall margin of the centre (spec §1.5, §7)
BULLET_RADIUS = 3.0  # px, BulletPeer.RADIUS: bullet wall margin (spec §6.4)

# --- movement (Rules, spec §4) --------------------------------------------------------------
ACCELERATION = 1.0  # px/turn^2 when speeding up
DECELERATION = 2.0  # px/turn^2 when braking
MAX_VELOCITY = 8.0  # px/turn

# --- turning (Rules, RobotPeer.updateHeading, spec §5) --------------------------------------
MAX_TURN_RATE_RADIANS = 10.0 * DEGREES_TO_RADIANS  # rad/turn at rest (Rules.MAX_TURN_RATE = 10 deg)
TURN_RATE_BASE_FRACTION = 0.4  # turn rate = (0.4 + 0.6 (1 - |v|/8)) * 10 deg (spec §5.1)
TURN_RATE_SPEED_FRACTION = 0.6
GUN_TURN_RATE_RADIANS = 20.0 * DEGREES_TO_RADIANS  # rad/turn (Rules.GUN_TURN_RATE)
RADAR_TURN_RATE_RADIANS = 45.0 * DEGREES_TO_RADIANS  # rad/turn (Rules.RADAR_TURN_RATE)

# --- gun and bullets (Rules, spec §6) -------------------------------------------------------
MIN_BULLET_POWER = 0.1
MAX_BULLET_POWER = 3.0
BULLET_SPEED_BASE = 20.0  # px/turn: speed = 20 - 3 p (Rules.getBulletSpeed)
BULLET_SPEED_PER_POWER = 3.0
BULLET_DAMAGE_PER_POWER = 4.0  # damage = 4 p + 2 max(p - 1, 0) (Rules.getBulletDamage)
BULLET_DAMAGE_EXTRA_PER_POWER = 2.0
BULLET_DAMAGE_EXTRA_THRESHOLD = 1.0
BULLET_HIT_BONUS_PER_POWER = 3.0  # shooter regains 3 p on a hit (Rules.getBulletHitBonus)
GUN_HEAT_BASE = 1.0  # heat = 1 + p / 5 (Rules.getGunHeat)
GUN_HEAT_POWER_DIVISOR = 5.0
INITIAL_GUN_HEAT = 3.0  # at every round start (RobotPeer.initializeRound, spec §6.1)
DEFAULT_GUN_COOLING_RATE = 0.1  # heat/turn (BattleProperties default)

# --- collisions (Rules, spec §7, §8) --------------------------------------------------------
WALL_DAMAGE_SPEED_FACTOR = 0.5  # damage = max(|v| / 2 - 1, 0) (Rules.getWallHitDamage)
WALL_DAMAGE_OFFSET = 1.0
ROBOT_HIT_DAMAGE = 0.6  # energy each robot loses in an at-fault ram (Rules.ROBOT_HIT_DAMAGE)

# --- radar (Rules, spec §9) -----------------------------------------------------------------
RADAR_SCAN_RADIUS = 1200.0  # px, applies to the target's box (spec §9.2)

# --- energy (RobotPeer, spec §10, §12) ------------------------------------------------------
START_ENERGY = 100.0  # every robot
LEADER_ENERGY_BONUS = 100.0  # first member of a team (spec §10.1)
DROID_ENERGY_BONUS = 20.0  # robocode.Droid (spec §10.1)
DISABLED_ENERGY_THRESHOLD = 0.01  # setEnergy: below this the energy becomes exactly 0 (spec §10.2)
LEADER_DEATH_DAMAGE = 30.0  # every living teammate loses this when the leader dies (spec §10.3)
DEATH_ACTIVITY_ENERGY = 10.0  # a death counts as this much activity (spec §10.3, §11)

# --- inactivity (Battle, RobotPeer.zap, spec §11) -------------------------------------------
DEFAULT_INACTIVITY_TIME = 450  # turns (BattleProperties default)
INACTIVITY_ZAP = 0.1  # energy per turn while zapped
INACTIVITY_ZAP_THRESHOLD = 0.1  # zap leaves energy below this at exactly 0
INACTIVITY_ENERGY_QUANTUM = 10.0  # each 10 energy of activity resets the counter

# --- rounds (BaseBattle, spec §13, §14) -----------------------------------------------------
ROUND_TAIL_TURNS = 150  # turns the engine runs on after the decisive turn (isRoundOver)
ROUND_TAIL_HALT_TURNS = 120  # robots' programs are halted after this many tail turns
SPAWN_MARGIN = 36.0  # px: random start x = 36 + U (W - 72) (RobotPeer.initializeRound, spec §13.2)
SPAWN_TRIES = 1000  # random placement tries before the last one is kept

# --- robot states reported per turn (RobotState, spec §10.4) --------------------------------
STATE_ACTIVE = 0
STATE_HIT_WALL = 1
STATE_HIT_ROBOT = 2
STATE_DEAD = 3
STATE_NAMES = ("ACTIVE", "HIT_WALL", "HIT_ROBOT", "DEAD")

# --- robot kinds (spec §10.1, §12.1) --------------------------------------------------------
ROBOT_KINDS = ("advanced", "droid")  # AdvancedRobot/TeamRobot; TeamRobot + robocode.Droid
