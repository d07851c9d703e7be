package paltorch;

import java.util.Random;

/**
 * The three tabular Q-learning agents of one robot (DESIGN §3.5-3.6): epsilon-greedy choice with
 * random tie-breaking, Eq. 3 (the personality factor of the running action) and the Eq. 1 update.
 * Java twin of paltorch.compiled.learner (choose_role, learn_role, q_update).
 */
final class Learner {
    final double[][][] q; // [3][S][A] Q-tables, ROLES order; persist across the rounds of a battle
    final double[][] factor; // [3][A] Eq. 3 factor of a base reward >= 0
    final double[][] lossFactor; // [3][A] ... of a negative base reward (learner.reward_adjustment)
    final double alpha, gamma, epsilon;
    final boolean learn;
    final Random random;

    Learner(double[][][] q, double[][] factor, double[][] lossFactor, Settings s, long seed) {
        this.q = q;
        this.factor = factor;
        this.lossFactor = lossFactor;
        this.alpha = s.alpha;
        this.gamma = s.gamma;
        this.epsilon = s.epsilon;
        this.learn = s.learn;
        this.random = new Random(seed);
    }

    /** Epsilon-greedy action of {@code role} in state {@code s}: greedy ties broken uniformly at random. */
    int choose(int role, int s) {
        int n = Rules.NUM_ACTIONS[role];
        double u0 = random.nextDouble();
        double u1 = random.nextDouble();
        if (u0 < epsilon) return Math.min((int) (u1 * n), n - 1);
        double[] row = q[role][s];
        double best = row[0];
        for (int a = 1; a < n; a++) if (row[a] > best) best = row[a];
        int chosen = -1;
        double chosenKey = -1.0;
        for (int a = 0; a < n; a++) {
            if (row[a] != best) continue;
            double key = random.nextDouble();
            if (chosen < 0 || key > chosenKey) {
                chosen = a;
                chosenKey = key;
            }
        }
        return chosen;
    }

    /** Eq. 3 on the base reward, then Eq. 1 in place; a terminal transition does not bootstrap. */
    void update(int role, int s, int a, double base, int sNext, boolean terminal) {
        if (!learn) return;
        double adjusted = base * (base < 0.0 ? lossFactor[role][a] : factor[role][a]);
        double[] next = q[role][sNext];
        double bootstrap = next[0];
        for (int k = 1; k < next.length; k++) if (next[k] > bootstrap) bootstrap = next[k];
        double qsa = q[role][s][a];
        double target = adjusted + gamma * (terminal ? 0.0 : bootstrap);
        q[role][s][a] = qsa + alpha * (target - qsa);
    }
}
