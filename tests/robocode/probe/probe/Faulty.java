package probe;

import robocode.Droid;
import robocode.TeamRobot;

/** A probe team's droid for paltorch's harness tests: throws an exception at turn 20 of every round. */
public class Faulty extends TeamRobot implements Droid {
    @Override
    public void run() {
        while (true) {
            if (getTime() == 20) throw new IllegalStateException("probe boom in round " + getRoundNum());
            execute();
        }
    }
}
