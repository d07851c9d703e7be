# The [A] gunner and radar parameters that docs/reproduction.md suspects for Study II's steep
# energy derivatives; the objective is the distance of each case's last-epoch team ED from the
# paper's Study II range (tune.target). Run it on Study II: `scripts/tune.py tune=tactics experiment=study2`.
# A variation of the model, not the paper's: these values are unstated in the paper.
name: tactics
space:
  tactics:
    fire_power: {low: 0.5, high: 3.0, step: 0.5}
    aim_tolerance_deg: {low: 1.0, high: 10.0, step: 1.0}
    radar_lock_factor: {low: 1.0, high: 3.0, step: 0.5}
    gunner_max_turns: [20, 40, 60, 100]
objectives: [ed_gap]
target: [-0.20, -0.08]    # point/turn: the paper's Study II range
trials: 24
batch: 1                  # tactics are per run: every trial plays its own batch of all the cases
sampler: tpe
