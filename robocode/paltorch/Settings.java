package paltorch;

import java.io.DataInputStream;
import java.io.File;
import java.io.FileInputStream;
import java.io.IOException;
import java.io.InputStream;
import java.util.Properties;

/**
 * A PAL team's settings, read from the robot's data file {@code pal_<version>.properties} (written
 * by scripts/export_robocode.py): the learner (Eq. 1), the [A] tactics, and per team and robot the
 * Eq. 3 factors of every role's actions. Keys name what they set; a missing key is an error.
 */
final class Settings {
    final int teams; // the teams the file holds: 1, or 2 for a case whose opponent is a PAL team too
    final int robots; // robots per team
    final double alpha, gamma, epsilon;
    final boolean learn; // keep learning (Eq. 1) and write the tables at the battle's end
    final long seed;

    // tactics (paltorch.robots.tactics.Tactics)
    final int commanderTurns, driverMaxTurns, idleTurns, gunnerMaxTurns, recentTurns;
    final double radarLockFactor, moveDistance, randomDistanceMin, randomDistanceMax, aimToleranceDeg, firePower;
    final double helpDamage;

    private final Properties p;

    Settings(Properties p) {
        this.p = p;
        teams = integer("teams");
        robots = integer("robots");
        alpha = real("learner.alpha");
        gamma = real("learner.gamma");
        epsilon = real("learner.epsilon");
        learn = Boolean.parseBoolean(text("learn"));
        seed = Long.parseLong(text("seed"));
        commanderTurns = integer("tactics.commander_turns");
        radarLockFactor = real("tactics.radar_lock_factor");
        moveDistance = real("tactics.move_distance");
        randomDistanceMin = real("tactics.random_distance_min");
        randomDistanceMax = real("tactics.random_distance_max");
        driverMaxTurns = integer("tactics.driver_max_turns");
        idleTurns = integer("tactics.idle_turns");
        aimToleranceDeg = real("tactics.aim_tolerance_deg");
        firePower = real("tactics.fire_power");
        gunnerMaxTurns = integer("tactics.gunner_max_turns");
        recentTurns = integer("tactics.recent_turns");
        helpDamage = real("tactics.help_damage");
    }

    static Settings read(File file) throws IOException {
        Properties p = new Properties();
        try (InputStream in = new FileInputStream(file)) {
            p.load(in);
        }
        return new Settings(p);
    }

    /** The Eq. 3 factors {@code [A]} of a role of robot r of team t ({@code which}: factor or loss_factor). */
    double[] factors(int t, int r, String role, String which) {
        String[] parts = text("t" + t + ".r" + r + "." + role + "." + which).split(",");
        double[] out = new double[parts.length];
        for (int a = 0; a < parts.length; a++) out[a] = Double.parseDouble(parts[a].trim());
        return out;
    }

    /** The settings' data file of an export. */
    static String settingsFile(String version) {
        return "pal_" + version + ".properties";
    }

    /** The data file of the Q-tables of robot r of team t of an export (the learned ones: {@code learned_...}). */
    static String tablesFile(String prefix, String version, int t, int r) {
        return prefix + "_" + version + "_t" + t + "_r" + r + ".bin";
    }

    /** Q-tables {@code [3][S][A]} (roles in ROLES order, rows of big-endian doubles) from {@code file}. */
    static double[][][] readTables(File file) throws IOException {
        double[][][] q = new double[Rules.NUM_ROLES][][];
        try (DataInputStream in = new DataInputStream(new java.io.BufferedInputStream(new FileInputStream(file)))) {
            for (int role = 0; role < Rules.NUM_ROLES; role++) {
                q[role] = new double[Rules.NUM_STATES][Rules.NUM_ACTIONS[role]];
                for (int s = 0; s < Rules.NUM_STATES; s++)
                    for (int a = 0; a < Rules.NUM_ACTIONS[role]; a++) q[role][s][a] = in.readDouble();
            }
        }
        return q;
    }

    private String text(String key) {
        String v = p.getProperty(key);
        if (v == null) throw new IllegalArgumentException("the settings file has no key " + key);
        return v.trim();
    }

    private int integer(String key) {
        return Integer.parseInt(text(key));
    }

    private double real(String key) {
        return Double.parseDouble(text(key));
    }
}
