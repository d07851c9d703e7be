package paltorch;

import java.util.HashMap;
import java.util.HashSet;
import java.util.LinkedHashMap;
import java.util.Map;
import java.util.Set;

/**
 * What a PAL robot knows (DESIGN §3.3): radar tracks of the robots it scanned (teammates too), the
 * latest bullet hit it took, its teammates' latest messages; and its Table 2 state. Java twin of
 * paltorch.robots.perception; robots are named by their Robocode names instead of ids.
 */
final class Perception {
    /** A robot's last scan (ScannedRobotEvent): position, heading (rad), velocity, energy, time. */
    static final class Track {
        double x, y, heading, velocity, energy;
        long time;
    }

    final Map<String, Track> tracks = new LinkedHashMap<>(); // known robots, by name (the dead are dropped)
    final Set<String> teammates = new HashSet<>(); // true teammates: the senders of the hello message
    final Set<String> dead = new HashSet<>(); // robots announced dead this round (RobotDeathEvent)
    final Map<String, String> namedTarget = new HashMap<>(); // teammate -> target of its latest broadcast
    final Map<String, Long> namedTime = new HashMap<>(); // teammate -> when that broadcast arrived
    double lastDamage = 0.0; // damage of the latest bullet hit taken (0: never hit)
    String lastShooter = null; // enemy whose bullet hit this robot last
    String urgentAttacker = null; // attacker named by the latest help message
    long urgentTime = Rules.NEVER, normalTime = Rules.NEVER;

    boolean isEnemy(String name) {
        return !teammates.contains(name);
    }

    boolean knows(String name) {
        return name != null && tracks.containsKey(name);
    }

    /** RobotDeathEvent: the track is dropped. */
    void died(String name) {
        dead.add(name);
        tracks.remove(name);
    }

    /** Mean last known position of the known enemies ({@code enemies}) or teammates; null with none. */
    double[] meanPosition(boolean enemies) {
        double sx = 0.0, sy = 0.0;
        int n = 0;
        for (Map.Entry<String, Track> e : tracks.entrySet()) {
            if (isEnemy(e.getKey()) != enemies) continue;
            sx += e.getValue().x;
            sy += e.getValue().y;
            n++;
        }
        return n == 0 ? null : new double[] {sx / n, sy / n};
    }

    /** The known enemy nearest to (x, y), null if none. */
    String closestEnemy(double x, double y) {
        String best = null;
        double bestD = Double.POSITIVE_INFINITY;
        for (Map.Entry<String, Track> e : tracks.entrySet()) {
            if (!isEnemy(e.getKey())) continue;
            double d = Math.hypot(e.getValue().x - x, e.getValue().y - y);
            if (best == null || d < bestD) {
                best = e.getKey();
                bestD = d;
            }
        }
        return best;
    }

    /** The target most often named in the living teammates' latest broadcasts, ties to the most recent. */
    String mostNamedTarget() {
        Map<String, Integer> count = new HashMap<>();
        Map<String, Long> latest = new HashMap<>();
        for (Map.Entry<String, String> e : namedTarget.entrySet()) {
            if (dead.contains(e.getKey())) continue;
            String target = e.getValue();
            count.merge(target, 1, Integer::sum);
            latest.merge(target, namedTime.get(e.getKey()), Math::max);
        }
        String best = null;
        for (String target : count.keySet()) {
            if (best == null) {
                best = target;
                continue;
            }
            int c = count.get(target), cb = count.get(best);
            if (c > cb || (c == cb && latest.get(target) > latest.get(best))) best = target;
        }
        return best;
    }

    /** Table 2 state index in [0, 72) (mixed radix Rules.STATE_RADICES) of a robot at (x, y) now. */
    int table2State(long time, double energy, double x, double y, Settings s) {
        int low = energy <= Rules.LOW_ENERGY ? 1 : 0;
        int big = lastDamage >= s.helpDamage ? 1 : 0;
        int requests = time - urgentTime < s.recentTurns ? 2 : (time - normalTime < s.recentTurns ? 1 : 0);
        double mateSum = 0.0, ex = 0.0, ey = 0.0;
        int mates = 0, enemies = 0;
        for (Map.Entry<String, Track> e : tracks.entrySet()) {
            Track t = e.getValue();
            if (isEnemy(e.getKey())) {
                ex += t.x;
                ey += t.y;
                enemies++;
            } else {
                mateSum += Math.hypot(t.x - x, t.y - y);
                mates++;
            }
        }
        int near = 2;
        if (mates > 0) {
            double mean = mateSum / mates;
            near = mean < Rules.TEAM_NEAR ? 0 : (mean <= Rules.TEAM_FAR ? 1 : 2);
        }
        int grouping = 0;
        if (enemies >= 2) {
            double mx = ex / enemies, my = ey / enemies, spread = 0.0;
            for (Map.Entry<String, Track> e : tracks.entrySet()) {
                if (!isEnemy(e.getKey())) continue;
                double dx = e.getValue().x - mx, dy = e.getValue().y - my;
                spread += dx * dx + dy * dy;
            }
            grouping = Math.sqrt(spread / enemies) >= Rules.ENEMY_SPREAD ? 1 : 0;
        }
        int[] digits = {low, big, requests, near, grouping};
        int index = 0;
        for (int k = 0; k < digits.length; k++) index = index * Rules.STATE_RADICES[k] + digits[k];
        return index;
    }
}
