# paltorch's primary config: one case of the paper by default (DESIGN §5).
# Compose with overrides, e.g. `python scripts/train.py commander=FN opponent=learning`.
defaults:
  - train_schema          # typed schema (paltorch.config.TrainConfig), registered by scripts/train.py
  - _self_                # before the groups, so that presets (experiment, debug, sweep) override the values below
  - arena: default        # battlefield and engine settings
  - commander: none       # personality of the PAL team's commanders: none, TS, TN, FS, FN
  - driver: none          # personality of the drivers
  - gunner: none          # personality of the gunners
  - opponent: static      # static (Study I, MyFirstTeam) or learning (Study II)
  - learner: default      # Eq. 1 Q-learning: alpha, gamma, epsilon
  - training: default     # the training loop: fused (compiled) or torchrl
  - tactics: default      # the [A] parameters of the robot programs
  - experiment: single    # single, paper, study1, study2, future_work
  - logger: default       # TensorBoard, checkpoints, progress bar
  - case: null            # one of the 12 role x personality cases, e.g. case=commander_FN
  - debug: null           # debug=fast: a tiny preset for tests and CI

seed: 0                   # seed of every random stream (start positions, programs, exploration)
threads: null             # threads of torch and of the compiled engine (null: torch's default; joblib workers use 1)
resume: false             # true: continue the run in hydra.run.dir; or a run folder to continue
run_name: ${case_name:}   # folder name of the run: the case's name, e.g. static-C_FN-D_none-G_none
out_dir: ${hydra:runtime.output_dir}  # where results go (Hydra's output folder)
output_root: outputs      # parent of single runs and experiments: <output_root>/<run_name>/seed<seed>
multirun_root: multirun   # parent of multirun sweeps

hydra:
  run:
    dir: ${output_root}/${run_name}/seed${seed}   # stable: a finished run there is never overwritten
  sweep:
    dir: ${multirun_root}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${run_name}
  job:
    chdir: false
