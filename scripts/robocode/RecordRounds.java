/*
 * RecordRounds - runs one Robocode battle through the public control API
 * (robocode.control.RobocodeEngine + BattleAdaptor.onTurnEnded) and records, for every round,
 * the "decided turn" and the winner, computed from the per-turn snapshots.
 *
 *   decided turn = the first turn of the round at which the living robots (state != DEAD) all belong to
 *                  one team, or none is alive.
 *   winner       = "a" if only team a (the first team listed = robot indices 0..teamSize-1) has survivors
 *                  at the decided turn, "b" for the second team, "draw" if nobody is alive.
 *
 * Build (Robocode 1.9.3.9 from `apt-get install robocode`, Java 17):
 *   javac -cp /usr/share/java/robocode.jar -d OUTDIR RecordRounds.java
 * Run (normally done by run_myfirstteam.sh, which also creates the working dir WD):
 *   java -Xmx512M -Djava.awt.headless=true --add-opens ... (see run_myfirstteam.sh) \
 *        -DNOSECURITY=true -DWORKINGDIRECTORY=$WD -DRANDOMSEED=<seed> \
 *        -cp /usr/share/java/robocode.jar:OUTDIR RecordRounds \
 *        <abs .battle file> <battle index> <rounds.jsonl out> <extras.jsonl out> [<round0 log json> <turns>]
 *
 * Outputs:
 *   rounds.jsonl : one line per round {"battle": i, "round": r, "decided_turn": t, "winner": "a"|"b"|"draw"}
 *   extras.jsonl : one line per round with diagnostics (control-API getTurns(), last snapshot turn,
 *                  survivors at the decided turn and at the end, turns with an inactivity-like zap, ...)
 *   round0 log   : optional per-turn state of every robot for round 0 (turns 0..N; turn 0 is the
 *                  RoundStartedEvent start snapshot): [x, y, bodyHeading, gunHeading, radarHeading,
 *                  velocity, energy] per robot in robot-index order (headings in radians, Robocode
 *                  convention: 0 = north, clockwise).
 */

import robocode.control.BattleSpecification;
import robocode.control.BattlefieldSpecification;
import robocode.control.RobocodeEngine;
import robocode.control.RobotSpecification;
import robocode.control.events.*;
import robocode.control.snapshot.IRobotSnapshot;
import robocode.control.snapshot.ITurnSnapshot;
import robocode.control.snapshot.RobotState;

import java.io.*;
import java.nio.charset.StandardCharsets;
import java.util.*;

public class RecordRounds {

    static String num(double d) {
        if (Double.isNaN(d) || Double.isInfinite(d)) return "null";
        return Double.toString(d);
    }

    public static void main(String[] args) throws Exception {
        if (args.length < 4) {
            System.err.println("usage: RecordRounds <battle file> <battle index> <rounds.jsonl> <extras.jsonl> [<round0.json> <turns>]");
            System.exit(2);
        }
        final File battleFile = new File(args[0]).getAbsoluteFile();
        final int battleIndex = Integer.parseInt(args[1]);
        final PrintWriter roundsOut = new PrintWriter(new OutputStreamWriter(new FileOutputStream(args[2]), StandardCharsets.UTF_8));
        final PrintWriter extrasOut = new PrintWriter(new OutputStreamWriter(new FileOutputStream(args[3]), StandardCharsets.UTF_8));
        final String round0Path = args.length >= 6 ? args[4] : null;
        final int round0Turns = args.length >= 6 ? Integer.parseInt(args[5]) : 0;

        Properties p = new Properties();
        try (InputStream in = new FileInputStream(battleFile)) { p.load(in); }
        int width = Integer.parseInt(p.getProperty("robocode.battleField.width", "800").trim());
        int height = Integer.parseInt(p.getProperty("robocode.battleField.height", "600").trim());
        int numRounds = Integer.parseInt(p.getProperty("robocode.battle.numRounds", "10").trim());
        double gunCooling = Double.parseDouble(p.getProperty("robocode.battle.gunCoolingRate", "0.1").trim());
        long inactivity = Long.parseLong(p.getProperty("robocode.battle.rules.inactivityTime", "450").trim());
        boolean hideNames = Boolean.parseBoolean(p.getProperty("robocode.battle.hideEnemyNames", "false").trim());
        String selected = p.getProperty("robocode.battle.selectedRobots").trim();

        RobocodeEngine.setLogMessagesEnabled(false);
        final RobocodeEngine engine = new RobocodeEngine(new File(System.getProperty("WORKINGDIRECTORY", ".")));
        RobotSpecification[] robots = engine.getLocalRepository(selected);
        if (robots == null || robots.length == 0) {
            System.err.println("no robots found for " + selected);
            System.exit(3);
        }
        // Team a = the first listed team. Its size = number of robot specifications it expands to;
        // the listener also checks this against getTeamIndex()/getContestantIndex().
        System.err.println("robot specs: " + robots.length);
        for (RobotSpecification r : robots) System.err.println("  " + r.getNameAndVersion() + " team=" + r.getTeamId());

        final int[] teamSizeHolder = {-1};

        engine.addBattleListener(new BattleAdaptor() {
            int round = -1;
            int decided = -1;
            String winner = null;
            int aliveAtDecided = -1, aAliveAtDecided = -1, bAliveAtDecided = -1;
            int lastTurn = -1;
            int zapTurns = 0;        // turns in which every living robot lost 0.1 +- 1e-9 energy
            int firstZapTurn = -1;
            int zeroEnergyAliveTurns = 0;  // robot-turns alive with energy 0 (disabled)
            int disabledRobots = 0;
            boolean[] wasDisabled;
            double[] prevEnergy;
            int teamIdxMismatch = 0;
            int skippedTurnMsgs = 0;   // robot-turns whose console output mentions a skipped turn
            int aAliveEnd = -1, bAliveEnd = -1;
            int decidedChangedAfter = 0; // whether the one-team condition was lost again after decided (should not)
            PrintWriter r0 = null;
            boolean r0First = true;
            long t0 = System.nanoTime();

            IRobotSnapshot[] ordered(ITurnSnapshot s) {
                IRobotSnapshot[] rs = s.getRobots().clone();
                Arrays.sort(rs, Comparator.comparingInt(IRobotSnapshot::getRobotIndex));
                return rs;
            }

            void logRound0(ITurnSnapshot s, int t) {
                if (r0 == null) return;
                StringBuilder sb = new StringBuilder();
                sb.append(r0First ? "\n" : ",\n");
                r0First = false;
                sb.append("{\"t\": ").append(t).append(", \"robots\": [");
                IRobotSnapshot[] rs = ordered(s);
                for (int i = 0; i < rs.length; i++) {
                    IRobotSnapshot r = rs[i];
                    if (i > 0) sb.append(", ");
                    sb.append('[').append(num(r.getX())).append(", ").append(num(r.getY())).append(", ")
                      .append(num(r.getBodyHeading())).append(", ").append(num(r.getGunHeading())).append(", ")
                      .append(num(r.getRadarHeading())).append(", ").append(num(r.getVelocity())).append(", ")
                      .append(num(r.getEnergy())).append(']');
                }
                sb.append("]}");
                r0.print(sb);
            }

            @Override
            public void onRoundStarted(RoundStartedEvent e) {
                round = e.getRound();
                decided = -1; winner = null; lastTurn = -1; zapTurns = 0; firstZapTurn = -1;
                zeroEnergyAliveTurns = 0; disabledRobots = 0; skippedTurnMsgs = 0; teamIdxMismatch = 0; decidedChangedAfter = 0;
                aliveAtDecided = aAliveAtDecided = bAliveAtDecided = -1;
                ITurnSnapshot s = e.getStartSnapshot();
                IRobotSnapshot[] rs = ordered(s);
                if (teamSizeHolder[0] < 0) {
                    int n = 0;
                    for (IRobotSnapshot r : rs) if (r.getTeamIndex() == rs[0].getTeamIndex()) n++;
                    teamSizeHolder[0] = n;
                    StringBuilder sb = new StringBuilder("robots (index name teamIndex contestantIndex energy):");
                    for (IRobotSnapshot r : rs)
                        sb.append("\n  ").append(r.getRobotIndex()).append(' ').append(r.getName()).append(' ')
                          .append(r.getTeamIndex()).append(' ').append(r.getContestantIndex()).append(' ').append(r.getEnergy());
                    System.err.println(sb);
                }
                prevEnergy = new double[rs.length];
                wasDisabled = new boolean[rs.length];
                for (int i = 0; i < rs.length; i++) prevEnergy[i] = rs[i].getEnergy();
                if (round == 0 && round0Path != null) {
                    try {
                        r0 = new PrintWriter(new OutputStreamWriter(new FileOutputStream(round0Path), StandardCharsets.UTF_8));
                    } catch (IOException ex) { throw new UncheckedIOException(ex); }
                    r0.print("{\"turns\": [");
                    r0First = true;
                    logRound0(s, s.getTurn());
                }
            }

            @Override
            public void onTurnEnded(TurnEndedEvent e) {
                ITurnSnapshot s = e.getTurnSnapshot();
                int t = s.getTurn();
                lastTurn = t;
                IRobotSnapshot[] rs = ordered(s);
                int teamSize = teamSizeHolder[0];
                int aAlive = 0, bAlive = 0;
                boolean allZap = true;
                int nAlive = 0;
                for (int i = 0; i < rs.length; i++) {
                    IRobotSnapshot r = rs[i];
                    boolean teamA = r.getRobotIndex() < teamSize;
                    if (teamA != (r.getTeamIndex() == 0) || r.getTeamIndex() != r.getContestantIndex()) teamIdxMismatch++;
                    boolean alive = r.getState() != RobotState.DEAD;
                    if (alive) {
                        nAlive++;
                        if (teamA) aAlive++; else bAlive++;
                        double d = prevEnergy[i] - r.getEnergy();
                        if (Math.abs(d - 0.1) > 1e-9) allZap = false;
                        if (r.getEnergy() == 0.0) {
                            zeroEnergyAliveTurns++;
                            if (!wasDisabled[i]) { wasDisabled[i] = true; disabledRobots++; }
                        }
                    }
                    prevEnergy[i] = r.getEnergy();
                    String o = r.getOutputStreamSnapshot();
                    if (o != null && o.contains("kipped turn")) skippedTurnMsgs++;
                }
                if (nAlive > 0 && allZap) {
                    zapTurns++;
                    if (firstZapTurn < 0) firstZapTurn = t;
                }
                boolean oneTeam = aAlive == 0 || bAlive == 0;
                if (decided < 0 && oneTeam) {
                    decided = t;
                    aliveAtDecided = aAlive + bAlive;
                    aAliveAtDecided = aAlive;
                    bAliveAtDecided = bAlive;
                    winner = (aAlive > 0) ? "a" : (bAlive > 0 ? "b" : "draw");
                } else if (decided >= 0 && !oneTeam) {
                    decidedChangedAfter++;
                }
                aAliveEnd = aAlive; bAliveEnd = bAlive;
                if (round == 0 && r0 != null) {
                    if (t <= round0Turns) logRound0(s, t);
                    if (t >= round0Turns) { r0.println("\n]}"); r0.close(); r0 = null; }
                }
            }

            @Override
            public void onRoundEnded(RoundEndedEvent e) {
                if (r0 != null) { r0.println("\n]}"); r0.close(); r0 = null; }
                roundsOut.println("{\"battle\": " + battleIndex + ", \"round\": " + e.getRound()
                        + ", \"decided_turn\": " + decided + ", \"winner\": \"" + winner + "\"}");
                roundsOut.flush();
                extrasOut.println("{\"battle\": " + battleIndex + ", \"round\": " + e.getRound()
                        + ", \"decided_turn\": " + decided + ", \"winner\": \"" + winner + "\""
                        + ", \"api_turns\": " + e.getTurns() + ", \"api_total_turns\": " + e.getTotalTurns()
                        + ", \"last_snapshot_turn\": " + lastTurn
                        + ", \"a_alive_decided\": " + aAliveAtDecided + ", \"b_alive_decided\": " + bAliveAtDecided
                        + ", \"a_alive_end\": " + aAliveEnd + ", \"b_alive_end\": " + bAliveEnd
                        + ", \"zap_turns\": " + zapTurns + ", \"first_zap_turn\": " + firstZapTurn
                        + ", \"disabled_robots\": " + disabledRobots + ", \"zero_energy_alive_robot_turns\": " + zeroEnergyAliveTurns
                        + ", \"team_index_mismatch\": " + teamIdxMismatch + ", \"skipped_turn_msgs\": " + skippedTurnMsgs
                        + ", \"multi_team_after_decided\": " + decidedChangedAfter + "}");
                extrasOut.flush();
                if (round % 25 == 0)
                    System.err.printf("battle %d round %d decided %d winner %s apiTurns %d (%.1fs)%n", battleIndex,
                            e.getRound(), decided, winner, e.getTurns(), (System.nanoTime() - t0) / 1e9);
            }

            @Override
            public void onBattleError(BattleErrorEvent e) {
                System.err.println("BATTLE ERROR: " + e.getError());
            }

            @Override
            public void onBattleMessage(BattleMessageEvent e) {
                String m = e.getMessage();
                if (m != null && (m.toLowerCase().contains("skipped") || m.toLowerCase().contains("error")
                        || m.toLowerCase().contains("exception")))
                    System.err.println("BATTLE MESSAGE: " + m);
            }
        });

        BattleSpecification spec = new BattleSpecification(new BattlefieldSpecification(width, height),
                numRounds, inactivity, gunCooling, 0, hideNames, robots);
        long start = System.nanoTime();
        engine.runBattle(spec, true);
        double wall = (System.nanoTime() - start) / 1e9;
        System.err.printf("battle %d: %d rounds in %.1f s (%.2f rounds/s)%n", battleIndex, numRounds, wall, numRounds / wall);
        roundsOut.close();
        extrasOut.close();
        engine.close();
        System.exit(0);
    }
}
