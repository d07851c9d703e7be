"""``BattleEnv``: B Robocode battles of two teams as one TorchRL ``EnvBase`` (DESIGN §2, §4).

One env step is one Robocode turn of every battle. Team 0 is a PAL team; team 1 is the opponent,
``"static"`` (the MyFirstTeam port, whose agents are never asked to act) or ``"learning"`` (a
second PAL team), chosen per battle so that one batch can mix both. Each role is a group
``[B, T, R]`` (T = 2 teams, R robots per team) with:

- ``observation``: Table 2 state (Categorical 72), the same for a robot's three agents;
- ``features`` ``[B, T, R, F]`` float32 (only with ``observation="features"``): what the robot knows
  through Robocode's API at this turn, ``paltorch.robots.features`` (F = 131 for R = 5);
- ``mask``: the agent chooses a new action at this step (its previous action completed);
- ``action``: Categorical 4 / 5 / 4. **Actions of agents whose mask is False are ignored**: a
  running action goes on until it completes;
- ``reward`` ``[B, T, R, 1]``: the Eq. 2 base reward of an action that completed in this step,
  0 otherwise;
- ``completed`` / ``terminal``: the action ended at this step / because the robot died or the
  round was decided (no bootstrap);
- ``running_action``: the action in force during this step (the one that completed, where
  ``completed``), whatever the policy wrote for busy agents.

``robots`` ``[B, T, R]`` holds per-robot round figures for metrics (energy now, alive, start energy,
energy at the decisive turn (0 for the dead), turns fought until death or the decision, shots,
hits on enemies and on teammates). Root ``done`` / ``terminated`` ``[B, 1]`` mark the end of a round
(after the optional tail); ``truncated`` marks a round cut at ``max_round_turns``. A reset
(partial through ``"_reset"``) starts the next round of those battles only; Q-tables are not the
env's business. The battles' random streams come from ``seed`` and ``battle_ids``; the global torch
RNG is never used.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from paltorch.arena import ArenaConfig, ArenaState, make_geometry, start_round, step
from paltorch.arena.config import default_backend
from paltorch.robots.features import num_features, robot_features
from paltorch.robots.lineup import Lineup, check_kinds
from paltorch.robots.perception import NUM_STATES, Perception
from paltorch.robots.programs import NUM_ACTIONS, ROLES, PalPrograms
from paltorch.robots.sample_team import SampleTeamPrograms
from paltorch.robots.tactics import Tactics

OPPONENTS = ("static", "learning")
OBSERVATIONS = ("table2", "features")  # env.observation: the Table 2 index only, or the feature vector too
NUM_TEAMS = 2
ROUND_FIGURES = ("energy_start", "energy_final", "turns_fought", "shots", "hits", "teammate_hits")  # "robots" group


class BattleEnv(EnvBase):
    """B battles of PAL team 0 against opponent team 1; one step = one turn (see the module docstring).

    Args:
        num_battles: B.
        opponent: ``"static"``, ``"learning"``, or one of them per battle.
        tactics: ``Tactics`` or a mapping of its keys (DESIGN [A] defaults).
        robots_per_team: R (the paper: 5). Robot 0 of each team is its leader.
        width: the arena's width, and likewise ``height``, ``gun_cooling_rate``,
            ``inactivity_time``, ``round_tail_turns`` (``ArenaConfig``; the paper: Robocode
            defaults, no tail).
        max_round_turns: cut a round after this many turns (``truncated``); None = never.
        dtype: ``"float64"`` (trace-exact arena) or ``"float32"``.
        device: torch device.
        seed: seed of the battles' random streams.
        battle_ids: ``[B]`` ids of the battles in the experiment (default ``0..B-1``); a battle's
            numbers depend only on (seed, battle id), not on the rest of the batch.
        robocode_names: the static opponent's leader tells its teammates by Robocode 1.9.3.9's
            numbered robot names, as in real Robocode (it then reports its own droids as enemies:
            ``paltorch/robots/names.py``); False gives it the true teams.
        backend: the engine: ``"numba"`` (the compiled per-battle engine, ``paltorch/compiled``;
            CPU, float64), ``"torch"`` (the batched tensor engine, the reference and the one for
            CUDA) or ``"pymunk"`` (the torch engine with the pymunk reference geometry; slow, for
            checking). None (default): numba on the CPU, torch elsewhere. Specs, keys and semantics
            are the same on every backend; numba processes robots and bullets one at a time as
            Robocode does, torch resolves simultaneous contacts together (``paltorch/arena/step.py``).
        observation: ``"table2"`` (each group's ``observation``, the Table 2 index) or
            ``"features"`` (also ``features``, the robot's feature vector; ``env.observation``).
    """

    def __init__(
        self,
        num_battles: int = 1,
        opponent: str | Sequence[str] = "static",
        tactics: Tactics | dict | None = None,
        robots_per_team: int = 5,
        width: int = 800,
        height: int = 600,
        gun_cooling_rate: float = 0.1,
        inactivity_time: int = 450,
        round_tail_turns: int = 0,
        max_round_turns: int | None = None,
        dtype: str = "float64",
        device: str | torch.device = "cpu",
        seed: int = 0,
        battle_ids: torch.Tensor | Sequence[int] | None = None,
        robocode_names: bool = True,
        backend: str | None = None,
        observation: str = "table2",
    ) -> None:
        if observation not in OBSERVATIONS:
            raise ValueError(f"env.observation must be one of {list(OBSERVATIONS)}, got {observation!r}")
        self.observation = observation
        if isinstance(robots_per_team, bool) or int(robots_per_team) != robots_per_team or robots_per_team < 1:
            raise ValueError(f"robots_per_team must be an integer >= 1, got {robots_per_team!r}")
        if max_round_turns is not None and (int(max_round_turns) != max_round_turns or max_round_turns < 1):
            raise ValueError(f"max_round_turns must be an integer >= 1 or None, got {max_round_turns!r}")
        b, r = int(num_battles), int(robots_per_team)
        n = NUM_TEAMS * r
        backend = default_backend(str(device)) if backend is None else backend
        self.backend = backend
        self.arena_config = ArenaConfig(
            num_battles=b, width=width, height=height, teams=[0] * r + [1] * r, gun_cooling_rate=gun_cooling_rate,
            inactivity_time=inactivity_time, round_tail_turns=round_tail_turns, dtype=dtype, device=str(device),
            seed=seed, backend=backend,
        )  # fmt: skip
        self.geometry = make_geometry(backend)
        self.tactics = tactics if isinstance(tactics, Tactics) else Tactics.from_dict(tactics)
        self.opponents = check_kinds("opponent", opponent, b, OPPONENTS)
        super().__init__(device=device, batch_size=torch.Size([b]))
        self.num_battles, self.robots_per_team, self.num_robots = b, r, n
        self.max_round_turns = max_round_turns
        self.float_dtype = self.arena_config.torch_dtype
        self.seed = int(seed)
        dev = self.device
        ids = torch.arange(b) if battle_ids is None else torch.as_tensor(battle_ids, dtype=torch.int64)
        if ids.shape != (b,):
            raise ValueError(f"battle_ids must have {b} entries, got shape {tuple(ids.shape)}")
        self.battle_ids = ids.to(dev)
        team1 = ["sample_team" if o == "static" else "pal" for o in self.opponents]
        self.lineup = Lineup.build((["pal"] * b, team1), r, dev, robocode_names=robocode_names)
        self.scripted = self.lineup.scripted  # [B, N] robots run by the sample team
        self.pal = PalPrograms(b, n, self.tactics, self.float_dtype, dev)
        self.sample = SampleTeamPrograms(b, n, self.float_dtype, dev, self.lineup.believed_mate)
        self._state: ArenaState | None = None  # torch backends: the arena after the last turn
        self._events = None  # torch backends: TurnEvents of the last turn
        self._compiled = None  # numba: the CompiledBattles holding every buffer of the battles
        self._choose = {role: torch.zeros(b, n, dtype=torch.bool, device=dev) for role in ROLES}
        self._round_stats: dict[str, torch.Tensor] = {}
        self._winner = torch.zeros(b, dtype=torch.int64, device=dev)  # [B] 0 none/draw, 1 team 0, 2 team 1
        self._make_specs()

    @property
    def state(self) -> ArenaState | None:
        """The arena after the last turn (read-only for users; with numba, views of the engine's buffers)."""
        return self._compiled.state if self._compiled is not None else self._state

    @state.setter
    def state(self, value: ArenaState | None) -> None:
        self._state = value

    @property
    def last_events(self):
        """``TurnEvents`` of the last turn (with numba, views of buffers the next step overwrites)."""
        return self._compiled.events if self._compiled is not None else self._events

    # ---------------------------------------------------------------- specs
    def _make_specs(self) -> None:
        b, r, dev = self.num_battles, self.robots_per_team, self.device
        shape = (b, NUM_TEAMS, r)
        boolean = lambda: Categorical(2, shape=shape, dtype=torch.bool, device=dev)  # noqa: E731
        obs, act, rew = {}, {}, {}
        for role in ROLES:
            obs[role] = Composite(
                observation=Categorical(NUM_STATES, shape=shape, dtype=torch.int64, device=dev),
                mask=boolean(), completed=boolean(), terminal=boolean(),
                running_action=Categorical(NUM_ACTIONS[role], shape=shape, dtype=torch.int64, device=dev),
                shape=shape, device=dev,
            )  # fmt: skip
            if self.observation == "features":
                obs[role]["features"] = Unbounded(shape=(*shape, num_features(r)), dtype=torch.float32, device=dev)
            act[role] = Composite(
                action=Categorical(NUM_ACTIONS[role], shape=shape, dtype=torch.int64, device=dev),
                shape=shape,
                device=dev,
            )
            rew[role] = Composite(
                reward=Unbounded(shape=(*shape, 1), dtype=self.float_dtype, device=dev), shape=shape, device=dev
            )
        fl = lambda: Unbounded(shape=shape, dtype=self.float_dtype, device=dev)  # noqa: E731
        it = lambda: Unbounded(shape=shape, dtype=torch.int64, device=dev)  # noqa: E731
        obs["robots"] = Composite(
            energy=fl(), energy_start=fl(), energy_final=fl(), alive=boolean(), turns_fought=it(), shots=it(), hits=it(),
            teammate_hits=it(), shape=shape, device=dev,
        )  # fmt: skip
        root = (b, 1)
        obs["round"] = Unbounded(shape=root, dtype=torch.int64, device=dev)
        obs["turn"] = Unbounded(shape=root, dtype=torch.int64, device=dev)
        obs["winner"] = Categorical(NUM_TEAMS + 1, shape=root, dtype=torch.int64, device=dev)  # team + 1, 0 = none
        self.observation_spec = Composite(obs, shape=(b,), device=dev)
        self.action_spec = Composite(act, shape=(b,), device=dev)
        self.reward_spec = Composite(rew, shape=(b,), device=dev)
        self.done_spec = Composite(
            done=Categorical(2, shape=root, dtype=torch.bool, device=dev),
            terminated=Categorical(2, shape=root, dtype=torch.bool, device=dev),
            truncated=Categorical(2, shape=root, dtype=torch.bool, device=dev),
            shape=(b,), device=dev,
        )  # fmt: skip

    # ---------------------------------------------------------------- helpers
    def _features(self, perception: Perception) -> torch.Tensor:
        """``[B, T, R, F]`` float32 feature vectors of the robots after the last turn (a new tensor)."""
        cfg = self.arena_config
        return self._grouped(robot_features(perception, self.state, float(cfg.width), float(cfg.height)))

    def _grouped(self, t: torch.Tensor) -> torch.Tensor:
        """``[B, N, ...] -> [B, T, R, ...]``."""
        return t.reshape(self.num_battles, NUM_TEAMS, self.robots_per_team, *t.shape[2:])

    def _flat(self, t: torch.Tensor) -> torch.Tensor:
        """``[B, T, R] -> [B, N]``."""
        return t.reshape(self.num_battles, self.num_robots)

    def _start_stats(self, mask: torch.Tensor) -> None:
        s, m = self.state, mask[:, None]
        izeros = torch.zeros_like(s.team)
        fresh = {
            "energy_start": s.energy, "energy_final": s.energy, "turns_fought": izeros, "shots": izeros,
            "hits": izeros, "teammate_hits": izeros,
        }  # fmt: skip
        if not self._round_stats:
            self._round_stats = {k: v.clone() for k, v in fresh.items()}
        else:
            self._round_stats = {k: torch.where(m, fresh[k], self._round_stats[k]) for k, v in fresh.items()}

    def _output(self, report=None, done=None, truncated=None, reset=None) -> TensorDict:
        """The step's (``report``) or a reset's output; ``reset [B]``: the battles a reset restarted."""
        s, b, r, dev = self.state, self.num_battles, self.robots_per_team, self.device
        shape = (b, NUM_TEAMS, r)
        pal_agent = ~self.scripted
        state_index = self.pal.observation(s) if report is None else report.state_index
        out = {}
        false = torch.zeros(shape, dtype=torch.bool, device=dev)
        features = self._features(self.pal.perception) if self.observation == "features" else None
        for role in ROLES:
            if report is None:  # a (partial) reset: only the restarted battles' agents all choose anew
                fresh = s.alive & ~s.round_over[:, None] & pal_agent
                self._choose[role] = torch.where(reset[:, None], fresh, self._choose[role])
            else:
                self._choose[role] = report.choose[role] & pal_agent
            group = {
                "observation": self._grouped(state_index),
                "mask": self._grouped(self._choose[role]),
                "completed": false if report is None else self._grouped(report.completed[role] & pal_agent),
                "terminal": false if report is None else self._grouped(report.terminal[role] & pal_agent),
                "running_action": self._grouped(self.pal.action[role]),
            }
            if report is not None:
                group["reward"] = self._grouped(torch.where(pal_agent, report.reward[role], 0.0))[..., None]
            if features is not None:  # one tensor for the three roles (read-only)
                group["features"] = features
            out[role] = TensorDict(group, batch_size=shape, device=dev)
        robots = {k: self._grouped(v) for k, v in self._round_stats.items()}
        robots["energy"], robots["alive"] = self._grouped(s.energy), self._grouped(s.alive)
        out["robots"] = TensorDict(robots, batch_size=shape, device=dev)
        out["round"], out["turn"], out["winner"] = s.round[:, None], s.time[:, None], self._winner[:, None].clone()
        if done is None:
            done = truncated = torch.zeros(b, 1, dtype=torch.bool, device=dev)
        out["done"], out["terminated"], out["truncated"] = done | truncated, done, truncated
        return TensorDict(out, batch_size=(b,), device=dev)

    # ---------------------------------------------------------------- EnvBase API
    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDict:
        b, dev = self.num_battles, self.device
        mask = None if tensordict is None else tensordict.get("_reset", None)
        mask = torch.ones(b, dtype=torch.bool, device=dev) if mask is None else mask.reshape(b).to(dev)
        if self.backend == "numba":
            return self._reset_compiled(mask)
        if self.state is None:
            self.state = self.lineup.new_state(self.arena_config, self.seed, self.battle_ids)
            mask = torch.ones(b, dtype=torch.bool, device=dev)
        else:
            self.state = start_round(self.state, mask)
        self._winner = torch.where(mask, 0, self._winner)
        self.pal.start_round(mask)
        self.sample.start_round(mask, self.state)
        self._start_stats(mask)
        return self._output(reset=mask)

    def _step(self, tensordict: TensorDictBase) -> TensorDict:
        if self.backend == "numba":
            return self._step_compiled(tensordict)
        s = self.state
        actions = {role: self._flat(tensordict.get((role, "action"))) for role in ROLES}
        commands = self.lineup.merge(self.sample.commands(s), self.pal.commands(s, actions, self._choose))
        self.state, events = step(s, commands, validate=False, geometry=self.geometry)
        self._events = events
        report = self.pal.after_turn(self.state, self.lineup.pal_view(events))
        team = events.winner_team  # decided: the surviving team's id (0 or R), -1 for a draw
        code = torch.where(team < 0, 0, torch.where(team == 0, 1, 2))
        self._winner = torch.where(events.round_decided, code, self._winner)
        self.sample.after_turn(self.state, events)
        st = self._round_stats
        fought = s.alive & ~s.round_over[:, None]  # alive during this turn, before the decision
        st["turns_fought"] = st["turns_fought"] + fought.to(torch.int64)
        st["energy_final"] = torch.where(
            s.round_over[:, None], st["energy_final"], self.state.energy
        )  # frozen at the decision
        st["shots"] = st["shots"] + events.fired.to(torch.int64)
        st["hits"] = st["hits"] + report.hits_enemy
        st["teammate_hits"] = st["teammate_hits"] + report.hits_teammate
        done = self.state.round_done[:, None]
        truncated = torch.zeros_like(done)
        if self.max_round_turns is not None:
            truncated = ~done & (self.state.time[:, None] >= self.max_round_turns)
        return self._output(report, done, truncated)

    def _set_seed(self, seed: int | None) -> None:
        """New battles from ``seed`` at the next reset (round 0, fresh random streams)."""
        self.seed = 0 if seed is None else int(seed)
        self.state = None
        self._compiled = None

    # ---------------------------------------------------------------- the compiled engine (numba)
    def _reset_compiled(self, mask: torch.Tensor) -> TensorDict:
        if self._compiled is None:  # round 0 of new battles, built by the torch code once, then compiled
            from paltorch.compiled.engine import CompiledBattles  # numba is imported only when used

            # self.pal / self.sample never run on this backend: fresh programs, copied into the buffers
            self._compiled = CompiledBattles(
                self.lineup.new_state(self.arena_config, self.seed, self.battle_ids), self.pal, self.sample,
                self.scripted, self.tactics, self.max_round_turns,
            )  # fmt: skip
            mask = torch.ones_like(mask)
        self._compiled.reset(mask.numpy())
        return self._output_compiled(step=False)

    def _step_compiled(self, tensordict: TensorDictBase) -> TensorDict:
        actions = self._compiled.env.actions  # [3, B, N] read where the agents choose
        for i, role in enumerate(ROLES):
            actions[i] = tensordict.get((role, "action")).reshape(self.num_battles, self.num_robots).numpy()
        self._compiled.step()
        return self._output_compiled(step=True)

    def _output_compiled(self, step: bool) -> TensorDict:
        """The output TensorDict from the engine's buffers (copies: the next call overwrites them)."""
        c, b, r = self._compiled, self.num_battles, self.robots_per_team
        shape = (b, NUM_TEAMS, r)
        copy = lambda a: torch.from_numpy(a.copy())  # noqa: E731
        group = lambda a: copy(a).view(shape)  # noqa: E731  [B, N] -> [B, T, R]
        rep, env, st = c.rep, c.env, c.st
        state_index = group(rep.state_index)
        features = None
        if self.observation == "features":  # [B, T, R, F] from the compiled twin of robot_features
            cfg = self.arena_config
            features = torch.from_numpy(c.features(cfg.width, cfg.height)).view(b, NUM_TEAMS, r, -1)
        out = {}
        for i, role in enumerate(ROLES):
            g = {
                "observation": state_index if i == 0 else state_index.clone(),
                "mask": group(env.choosing[i]),
                "completed": group(rep.completed[i]),
                "terminal": group(rep.terminal[i]),
                "running_action": group(c.pal.action[i]),
            }
            if step:
                g["reward"] = group(rep.reward[i])[..., None]
            if features is not None:  # one tensor for the three roles (read-only: [B, T, R, F] float32)
                g["features"] = features
            out[role] = TensorDict(g, batch_size=shape, device=self.device)
        robots = {k: group(getattr(env, k)) for k in ROUND_FIGURES}
        robots["energy"], robots["alive"] = group(st.energy), group(st.alive)
        out["robots"] = TensorDict(robots, batch_size=shape, device=self.device)
        out["round"], out["turn"] = copy(st.round)[:, None], copy(st.time)[:, None]
        out["winner"] = copy(env.winner)[:, None]
        done = copy(env.done)[:, None] if step else torch.zeros(b, 1, dtype=torch.bool)
        truncated = copy(env.truncated)[:, None] if step else torch.zeros(b, 1, dtype=torch.bool)
        out["done"], out["terminated"], out["truncated"] = done | truncated, done, truncated
        return TensorDict(out, batch_size=(b,), device=self.device)
