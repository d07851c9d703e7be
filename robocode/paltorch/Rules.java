package paltorch;

/**
 * The numbers of the PAL robot programs, as paltorch names them (DESIGN §3.3-3.5).
 *
 * Each constant is the one of the Python module in its comment; tests/robocode/test_java_rules.py
 * reads this file and holds every value to the Python one, so the two programs stay one model.
 */
final class Rules {
    private Rules() {
    }

    // roles (paltorch.robots.programs.ROLES) and their actions (Tables 3-5)
    static final int COMMANDER = 0, DRIVER = 1, GUNNER = 2, NUM_ROLES = 3;
    static final String[] ROLE_NAMES = {"commander", "driver", "gunner"};
    static final int[] NUM_ACTIONS = {4, 5, 4}; // robots.roles.{commander,driver,gunner}.NUM_ACTIONS
    static final int NUM_STATES = 72; // robots.perception.NUM_STATES = 2 * 2 * 3 * 3 * 2

    // commander (robots.roles.commander)
    static final int HELP_ATTACKER = 0, CLOSEST_ENEMY = 1, LAST_SHOOTER = 2, TEAMMATES_TARGET = 3;
    static final boolean[] LOCKS_RADAR = {true, false, false, true}; // Table 3 "radar lock" / "radar sweep"
    static final double RADAR_SWEEP = Double.POSITIVE_INFINITY; // setTurnRadarRight(inf): 45 deg/turn for ever

    // driver (robots.roles.driver)
    static final int DO_NOT_MOVE = 0, ADVANCE = 1, RETREAT = 2, SPREAD_OUT = 3, RANDOM = 4;

    // gunner (robots.roles.gunner)
    static final int DO_NOT_FIRE = 0, FIRE_AT_TARGET = 1, FIRE_AT_GROUP = 2, LEAD_TARGET = 3;

    // Table 2 (robots.perception)
    static final double LOW_ENERGY = 25.0; // LowNRG: energy > 25 -> 0, else 1
    static final double TEAM_NEAR = 200.0; // NearnessToTeam: mean distance < 200 -> 0
    static final double TEAM_FAR = 400.0; // ... <= 400 -> 1, else 2
    static final double ENEMY_SPREAD = 200.0; // NMEgrouping: spread < 200 -> 0, else 1
    static final int[] STATE_RADICES = {2, 2, 3, 3, 2};
    static final long NEVER = -(1L << 40); // time of an event that never happened

    // Eq. 2 (robots.programs.HIT_REWARD_SCALE): 16 per bullet hit
    static final double HIT_REWARD_SCALE = 16.0;

    // the arena (arena.constants)
    static final double BULLET_SPEED_BASE = 20.0; // px/turn: speed = 20 - 3 p (Rules.getBulletSpeed)
    static final double BULLET_SPEED_PER_POWER = 3.0;
    static final double ROBOT_HALF_WIDTH = 18.0; // px: wall margin of a robot's centre
    static final double DEGREES_TO_RADIANS = 0.017453292519943295; // Math.toRadians factor
}
