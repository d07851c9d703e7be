# Battlefield and engine (paltorch.config.ArenaSettings); Robocode 1.9.3.9 defaults.
width: 800                # battlefield width, px (Robocode's default; 400-5000)
height: 600               # battlefield height, px
robots_per_team: 5        # the paper's teams of five
gun_cooling_rate: 0.1     # gun heat lost per turn (Robocode's default)
inactivity_time: 450      # turns without 10 energy of activity before the inactivity zap
round_tail_turns: 0       # [A] turns played after the decisive turn (Robocode plays 150; ED ignores them)
max_round_turns: null     # truncate a round after this many turns (null: never; debug presets use it)
dtype: float64            # float64 (exact to the real engine's traces) or float32
device: cpu               # torch device, e.g. cuda
robocode_names: true      # MyFirstLeader names its team by Robocode 1.9.3.9's numbered names, as in the real engine
backend: null             # engine: numba (compiled, CPU, float64), torch (batched tensors; the CUDA engine), pymunk (reference geometry, slow); null: numba on CPU, torch on CUDA
