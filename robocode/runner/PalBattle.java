/*
 * PalBattle - plays ONE real Robocode battle headless through the public control API
 * (robocode.control.RobocodeEngine + BattleAdaptor) and writes its per-round results as one JSON object.
 * Driven by paltorch.robocode.battle.play_battle, which also prepares the working dir and the JVM options.
 *
 * Build (Robocode 1.9.3.9 from `apt-get install robocode`, Java 17):
 *   javac -cp /usr/share/java/robocode.jar -d OUTDIR PalBattle.java
 * Run:
 *   java -Xmx512M -Djava.awt.headless=true --add-opens ... (paltorch.robocode.tools.JVM_OPTIONS)
 *        -DNOSECURITY=true -DWORKINGDIRECTORY=<wd> -DRANDOMSEED=<seed> -cp /usr/share/java/robocode.jar:OUTDIR \
 *        PalBattle <wd> <selected> <rounds> <out.json> [<width> <height>]
 *   selected: a comma list of robots/teams as the repository names them ("sampleteam.MyFirstTeam",
 *   "pal.PalTeam*" for a development version, "pal.PalTeam 1.0" for a jar's versioned team).
 *
 * Definitions (as RecordRounds.java and DESIGN.md 3.7):
 *   contestant    = a team, or a robot that is in no team (IRobotSnapshot.getContestantIndex()).
 *   decided turn  = the first turn of the round at which the living robots (state != DEAD) all belong to one
 *                   contestant, or none is alive; -1 if the round ended before that (an aborted battle).
 *   winner        = the contestant index of the survivors at the decided turn (0 = the first listed), -1 = draw.
 *   energy_final  = energy at the decided turn for survivors, 0 for robots dead by then.
 *   turns_fought  = the turn at which the robot died if it died by the decided turn, else the decided turn
 *                   (a robot is counted in the turns it was alive at the start of); ed = (energy_final -
 *                   energy_start) / max(turns_fought, 1); team_ed = mean of its robots' ed.
 *   For an undecided round the last turn seen stands in for the decided turn.
 *
 * Robot output: IRobotSnapshot.getOutputStreamSnapshot() holds the text a robot (or Robocode on its behalf,
 * lines starting "SYSTEM:") printed since the previous turn's snapshot; it is accumulated per robot over the
 * battle. A skipped turn is the line "SYSTEM: <short name> skipped turn <turn>" (RobotPeer.checkSkippedTurn,
 * one line per skipped turn); more than 30 in a row stop the robot ("... has not performed any actions in a
 * reasonable amount of time."). Text printed after a round's last turn snapshot shows up in the next round.
 *
 * Exit status: 0 = written; 2 = usage; 3 = a selected name matched no robot or team; 4 = the battle failed.
 * The reason is the last line on stderr.
 */

import robocode.BattleResults;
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
import java.util.regex.Pattern;

public class PalBattle {

    static final int OUTPUT_LIMIT = Integer.getInteger("palbattle.outputLimit", 8000);  // chars kept per robot
    static final int ERROR_LINES_LIMIT = 50;  // error lines kept per robot
    static final Pattern SKIPPED = Pattern.compile("^SYSTEM: .* skipped turn (\\d+)$");
    static final Pattern ERROR = Pattern.compile(
            "(?i)exception|error|not performed any actions|has been stopped|robot disabled|could not load|"
            + "unable to instantiate|skipping robot|security violation|^\\s*at \\S+\\(");

    /** What the battle keeps per robot (robot index = position in the battle, the same every round). */
    static final class RobotLog {
        String name, teamName;
        int contestant;
        int skippedTurns;
        boolean troubled;  // a skipped turn or an error line in this round's output
        long outputChars;
        final StringBuilder output = new StringBuilder();
        final List<String> errors = new ArrayList<>();
        private final StringBuilder partial = new StringBuilder();  // an unfinished last line

        void add(String text) {
            outputChars += text.length();
            if (output.length() < OUTPUT_LIMIT) output.append(text, 0, Math.min(text.length(), OUTPUT_LIMIT - output.length()));
            partial.append(text);
            int nl;
            while ((nl = partial.indexOf("\n")) >= 0) {
                line(partial.substring(0, nl).replace("\r", ""));
                partial.delete(0, nl + 1);
            }
        }

        void flush() {
            if (partial.length() > 0) line(partial.toString());
            partial.setLength(0);
        }

        private void line(String s) {
            if (SKIPPED.matcher(s).matches()) {
                skippedTurns++;
                troubled = true;
            } else if (ERROR.matcher(s).find()) {
                troubled = true;
                if (errors.size() < ERROR_LINES_LIMIT) errors.add(s);
            }
        }
    }

    static String q(String s) {
        if (s == null) return "null";
        StringBuilder b = new StringBuilder("\"");
        for (int i = 0; i < s.length(); i++) {
            char c = s.charAt(i);
            switch (c) {
                case '"': b.append("\\\""); break;
                case '\\': b.append("\\\\"); break;
                case '\n': b.append("\\n"); break;
                case '\r': b.append("\\r"); break;
                case '\t': b.append("\\t"); break;
                default:
                    if (c < 0x20) b.append(String.format("\\u%04x", (int) c));
                    else b.append(c);
            }
        }
        return b.append('"').toString();
    }

    static String num(double d) {
        return Double.isFinite(d) ? Double.toString(d) : "null";
    }

    static IRobotSnapshot[] ordered(ITurnSnapshot s) {
        IRobotSnapshot[] rs = s.getRobots().clone();
        Arrays.sort(rs, Comparator.comparingInt(IRobotSnapshot::getContestantIndex)
                .thenComparingInt(IRobotSnapshot::getRobotIndex));
        return rs;
    }

    static void fail(int status, String message) {
        System.err.println(message);
        System.exit(status);
    }

    public static void main(String[] args) throws Exception {
        if (args.length != 4 && args.length != 6)
            fail(2, "usage: PalBattle <working dir> <selected robots> <rounds> <out.json> [<width> <height>]");
        final File wd = new File(args[0]).getAbsoluteFile();
        final String selected = args[1];
        final int numRounds = Integer.parseInt(args[2]);
        final File outFile = new File(args[3]).getAbsoluteFile();
        final int width = args.length == 6 ? Integer.parseInt(args[4]) : 800;
        final int height = args.length == 6 ? Integer.parseInt(args[5]) : 600;

        long e0 = System.nanoTime();
        RobocodeEngine.setLogMessagesEnabled(false);
        final RobocodeEngine engine = new RobocodeEngine(wd);
        // getLocalRepository drops names it does not know: look each one up alone to name the missing ones.
        List<String> missing = new ArrayList<>();
        for (String name : selected.split(",")) {
            RobotSpecification[] one = engine.getLocalRepository(name.trim());
            if (one == null || one.length == 0) missing.add(name.trim());
        }
        if (!missing.isEmpty()) {
            StringBuilder known = new StringBuilder();
            for (RobotSpecification r : engine.getLocalRepository()) {
                if (known.length() > 0) known.append(", ");
                known.append(r.getNameAndVersion());
            }
            engine.close();
            fail(3, "no robot or team matched " + String.join(", ", missing) + " in " + wd + "/robots (known: " + known + ")");
        }
        final RobotSpecification[] robots = engine.getLocalRepository(selected);
        final long e1 = System.nanoTime();

        final StringBuilder rounds = new StringBuilder();
        final List<String> battleErrors = new ArrayList<>();
        final long[] battleNs = new long[2];
        final long[] roundNs = new long[2];  // start of the current round, sum of round durations
        final long[] totalTurns = new long[1];
        final int[] roundsPlayed = new int[1];
        final RobotLog[][] logs = {null};  // in output order
        final int[][] pos = {null};  // robot index -> output position
        final StringBuilder scores = new StringBuilder();

        engine.addBattleListener(new BattleAdaptor() {
            IRobotSnapshot[] start;  // the round's start snapshot, in output order
            int n;
            int[] deathTurn;
            double[] finalEnergy;
            int decided, winner, lastTurn;
            double[] lastEnergy;

            @Override
            public void onBattleStarted(BattleStartedEvent e) {
                battleNs[0] = System.nanoTime();
            }

            @Override
            public void onRoundStarted(RoundStartedEvent e) {
                roundNs[0] = System.nanoTime();
                start = ordered(e.getStartSnapshot());
                n = start.length;
                if (logs[0] == null) {
                    logs[0] = new RobotLog[n];
                    pos[0] = new int[n];
                    for (int i = 0; i < n; i++) {
                        IRobotSnapshot r = start[i];
                        pos[0][r.getRobotIndex()] = i;
                        RobotLog log = new RobotLog();
                        log.name = r.getName();
                        log.teamName = r.getTeamName();
                        log.contestant = r.getContestantIndex();
                        logs[0][i] = log;
                    }
                }
                for (RobotLog log : logs[0]) log.troubled = false;
                deathTurn = new int[n];
                Arrays.fill(deathTurn, -1);
                finalEnergy = new double[n];
                lastEnergy = new double[n];
                decided = -1;
                winner = -1;
                lastTurn = 0;
            }

            @Override
            public void onTurnEnded(TurnEndedEvent e) {
                ITurnSnapshot s = e.getTurnSnapshot();
                int t = s.getTurn();
                lastTurn = t;
                IRobotSnapshot[] rs = ordered(s);
                int firstAlive = -1;
                boolean oneContestant = true;
                for (int i = 0; i < n; i++) {
                    IRobotSnapshot r = rs[i];
                    String o = r.getOutputStreamSnapshot();
                    if (o != null && !o.isEmpty()) logs[0][pos[0][r.getRobotIndex()]].add(o);
                    lastEnergy[i] = r.getEnergy();
                    if (r.getState() == RobotState.DEAD) {
                        if (deathTurn[i] < 0) deathTurn[i] = t;
                        continue;
                    }
                    if (firstAlive < 0) firstAlive = r.getContestantIndex();
                    else if (r.getContestantIndex() != firstAlive) oneContestant = false;
                }
                if (decided < 0 && oneContestant) {
                    decided = t;
                    winner = firstAlive;
                    for (int i = 0; i < n; i++) finalEnergy[i] = deathTurn[i] < 0 ? rs[i].getEnergy() : 0.0;
                }
            }

            @Override
            public void onRoundEnded(RoundEndedEvent e) {
                roundNs[1] += System.nanoTime() - roundNs[0];
                totalTurns[0] += e.getTurns();
                roundsPlayed[0]++;
                int upTo = decided >= 0 ? decided : lastTurn;
                if (decided < 0)
                    for (int i = 0; i < n; i++) finalEnergy[i] = deathTurn[i] < 0 ? lastEnergy[i] : 0.0;
                StringBuilder b = new StringBuilder();
                b.append("{\"round\": ").append(e.getRound()).append(", \"decided_turn\": ").append(decided)
                 .append(", \"winner\": ").append(winner).append(", \"turns\": ").append(e.getTurns())
                 .append(", \"robots\": [");
                Map<Integer, double[]> teamSum = new TreeMap<>();  // contestant -> {sum of ed, robots}
                for (int i = 0; i < n; i++) {
                    IRobotSnapshot r = start[i];
                    int fought = (deathTurn[i] >= 0 && deathTurn[i] <= upTo) ? deathTurn[i] : upTo;
                    double ed = (finalEnergy[i] - r.getEnergy()) / Math.max(fought, 1);
                    double[] ts = teamSum.computeIfAbsent(r.getContestantIndex(), k -> new double[2]);
                    ts[0] += ed;
                    ts[1] += 1;
                    b.append(i > 0 ? ", " : "").append("{\"name\": ").append(q(r.getName()))
                     .append(", \"team\": ").append(r.getContestantIndex())
                     .append(", \"energy_start\": ").append(num(r.getEnergy()))
                     .append(", \"energy_final\": ").append(num(finalEnergy[i]))
                     .append(", \"turns_fought\": ").append(fought)
                     .append(", \"ed\": ").append(num(ed)).append('}');
                }
                b.append("], \"troubled\": [");
                boolean firstTrouble = true;
                for (int i = 0; i < n; i++) {
                    if (!logs[0][i].troubled) continue;
                    b.append(firstTrouble ? "" : ", ").append(i);
                    firstTrouble = false;
                }
                b.append("], \"team_ed\": [");
                boolean first = true;
                for (double[] ts : teamSum.values()) {
                    b.append(first ? "" : ", ").append(num(ts[0] / ts[1]));
                    first = false;
                }
                b.append("]}");
                rounds.append(rounds.length() > 0 ? ",\n  " : "").append(b);
            }

            @Override
            public void onBattleCompleted(BattleCompletedEvent e) {
                battleNs[1] = System.nanoTime();
                for (BattleResults r : e.getSortedResults()) {
                    scores.append(scores.length() > 0 ? ", " : "").append("{\"name\": ").append(q(r.getTeamLeaderName()))
                          .append(", \"rank\": ").append(r.getRank()).append(", \"score\": ").append(r.getScore())
                          .append(", \"firsts\": ").append(r.getFirsts()).append('}');
                }
            }

            @Override
            public void onBattleError(BattleErrorEvent e) {
                battleErrors.add(e.getError());
                System.err.println("BATTLE ERROR: " + e.getError());
            }
        });

        engine.runBattle(new BattleSpecification(new BattlefieldSpecification(width, height), numRounds, 450, 0.1, 0,
                false, robots), true);
        engine.close();
        if (logs[0] == null || roundsPlayed[0] == 0)
            fail(4, "the battle played no round" + (battleErrors.isEmpty() ? "" : ": " + battleErrors.get(battleErrors.size() - 1)));

        StringBuilder out = new StringBuilder("{\"selected\": ").append(q(selected))
                .append(", \"field\": [").append(width).append(", ").append(height).append(']')
                .append(", \"rounds_requested\": ").append(numRounds)
                .append(", \"engine_s\": ").append(num((e1 - e0) / 1e9))
                .append(", \"battle_s\": ").append(num((battleNs[1] - battleNs[0]) / 1e9))
                .append(", \"in_rounds_s\": ").append(num(roundNs[1] / 1e9))
                .append(", \"total_turns\": ").append(totalTurns[0])
                .append(",\n \"rounds\": [\n  ").append(rounds).append("],\n \"robots\": [");
        for (int i = 0; i < logs[0].length; i++) {
            RobotLog log = logs[0][i];
            log.flush();
            out.append(i > 0 ? ",\n  " : "\n  ").append("{\"index\": ").append(i).append(", \"name\": ").append(q(log.name))
               .append(", \"team\": ").append(log.contestant).append(", \"team_name\": ").append(q(log.teamName))
               .append(", \"skipped_turns\": ").append(log.skippedTurns).append(", \"errors\": [");
            for (int k = 0; k < log.errors.size(); k++) out.append(k > 0 ? ", " : "").append(q(log.errors.get(k)));
            out.append("], \"output_chars\": ").append(log.outputChars).append(", \"output\": ").append(q(log.output.toString())).append('}');
        }
        out.append("],\n \"scores\": [").append(scores).append("], \"battle_errors\": [");
        for (int k = 0; k < battleErrors.size(); k++) out.append(k > 0 ? ", " : "").append(q(battleErrors.get(k)));
        out.append("]}\n");
        File tmp = new File(outFile.getPath() + ".tmp");
        try (Writer w = new OutputStreamWriter(new FileOutputStream(tmp), StandardCharsets.UTF_8)) { w.write(out.toString()); }
        if (!tmp.renameTo(outFile)) fail(4, "cannot write " + outFile);
        System.exit(0);
    }
}
