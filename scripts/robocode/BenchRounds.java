/*
 * BenchRounds - times one Robocode battle through the public control API, for scripts/bench_robocode.py.
 *
 * The listener does no per-turn work (no onTurnEnded): it stamps System.nanoTime() at the battle's and
 * every round's start and end, and sums the turns of the rounds from RoundEndedEvent.getTurns().
 *
 * Build (Robocode 1.9.3.9 from `apt-get install robocode`, Java 17):
 *   javac -cp /usr/share/java/robocode.jar -d OUTDIR BenchRounds.java
 * Run (normally done by scripts/bench_robocode.py, which also creates the working dir WD):
 *   java -Xmx512M -Djava.awt.headless=true --add-opens ... -DNOSECURITY=true -DWORKINGDIRECTORY=$WD \
 *        -DRANDOMSEED=<seed> -cp /usr/share/java/robocode.jar:OUTDIR BenchRounds <abs .battle file> <out.json>
 *
 * Output (one JSON object): rounds, turns (sum over rounds), engine_s (RobocodeEngine construction and
 * robot repository lookup), battle_s (BattleStarted to BattleCompleted: the "overall" time),
 * in_rounds_s (the sum of RoundStarted to RoundEnded: the time "inside rounds"), round_stamps_s (every round's
 * [start, end] in seconds from the battle's start).
 */

import robocode.control.BattleSpecification;
import robocode.control.BattlefieldSpecification;
import robocode.control.RobocodeEngine;
import robocode.control.RobotSpecification;
import robocode.control.events.*;

import java.io.*;
import java.nio.charset.StandardCharsets;
import java.util.Properties;

public class BenchRounds {

    public static void main(String[] args) throws Exception {
        if (args.length != 2) {
            System.err.println("usage: BenchRounds <battle file> <out.json>");
            System.exit(2);
        }
        File battleFile = new File(args[0]).getAbsoluteFile();
        Properties p = new Properties();
        try (InputStream in = new FileInputStream(battleFile)) { p.load(in); }
        int width = Integer.parseInt(p.getProperty("robocode.battleField.width", "800").trim());
        int height = Integer.parseInt(p.getProperty("robocode.battleField.height", "600").trim());
        int numRounds = Integer.parseInt(p.getProperty("robocode.battle.numRounds", "10").trim());
        double gunCooling = Double.parseDouble(p.getProperty("robocode.battle.gunCoolingRate", "0.1").trim());
        long inactivity = Long.parseLong(p.getProperty("robocode.battle.rules.inactivityTime", "450").trim());
        boolean hideNames = Boolean.parseBoolean(p.getProperty("robocode.battle.hideEnemyNames", "false").trim());
        String selected = p.getProperty("robocode.battle.selectedRobots").trim();

        long e0 = System.nanoTime();
        RobocodeEngine.setLogMessagesEnabled(false);
        RobocodeEngine engine = new RobocodeEngine(new File(System.getProperty("WORKINGDIRECTORY", ".")));
        RobotSpecification[] robots = engine.getLocalRepository(selected);
        long e1 = System.nanoTime();
        if (robots == null || robots.length == 0) {
            System.err.println("no robots found for " + selected);
            System.exit(3);
        }

        final long[] battle = new long[2];  // start, end
        final long[] round = new long[2];   // start of the current round, sum of round durations
        final StringBuilder stamps = new StringBuilder();  // [start, end] of every round, seconds from the battle's start
        final long[] turns = new long[1];
        final int[] rounds = new int[1];
        engine.addBattleListener(new BattleAdaptor() {
            public void onBattleStarted(BattleStartedEvent e) { battle[0] = System.nanoTime(); }
            public void onRoundStarted(RoundStartedEvent e) { round[0] = System.nanoTime(); }
            public void onRoundEnded(RoundEndedEvent e) {
                long now = System.nanoTime();
                round[1] += now - round[0];
                stamps.append(stamps.length() == 0 ? "" : ", ").append(String.format(java.util.Locale.ROOT,
                        "[%.6f, %.6f]", (round[0] - battle[0]) / 1e9, (now - battle[0]) / 1e9));
                turns[0] += e.getTurns();
                rounds[0]++;
            }
            public void onBattleCompleted(BattleCompletedEvent e) { battle[1] = System.nanoTime(); }
            public void onBattleError(BattleErrorEvent e) { System.err.println("BATTLE ERROR: " + e.getError()); }
        });
        BattleSpecification spec = new BattleSpecification(new BattlefieldSpecification(width, height),
                numRounds, inactivity, gunCooling, 0, hideNames, robots);
        engine.runBattle(spec, true);
        engine.close();

        String json = String.format(java.util.Locale.ROOT,
                "{\"rounds\": %d, \"turns\": %d, \"engine_s\": %.6f, \"battle_s\": %.6f, \"in_rounds_s\": %.6f, \"round_stamps_s\": [%s]}%n",
                rounds[0], turns[0], (e1 - e0) / 1e9, (battle[1] - battle[0]) / 1e9, round[1] / 1e9, stamps);
        try (Writer w = new OutputStreamWriter(new FileOutputStream(args[1]), StandardCharsets.UTF_8)) { w.write(json); }
        System.exit(0);
    }
}
