package probe;

import robocode.ScannedRobotEvent;
import robocode.TeamRobot;
import robocode.util.Utils;

/** A probe team's leader for paltorch's harness tests: prints a line, sleeps 150 ms at turn 30 of the first
 *  round (a skipped turn under a 50 ms CPU constant), and shoots the nearest enemy. */
public class Leader extends TeamRobot {
    @Override
    public void run() {
        System.out.println("probe: leader " + getName() + " round " + getRoundNum());
        setAdjustGunForRobotTurn(true);
        setAdjustRadarForGunTurn(true);
        while (true) {
            if (getRoundNum() == 0 && getTime() == 30) {
                try { Thread.sleep(150); } catch (InterruptedException e) { return; }
            }
            if (getRadarTurnRemainingRadians() == 0) setTurnRadarRightRadians(Double.POSITIVE_INFINITY);
            execute();
        }
    }

    @Override
    public void onScannedRobot(ScannedRobotEvent e) {
        if (isTeammate(e.getName())) return;
        double bearing = getHeadingRadians() + e.getBearingRadians();
        setTurnGunRightRadians(Utils.normalRelativeAngle(bearing - getGunHeadingRadians()));
        if (getGunHeat() == 0) setFire(3);
    }
}
