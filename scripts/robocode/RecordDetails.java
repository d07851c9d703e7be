/*
 * RecordDetails - runs one Robocode battle (two teams) through the public control API
 * (robocode.control.RobocodeEngine + BattleAdaptor.onTurnEnded) and records, per round, details taken
 * from the per-turn ITurnSnapshot / IRobotSnapshot / IBulletSnapshot:
 *
 *   decided_turn   first turn at which all living robots (state != DEAD) belong to one team, or none is alive
 *   winner         "a" (team a = first team = robot indices 0..teamSize-1), "b", or "draw" (nobody alive)
 *   leader_death   [turn robot 0 died, turn robot teamSize died]; -1 if still alive at the decided turn
 *   shots          [a, b] distinct bullets (key = owner index + IBulletSnapshot.getBulletId()) that first
 *                  appeared at a turn <= decided_turn (a bullet first appears, state FIRED, in the turn it is fired)
 *   enemy_hits     [a, b] bullets whose state became HIT_VICTIM at a turn <= decided_turn, victim on the other team
 *   friendly_hits  [a, b] same, victim on the owner's team
 *   bullet_bullet  bullets (both teams) whose state became HIT_BULLET at a turn <= decided_turn
 *   zapped         whether some living robot, in a turn <= decided_turn, lost exactly 0.1 energy (|d-0.1|<1e-9)
 *                  after removing the cost of the bullets it fired that turn, while it was not hit by a bullet and
 *                  none of its bullets hit a robot that turn (the inactivity zap); first_zap = first such turn (-1)
 *   zap_turns_all  turns <= decided_turn in which EVERY living robot lost exactly 0.1 (corroboration)
 *   skipped_turns  number of "SYSTEM: <name> skipped turn <n>" lines in the robots' per-turn output text
 *                  (IRobotSnapshot.getOutputStreamSnapshot(); RobotPeer.checkSkippedTurn prints one per skip),
 *                  whole round; skipped_too_many = "has skipped too many turns" messages
 *   leader_penalty_markers  (dead leader, living teammate) pairs of the 30-energy leader-death penalty
 *   first_seen_fired_moving  [bullets first seen in state FIRED, in state MOVING] (engine moves a bullet in its fire turn)
 *   api_turns      RoundEndedEvent.getTurns()
 * Death explosions (IBulletSnapshot.isExplosion()) are not bullets and are ignored.
 *
 * Build:  javac -cp /usr/share/java/robocode.jar -d OUTDIR RecordDetails.java
 * Run:    see run_details.sh (java flags of section 18 of the rules spec, -DRANDOMSEED=<seed>)
 *   java ... -cp /usr/share/java/robocode.jar:OUTDIR RecordDetails <abs .battle> <battle idx> <rounds.jsonl>
 *        [<fire.jsonl> <robot index> <max turn> <n rounds>]
 * fire.jsonl: for the first <n rounds> rounds, the turns (<= max turn) of every bullet fired by <robot index>.
 */

import robocode.control.BattleSpecification;
import robocode.control.BattlefieldSpecification;
import robocode.control.RobocodeEngine;
import robocode.control.RobotSpecification;
import robocode.control.events.*;
import robocode.control.snapshot.BulletState;
import robocode.control.snapshot.IBulletSnapshot;
import robocode.control.snapshot.IRobotSnapshot;
import robocode.control.snapshot.ITurnSnapshot;
import robocode.control.snapshot.RobotState;

import java.io.*;
import java.nio.charset.StandardCharsets;
import java.util.*;

public class RecordDetails {

    static int countOccurrences(String s, String sub) {
        int n = 0, i = 0;
        while ((i = s.indexOf(sub, i)) >= 0) { n++; i += sub.length(); }
        return n;
    }

    public static void main(String[] args) throws Exception {
        if (args.length < 3) {
            System.err.println("usage: RecordDetails <battle file> <battle index> <rounds.jsonl> [<fire.jsonl> <robot> <max turn> <n rounds>]");
            System.exit(2);
        }
        final File battleFile = new File(args[0]).getAbsoluteFile();
        final int battleIndex = Integer.parseInt(args[1]);
        final PrintWriter roundsOut = new PrintWriter(new OutputStreamWriter(new FileOutputStream(args[2]), StandardCharsets.UTF_8));
        final PrintWriter fireOut = args.length >= 7
                ? new PrintWriter(new OutputStreamWriter(new FileOutputStream(args[3]), StandardCharsets.UTF_8)) : null;
        final int fireRobot = args.length >= 7 ? Integer.parseInt(args[4]) : -1;
        final int fireMaxTurn = args.length >= 7 ? Integer.parseInt(args[5]) : 0;
        final int fireRounds = args.length >= 7 ? Integer.parseInt(args[6]) : 0;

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

        engine.addBattleListener(new BattleAdaptor() {
            int teamSize = -1;
            int n;
            int round = -1;
            int decided = -1;
            String winner = null;
            int[] death;                      // per robot, turn it was first seen DEAD, -1
            double[] prevEnergy;
            final Set<Long> seen = new HashSet<>();
            final Set<Long> hitDone = new HashSet<>();
            final Set<Long> bbDone = new HashSet<>();
            final Set<Long> penaltySeen = new HashSet<>();
            int penaltyMarkers;
            int firstFired, firstMoving;   // first-seen state of bullets (FIRED or MOVING)
            int[] shots, enemyHits, friendlyHits;
            int bulletBullet;
            boolean zapped; int firstZap; int zapTurnsAll; int zapRobotTurns;
            int skipped, skippedTooMany;
            int lastTurn;
            List<Integer> fireTurns;
            long t0 = System.nanoTime();

            boolean teamA(int idx) { return idx < teamSize; }
            long key(IBulletSnapshot b) { return ((long) b.getOwnerIndex() << 32) | (b.getBulletId() & 0xffffffffL); }

            @Override
            public void onRoundStarted(RoundStartedEvent e) {
                round = e.getRound();
                ITurnSnapshot s = e.getStartSnapshot();
                IRobotSnapshot[] rs = s.getRobots();
                n = rs.length;
                if (teamSize < 0) {
                    IRobotSnapshot r0 = null;
                    for (IRobotSnapshot r : rs) if (r.getRobotIndex() == 0) r0 = r;
                    int c = 0;
                    for (IRobotSnapshot r : rs) if (r.getTeamIndex() == r0.getTeamIndex()) c++;
                    teamSize = c;
                    StringBuilder sb = new StringBuilder("robots (index name teamIndex):");
                    IRobotSnapshot[] sorted = rs.clone();
                    Arrays.sort(sorted, Comparator.comparingInt(IRobotSnapshot::getRobotIndex));
                    for (IRobotSnapshot r : sorted)
                        sb.append("\n  ").append(r.getRobotIndex()).append(' ').append(r.getName()).append(' ').append(r.getTeamIndex());
                    System.err.println(sb);
                }
                decided = -1; winner = null; lastTurn = -1;
                death = new int[n]; Arrays.fill(death, -1);
                prevEnergy = new double[n];
                for (IRobotSnapshot r : rs) prevEnergy[r.getRobotIndex()] = r.getEnergy();
                seen.clear(); hitDone.clear(); bbDone.clear(); penaltySeen.clear(); penaltyMarkers = 0;
                firstFired = 0; firstMoving = 0;
                shots = new int[2]; enemyHits = new int[2]; friendlyHits = new int[2];
                bulletBullet = 0;
                zapped = false; firstZap = -1; zapTurnsAll = 0; zapRobotTurns = 0;
                skipped = 0; skippedTooMany = 0;
                fireTurns = new ArrayList<>();
            }

            @Override
            public void onTurnEnded(TurnEndedEvent e) {
                ITurnSnapshot s = e.getTurnSnapshot();
                int t = s.getTurn();
                lastTurn = t;
                boolean counting = decided < 0;   // this turn is <= decided turn (decided set below, at the latest this turn)
                IRobotSnapshot[] rs = s.getRobots();
                double[] firedPower = new double[n];
                boolean[] wasHit = new boolean[n];
                boolean[] hitSomeone = new boolean[n];
                for (IBulletSnapshot b : s.getBullets()) {
                    if (b.isExplosion()) continue;
                    // RobotPeer.kill() of a team leader adds, per living teammate, a marker bullet (owner = leader,
                    // victim = teammate, id 0, power 4, state HIT_VICTIM) for the 30-energy leader-death penalty; leader_penalty_markers counts (leader, teammate) pairs
                    // (there is no such real bullet: power <= 3). Not a shot or a hit.
                    if (b.getPower() > 3.0 + 1e-9) {
                        if (b.getState() == BulletState.HIT_VICTIM && penaltySeen.add(((long) b.getOwnerIndex() << 8) | b.getVictimIndex())) penaltyMarkers++;
                        continue;
                    }
                    long k = key(b);
                    int owner = b.getOwnerIndex();
                    int ot = teamA(owner) ? 0 : 1;
                    if (seen.add(k)) {
                        if (b.getState() != BulletState.FIRED && b.getState() != BulletState.MOVING)
                            System.err.println("note: bullet " + k + " first seen in state " + b.getState() + " turn " + t);
                        firedPower[owner] += b.getPower();
                        if (b.getState() == BulletState.FIRED) firstFired++; else if (b.getState() == BulletState.MOVING) firstMoving++;
                        if (counting) shots[ot]++;
                        if (fireOut != null && owner == fireRobot && round < fireRounds && t <= fireMaxTurn) fireTurns.add(t);
                    }
                    if (b.getState() == BulletState.HIT_VICTIM && hitDone.add(k)) {
                        int v = b.getVictimIndex();
                        if (v >= 0) { wasHit[v] = true; }
                        hitSomeone[owner] = true;
                        if (counting) {
                            if (v >= 0 && teamA(v) == teamA(owner)) friendlyHits[ot]++; else enemyHits[ot]++;
                        }
                    }
                    if (b.getState() == BulletState.HIT_BULLET && bbDone.add(k)) {
                        if (counting) bulletBullet++;
                    }
                }
                int aAlive = 0, bAlive = 0, nAlive = 0;
                boolean allZap = true;
                for (IRobotSnapshot r : rs) {
                    int i = r.getRobotIndex();
                    boolean alive = r.getState() != RobotState.DEAD;
                    double d = prevEnergy[i] - r.getEnergy();
                    if (alive) {
                        nAlive++;
                        if (teamA(i)) aAlive++; else bAlive++;
                        if (Math.abs(d - 0.1) > 1e-9) allZap = false;
                        if (counting && !wasHit[i] && !hitSomeone[i] && Math.abs(d - firedPower[i] - 0.1) < 1e-9) {
                            zapRobotTurns++;
                            if (!zapped) { zapped = true; firstZap = t; }
                        }
                    } else if (death[i] < 0) {
                        death[i] = t;
                    }
                    prevEnergy[i] = r.getEnergy();
                    String o = r.getOutputStreamSnapshot();
                    if (o != null && !o.isEmpty()) {
                        skipped += countOccurrences(o, " skipped turn ");
                        skippedTooMany += countOccurrences(o, "skipped too many turns");
                    }
                }
                if (counting && nAlive > 0 && allZap) zapTurnsAll++;
                if (decided < 0 && (aAlive == 0 || bAlive == 0)) {
                    decided = t;
                    winner = aAlive > 0 ? "a" : (bAlive > 0 ? "b" : "draw");
                }
            }

            @Override
            public void onRoundEnded(RoundEndedEvent e) {
                boolean undecided = decided < 0;
                int dec = undecided ? lastTurn : decided;
                int la = death[0], lb = death[teamSize];
                if (la > dec) la = -1;
                if (lb > dec) lb = -1;
                roundsOut.println("{\"battle\": " + battleIndex + ", \"round\": " + e.getRound()
                        + ", \"decided_turn\": " + dec + ", \"winner\": \"" + (undecided ? "undecided" : winner) + "\""
                        + ", \"leader_death\": [" + la + ", " + lb + "]"
                        + ", \"shots\": [" + shots[0] + ", " + shots[1] + "]"
                        + ", \"enemy_hits\": [" + enemyHits[0] + ", " + enemyHits[1] + "]"
                        + ", \"friendly_hits\": [" + friendlyHits[0] + ", " + friendlyHits[1] + "]"
                        + ", \"bullet_bullet\": " + bulletBullet
                        + ", \"zapped\": " + zapped + ", \"first_zap\": " + firstZap
                        + ", \"zap_robot_turns\": " + zapRobotTurns + ", \"zap_turns_all\": " + zapTurnsAll
                        + ", \"skipped_turns\": " + skipped + ", \"skipped_too_many\": " + skippedTooMany
                        + ", \"leader_penalty_markers\": " + penaltyMarkers
                        + ", \"first_seen_fired_moving\": [" + firstFired + ", " + firstMoving + "]"
                        + ", \"api_turns\": " + e.getTurns() + "}");
                roundsOut.flush();
                if (fireOut != null && e.getRound() < fireRounds) {
                    fireOut.println("{\"battle\": " + battleIndex + ", \"round\": " + e.getRound() + ", \"robot\": " + fireRobot
                            + ", \"max_turn\": " + fireMaxTurn + ", \"fire_turns\": " + fireTurns + "}");
                    fireOut.flush();
                }
                if (round % 20 == 0)
                    System.err.printf("battle %d round %d decided %d winner %s (%.1fs)%n", battleIndex, e.getRound(), dec,
                            winner, (System.nanoTime() - t0) / 1e9);
            }

            @Override
            public void onBattleError(BattleErrorEvent e) { System.err.println("BATTLE ERROR: " + e.getError()); }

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
        System.err.printf("battle %d: %d rounds in %.1f s%n", battleIndex, numRounds, wall);
        roundsOut.close();
        if (fireOut != null) fireOut.close();
        engine.close();
        System.exit(0);
    }
}
