package paltorch;

import robocode.BattleEndedEvent;
import robocode.Bullet;
import robocode.BulletHitBulletEvent;
import robocode.BulletHitEvent;
import robocode.BulletMissedEvent;
import robocode.DeathEvent;
import robocode.HitByBulletEvent;
import robocode.HitRobotEvent;
import robocode.HitWallEvent;
import robocode.MessageEvent;
import robocode.RobocodeFileOutputStream;
import robocode.RobotDeathEvent;
import robocode.ScannedRobotEvent;
import robocode.SkippedTurnEvent;
import robocode.TeamRobot;
import robocode.util.Utils;

import java.io.BufferedOutputStream;
import java.io.DataOutputStream;
import java.io.File;
import java.io.IOException;
import java.io.InputStream;
import java.io.Serializable;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import java.util.Properties;
import java.util.regex.Matcher;
import java.util.regex.Pattern;

/**
 * The PAL robot (Recchia, Chung, Pochiraju 2014) in real Robocode: a TeamRobot with a commander, a
 * driver and a gunner, each a tabular Q-learner whose reward is scaled by its MBTI personality.
 * Java twin of paltorch.robots.programs + paltorch.pal (DESIGN §3.3-3.6); every PAL robot of a team
 * runs this class.
 *
 * Turn cycle: at time t the robot chooses for its idle agents and sets its commands, execute()
 * plays turn t + 1, and then it observes the events of that turn (perception, completions, Eq. 2
 * rewards, Eq. 3 and Eq. 1), as paltorch's programs.commands / after_turn do. Once its team has won
 * it stops acting and learning (Robocode plays a tail of turns after the decisive one); a death is
 * its agents' terminal transition, learned in onDeath. The Q-tables persist across the rounds of a
 * battle (static state) and, with learn=true, are written to the data folder at its end.
 *
 * Which robot it is: Robocode 1.9.3.9 names robot k of a battle (1-based, in the order the teams
 * and their members are listed; a team's first member is its leader) "class (k)" when its class
 * occurs more than once (paltorch.robots.names). In battles of teams of R robots, robot k plays
 * robot (k - 1) % R of team ((k - 1) / R) % T of the data files (T = 1 or 2 teams). Its true
 * teammates are the senders of a hello message at turn 0 (messages reach only teammates), so two
 * PAL teams of this class tell each other apart.
 */
public class PalRobot extends TeamRobot {
    private static final Pattern COPY_NUMBER = Pattern.compile("\\((\\d+)\\)$");
    /** What persists across rounds, by robot name (statics live as long as the battle). */
    private static final Map<String, Learner> LEARNERS = new HashMap<>();
    private static Settings settings;
    private static String version;

    /** A team message (DESIGN §3.3): hello, or the new target and / or the attacker of a cry for help. */
    static final class Note implements Serializable {
        private static final long serialVersionUID = 1L;
        final boolean hello;
        final String target, attacker;

        Note(boolean hello, String target, String attacker) {
            this.hello = hello;
            this.target = target;
            this.attacker = attacker;
        }
    }

    private Learner learner;
    private int team, index;
    private Perception per;
    // programs (paltorch.robots.programs.PalPrograms), per role where they differ
    private final int[] action = new int[Rules.NUM_ROLES];
    private final boolean[] active = new boolean[Rules.NUM_ROLES];
    private final boolean[] choosing = new boolean[Rules.NUM_ROLES];
    private final int[] elapsed = new int[Rules.NUM_ROLES];
    private final double[] energyBegin = new double[Rules.NUM_ROLES];
    private final int[] hits = new int[Rules.NUM_ROLES];
    private final int[] startState = new int[Rules.NUM_ROLES];
    private String target, helpAttacker;
    private boolean lock, driverIdle, gunFired, gunHasAim, over;
    private Bullet gunBullet, firedBullet;
    private int state; // Table 2 state now
    private int skipped;
    // this turn's events
    private final List<ScannedRobotEvent> scans = new ArrayList<>();
    private final List<HitByBulletEvent> hitsTaken = new ArrayList<>();
    private final List<BulletHitEvent> myHits = new ArrayList<>();
    private final List<Bullet> endedBullets = new ArrayList<>();
    private final List<MessageEvent> messages = new ArrayList<>();
    private final List<String> deaths = new ArrayList<>();
    private boolean collided;

    @Override
    public void run() {
        setAdjustGunForRobotTurn(true);
        setAdjustRadarForGunTurn(true);
        setAdjustRadarForRobotTurn(true);
        try {
            load();
        } catch (Exception e) {
            out.println("PAL error: " + e);
            e.printStackTrace(out);
            return;
        }
        per = new Perception();
        for (int r = 0; r < Rules.NUM_ROLES; r++) choosing[r] = true;
        state = per.table2State(getTime(), getEnergy(), getX(), getY(), settings);
        send(new Note(true, null, null));
        while (true) {
            if (!over) commands();
            execute();
            if (!over) afterTurn(false);
        }
    }

    /** The settings and this robot's tables (data files, read once per battle). */
    private void load() throws IOException {
        if (settings == null) {
            version = exportVersion();
            settings = Settings.read(getDataFile(Settings.settingsFile(version)));
        }
        int copy = 1;
        Matcher m = COPY_NUMBER.matcher(getName());
        if (m.find()) copy = Integer.parseInt(m.group(1));
        team = ((copy - 1) / settings.robots) % settings.teams;
        index = (copy - 1) % settings.robots;
        learner = LEARNERS.get(getName());
        if (learner == null) {
            String file = Settings.tablesFile("q", version, team, index);
            double[][][] q = Settings.readTables(getDataFile(file));
            double[][] f = new double[Rules.NUM_ROLES][], lf = new double[Rules.NUM_ROLES][];
            for (int r = 0; r < Rules.NUM_ROLES; r++) {
                f[r] = settings.factors(team, index, Rules.ROLE_NAMES[r], "factor");
                lf[r] = settings.factors(team, index, Rules.ROLE_NAMES[r], "loss_factor");
            }
            learner = new Learner(q, f, lf, settings, battleSeed(copy));
            LEARNERS.put(getName(), learner);
            out.println("PAL loaded " + Settings.settingsFile(version) + " and " + file + ": team " + team
                    + " robot " + index + (settings.learn ? ", learning" : ", greedy") + ", epsilon "
                    + settings.epsilon);
        }
    }

    /**
     * The export's version (robot.version of PalRobot.properties in the jar): the data files carry
     * it in their names, so several exports of this class share Robocode's one data folder of the
     * class (robots/.data/paltorch/PalRobot.data/ in 1.9.3.9) without reading each other's files.
     */
    private String exportVersion() throws IOException {
        Properties p = new Properties();
        try (InputStream in = getClass().getResourceAsStream("PalRobot.properties")) {
            if (in == null) throw new IOException("PalRobot.properties is not beside the class (run the exported jar)");
            p.load(in);
        }
        return p.getProperty("robot.version", "").trim();
    }

    /**
     * The seed of this robot's random numbers in this battle: the export's seed, the robot's copy
     * number and its start position and heading in the first round, which Robocode draws from its
     * own seeded random numbers (-DRANDOMSEED): the same battle seed gives the same numbers, and the
     * battles (replications) of one export draw independent ones.
     */
    private long battleSeed(int copy) {
        long h = settings.seed * 1000003L + copy;
        for (double v : new double[] {getX(), getY(), getHeadingRadians()}) h = h * 31L + Double.doubleToLongBits(v);
        return h;
    }

    private void send(Note note) {
        try {
            broadcastMessage(note);
        } catch (IOException e) {
            out.println("PAL error: message not sent: " + e);
        }
    }

    // ---- the programs at time t (paltorch.compiled.robots.programs.commands) ----

    private void commands() {
        for (int r = 0; r < Rules.NUM_ROLES; r++) {
            if (!choosing[r]) continue;
            action[r] = learner.choose(r, state);
            startState[r] = state;
            active[r] = true;
            elapsed[r] = 0;
            energyBegin[r] = getEnergy();
            hits[r] = 0;
        }
        boolean startCommander = choosing[Rules.COMMANDER];
        if (startCommander) {
            target = chooseTarget(action[Rules.COMMANDER]);
            lock = Rules.LOCKS_RADAR[action[Rules.COMMANDER]];
        }
        setTurnRadarRightRadians(radarTurn());
        String named = startCommander ? target : null;
        if (named != null || helpAttacker != null) send(new Note(false, named, helpAttacker));
        helpAttacker = null;
        if (choosing[Rules.DRIVER]) planMove(action[Rules.DRIVER]);
        if (choosing[Rules.GUNNER]) {
            gunFired = false;
            gunBullet = null;
        }
        gunHasAim = false;
        if (active[Rules.GUNNER]) {
            double[] aim = aimPoint(action[Rules.GUNNER]);
            gunHasAim = aim != null;
            double turn = 0.0;
            boolean fire = false;
            if (aim != null) {
                turn = Utils.normalRelativeAngle(Math.atan2(aim[0] - getX(), aim[1] - getY()) - getGunHeadingRadians());
                fire = !gunFired && getGunHeat() == 0 && Math.abs(turn) <= settings.aimToleranceDeg * Rules.DEGREES_TO_RADIANS;
            }
            setTurnGunRightRadians(turn);
            if (fire) firedBullet = setFireBullet(settings.firePower);
        }
    }

    /** The target a starting commander action picks; unknown or dead: the closest known enemy. */
    private String chooseTarget(int a) {
        String wanted = null;
        if (a == Rules.HELP_ATTACKER) wanted = per.urgentAttacker;
        else if (a == Rules.LAST_SHOOTER) wanted = per.lastShooter;
        else if (a == Rules.TEAMMATES_TARGET) wanted = per.mostNamedTarget();
        return per.knows(wanted) ? wanted : per.closestEnemy(getX(), getY());
    }

    /** Lock: overshoot the target's last known bearing by radar_lock_factor; else sweep for ever. */
    private double radarTurn() {
        if (!(lock && per.knows(target))) return Rules.RADAR_SWEEP;
        Perception.Track t = per.tracks.get(target);
        double bearing = Math.atan2(t.x - getX(), t.y - getY());
        return settings.radarLockFactor * Utils.normalRelativeAngle(bearing - getRadarHeadingRadians());
    }

    /** A starting driver action: setTurnRight + setAhead at once (nothing to move relative to: idle). */
    private void planMove(int a) {
        double wanted;
        double uHeading = learner.random.nextDouble(), uDistance = learner.random.nextDouble();
        driverIdle = false;
        if (a == Rules.ADVANCE || a == Rules.RETREAT) {
            double[] e = per.meanPosition(true);
            if (e == null) {
                stay();
                return;
            }
            double toward = Math.atan2(e[0] - getX(), e[1] - getY());
            wanted = a == Rules.ADVANCE ? toward : toward + Math.PI;
        } else if (a == Rules.SPREAD_OUT) {
            double[] m = per.meanPosition(false);
            if (m == null) {
                stay();
                return;
            }
            wanted = Math.atan2(getX() - m[0], getY() - m[1]);
        } else if (a == Rules.DO_NOT_MOVE) {
            stay();
            return;
        } else {
            wanted = 2.0 * Math.PI * uHeading;
        }
        setTurnRightRadians(Utils.normalRelativeAngle(wanted - getHeadingRadians()));
        setAhead(a == Rules.RANDOM
                ? settings.randomDistanceMin + (settings.randomDistanceMax - settings.randomDistanceMin) * uDistance
                : settings.moveDistance);
    }

    private void stay() {
        setTurnRightRadians(0.0);
        setAhead(0.0);
        driverIdle = true;
    }

    /** The gunner's aim point {x, y}, or null with nothing to aim at. */
    private double[] aimPoint(int a) {
        if (a == Rules.DO_NOT_FIRE) return null;
        if (a == Rules.FIRE_AT_GROUP) return per.meanPosition(true);
        if (!per.knows(target)) return null;
        Perception.Track t = per.tracks.get(target);
        if (a == Rules.FIRE_AT_TARGET) return new double[] {t.x, t.y};
        // LEAD_TARGET: where it is now by linear prediction, then the intercept of a bullet fired now
        double age = Math.max(getTime() - t.time, 0);
        double tx = t.x + t.velocity * age * Math.sin(t.heading);
        double ty = t.y + t.velocity * age * Math.cos(t.heading);
        double speed = Rules.BULLET_SPEED_BASE - Rules.BULLET_SPEED_PER_POWER * settings.firePower;
        double vx = t.velocity * Math.sin(t.heading), vy = t.velocity * Math.cos(t.heading);
        double dx = tx - getX(), dy = ty - getY();
        double qa = vx * vx + vy * vy - speed * speed; // < 0
        double qb = 2.0 * (dx * vx + dy * vy);
        double qc = dx * dx + dy * dy;
        double disc = Math.max(qb * qb - 4.0 * qa * qc, 0.0);
        double tHit = (-qb - Math.sqrt(disc)) / (2.0 * qa);
        double lx = tx + vx * tHit, ly = ty + vy * tHit;
        double w = getBattleFieldWidth(), h = getBattleFieldHeight();
        lx = Math.min(Math.max(lx, Rules.ROBOT_HALF_WIDTH), w - Rules.ROBOT_HALF_WIDTH);
        ly = Math.min(Math.max(ly, Rules.ROBOT_HALF_WIDTH), h - Rules.ROBOT_HALF_WIDTH);
        return new double[] {lx, ly};
    }

    // ---- after the turn (paltorch.compiled.robots.programs.after_turn) ----

    /** Perception, completions, Eq. 2 rewards and learning on the events of the turn just played. */
    private void afterTurn(boolean died) {
        long t = getTime();
        double x = getX(), y = getY(), heading = getHeadingRadians();
        for (MessageEvent e : messages) { // hellos first: they name the true teammates
            if (e.getMessage() instanceof Note && ((Note) e.getMessage()).hello) per.teammates.add(e.getSender());
        }
        for (ScannedRobotEvent e : scans) {
            Perception.Track tr = per.tracks.computeIfAbsent(e.getName(), k -> new Perception.Track());
            double angle = heading + e.getBearingRadians();
            tr.x = x + e.getDistance() * Math.sin(angle);
            tr.y = y + e.getDistance() * Math.cos(angle);
            tr.heading = e.getHeadingRadians();
            tr.velocity = e.getVelocity();
            tr.energy = e.getEnergy();
            tr.time = t;
        }
        for (String name : deaths) per.died(name);
        // bullet hits taken: the largest of this turn's counts; the last enemy hit names the shooter
        double largest = -1.0;
        for (HitByBulletEvent e : hitsTaken) {
            double damage = robocode.Rules.getBulletDamage(e.getPower());
            largest = Math.max(largest, damage);
            if (per.isEnemy(e.getName())) {
                per.lastShooter = e.getName();
                if (damage >= settings.helpDamage) helpAttacker = e.getName();
            }
        }
        if (largest >= 0.0) per.lastDamage = largest;
        boolean gotHelp = false, gotTarget = false;
        for (MessageEvent e : messages) {
            if (!(e.getMessage() instanceof Note) || !per.teammates.contains(e.getSender())) continue;
            Note n = (Note) e.getMessage();
            if (n.hello) continue;
            if (n.attacker != null && !gotHelp) {
                gotHelp = true;
                per.urgentAttacker = n.attacker;
            }
            if (n.target != null) {
                gotTarget = true;
                per.namedTarget.put(e.getSender(), n.target);
                per.namedTime.put(e.getSender(), t);
            }
        }
        if (gotHelp) per.urgentTime = t;
        if (gotTarget) per.normalTime = t;
        int hitsEnemy = 0, hitsTeammate = 0;
        for (BulletHitEvent e : myHits) {
            if (per.isEnemy(e.getName())) hitsEnemy++;
            else hitsTeammate++;
        }
        // the gunner's bullet
        if (firedBullet != null && active[Rules.GUNNER]) {
            gunBullet = firedBullet;
            gunFired = true;
        }
        firedBullet = null;
        boolean ended = gunBullet != null && endedBullets.contains(gunBullet);
        int livingMates = 0;
        for (String mate : per.teammates) if (!per.dead.contains(mate)) livingMates++;
        boolean won = !died && getOthers() - livingMates <= 0 && t > 1;
        boolean terminal = died || won;
        double energy = died ? 0.0 : getEnergy();
        boolean[] completed = new boolean[Rules.NUM_ROLES];
        boolean anyCompleted = false;
        for (int r = 0; r < Rules.NUM_ROLES; r++) {
            if (!active[r]) continue;
            elapsed[r]++;
            hits[r] += r == Rules.DRIVER ? hitsTeammate : hitsEnemy;
            boolean done;
            if (r == Rules.COMMANDER) {
                done = elapsed[r] >= settings.commanderTurns || (target != null && per.dead.contains(target));
            } else if (r == Rules.DRIVER) {
                done = driverIdle ? elapsed[r] >= settings.idleTurns
                        : (getDistanceRemaining() == 0 && getTurnRemainingRadians() == 0) || collided
                        || elapsed[r] >= settings.driverMaxTurns;
            } else {
                boolean idle = action[r] == Rules.DO_NOT_FIRE || (!gunFired && !gunHasAim);
                done = ended || elapsed[r] >= settings.gunnerMaxTurns || (idle && elapsed[r] >= settings.idleTurns);
            }
            completed[r] = done || terminal;
            anyCompleted |= completed[r];
        }
        state = per.table2State(t, energy, x, y, settings);
        for (int r = 0; r < Rules.NUM_ROLES; r++) {
            if (completed[r]) {
                double sign = r == Rules.DRIVER ? -1.0 : 1.0;
                double base = energy - energyBegin[r] + sign * Rules.HIT_REWARD_SCALE * hits[r];
                learner.update(r, startState[r], action[r], base, state, terminal);
                active[r] = false;
            }
            choosing[r] = !active[r] && !terminal;
        }
        if (terminal) over = true;
        scans.clear();
        hitsTaken.clear();
        myHits.clear();
        endedBullets.clear();
        messages.clear();
        deaths.clear();
        collided = false;
    }

    // ---- events: buffered, and handled together after the turn ----

    @Override
    public void onScannedRobot(ScannedRobotEvent e) {
        scans.add(e);
    }

    @Override
    public void onHitByBullet(HitByBulletEvent e) {
        hitsTaken.add(e);
    }

    @Override
    public void onBulletHit(BulletHitEvent e) {
        myHits.add(e);
        endedBullets.add(e.getBullet());
    }

    @Override
    public void onBulletMissed(BulletMissedEvent e) {
        endedBullets.add(e.getBullet());
    }

    @Override
    public void onBulletHitBullet(BulletHitBulletEvent e) {
        endedBullets.add(e.getBullet());
    }

    @Override
    public void onHitWall(HitWallEvent e) {
        collided = true;
    }

    @Override
    public void onHitRobot(HitRobotEvent e) {
        collided = true;
    }

    @Override
    public void onMessageReceived(MessageEvent e) {
        messages.add(e);
    }

    @Override
    public void onRobotDeath(RobotDeathEvent e) {
        deaths.add(e.getName());
    }

    @Override
    public void onDeath(DeathEvent e) {
        if (!over && learner != null) afterTurn(true);
    }

    @Override
    public void onSkippedTurn(SkippedTurnEvent e) {
        skipped++;
        out.println("PAL skipped turn " + e.getSkippedTurn() + " (" + skipped + " this round)");
    }

    @Override
    public void onBattleEnded(BattleEndedEvent e) {
        if (settings == null || !settings.learn || learner == null) return;
        String name = Settings.tablesFile("learned", version, team, index);
        File file = getDataFile(name);
        try (DataOutputStream o = new DataOutputStream(new BufferedOutputStream(new RobocodeFileOutputStream(file)))) {
            for (double[][] table : learner.q)
                for (double[] row : table)
                    for (double v : row) o.writeDouble(v);
            out.println("PAL wrote " + name);
        } catch (IOException ex) {
            out.println("PAL error: " + name + " not written: " + ex);
        }
    }
}
