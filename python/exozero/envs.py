"""Gymnasium-API environments over exozero's co-simulation world (the C++ core: python/src/).

"gain": the aitsmc gain-policy environment of `exozero train` (scenarios::TrainingEnv), driven
exactly as the C++ PPO drives it: the raw action u (R^3, or R^15 per joint) goes through the
same sigmoid map to the gains [K1, K2, K3] (info["gains"]); u = 0 is the centre of the bounds,
the fixed gains of aitsmc's parameters (the tuned itsmc). action_space is the finite box
[-GAIN_ACTION_BOUND, GAIN_ACTION_BOUND] = [-ln 999, ln 999] per axis, which the sigmoid maps onto
99.8 % of each gain's range (lo + 0.001 (hi - lo) to hi - 0.001 (hi - lo)): what learners that
clip or squash into the box need. An action outside the box is still accepted and mapped the
same way (the C++ PPO's Gaussian samples are not clipped). Observation: the policy frame
[E (5, N m), s (5, N m), q (5, rad), q' (5, rad/s)]. Reward per step (one policy period):
-(sum_j |E_j|^2 dt + w_CE |u_j|^2 dt + w_ch |u_j - u_j-1| / T), E the TRUE interaction torque,
minus failure_penalty when a protective stop or a diverged world ends the episode (terminated).
The end of the episode's time is truncated=True.

"torque": the action is the five joint torques [N m] (Box of the torque limits), held for one
action period and run through the same safety layer as every controller (out-of-range values are
clipped by it; a protective stop ends the episode). Observation: what a controller sees,
[q (5, rad), q' (5, rad/s), tau_int measured (5, N m)]. Same reward form.
"""
import math
import os

import numpy as np

from . import _args, _core, spaces

_OPTIONS = {
    # key: (kinds, what it is)
    "config": (("gain", "torque"), "a training configuration file (exozero train's)"),
    "overrides": (("gain", "torque"), "scenario overrides {key: value} (as --set)"),
    "episode_duration": (("gain", "torque"), "[s]"),
    "layout": (("gain",), "shared | per_joint"),
    "randomize": (("gain", "torque"), "domain randomisation on/off"),
    "population_seed": (("gain", "torque"), "subjects are sample(population_seed, index)"),
    "subject_pool": (("gain", "torque"), "subject indices in [0, pool); 0 = unbounded"),
    "ce_weight": (("gain", "torque"), "w_CE"),
    "chattering_weight": (("gain", "torque"), "w_ch"),
    "failure_penalty": (("gain", "torque"), "subtracted once when a failure ends an episode"),
    "period": (("torque",), "action period [s], a multiple of the control period"),
}
KINDS = ("gain", "torque")
#: The gain environment's action box [-b, b] per axis: sigmoid(b) = 0.999.
GAIN_ACTION_BOUND = math.log(999.0)


class EnvSpec:
    """What made an environment (gymnasium.envs.registration.EnvSpec when gymnasium is importable):
    id, entry_point and kwargs, so that ExozeroEnv(**spec.kwargs) makes the same environment.
    max_episode_steps is None: the environment truncates its episodes itself (episode_duration)."""

    def __init__(self, id, entry_point, kwargs):
        self.id, self.entry_point, self.kwargs = id, entry_point, dict(kwargs)
        self.max_episode_steps = None
        self.reward_threshold = None
        self.nondeterministic = False
        self.order_enforce = False
        self.disable_env_checker = True

    def __repr__(self):
        return f"EnvSpec(id={self.id!r}, entry_point={self.entry_point!r})"


def _spec(kind, scenario, options, vector=None):
    kwargs = {"kind": kind, "scenario": scenario, **options}
    name = f"exozero/{kind}-v0"
    entry = "exozero.envs:ExozeroEnv"
    if vector is not None:
        kwargs = {"kind": kind, "n": vector, "scenario": scenario, **options}
        name, entry = f"exozero/{kind}-vec-v0", "exozero.envs:VecEnv"
    if spaces.HAVE_GYMNASIUM:
        from gymnasium.envs.registration import EnvSpec as GymSpec
        return GymSpec(id=name, entry_point=entry, kwargs=kwargs, disable_env_checker=True)
    return EnvSpec(name, entry, kwargs)


class _Seeding:
    """np_random as gymnasium.Env has it: a numpy Generator, reseeded by reset(seed=S). The world's
    own randomness comes from the C++ streams reset() seeds; np_random is for wrappers and learners."""

    @property
    def np_random(self):
        if getattr(self, "_np_random", None) is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    @property
    def unwrapped(self):
        return self

    def _seed_np_random(self, seed):
        if seed is not None:
            self._np_random = np.random.default_rng(seed)


def _check_kind(kind):
    if kind not in KINDS:
        raise ValueError(f"kind: unknown environment '{kind}'; expected one of: {', '.join(KINDS)}")


def _settings(kind, scenario, options):
    _check_kind(kind)
    allowed = [k for k, (kinds, _) in _OPTIONS.items() if kind in kinds]
    for k in options:
        if k not in allowed:
            raise ValueError(f"make: unknown option '{k}' for the {kind} environment; expected one of: "
                             f"{', '.join(allowed)}")
    o = dict(options)
    if scenario is None:
        scenarios = []
    elif isinstance(scenario, (str, os.PathLike)):
        scenarios = [os.fspath(scenario)]
    else:
        scenarios = [_args.path("scenario", s) for s in scenario]
    config = o.get("config")
    if config is not None:
        config = _args.path("config", config)
    episode_duration = o.get("episode_duration")
    if episode_duration is not None:
        episode_duration = _args.number_in("episode_duration", episode_duration, 0.05, 60, False, " s")
    period = o.get("period")
    if period is not None:
        period = _args.number_in("period", period, 0, 1, True, " s")
    randomize = o.get("randomize")
    if randomize is not None and not isinstance(randomize, bool):
        raise ValueError(f"randomize: expected True or False, got '{randomize}'")
    layout = o.get("layout")
    if layout is not None and layout not in ("shared", "per_joint"):
        raise ValueError(f"layout: expected shared or per_joint, got '{layout}'")
    weights = {}
    for k in ("ce_weight", "chattering_weight", "failure_penalty"):
        if o.get(k) is not None:
            weights[k] = _args.number_in(k, o[k], 0, 1e6 if k == "failure_penalty" else 1e3, False)
    return _core.make_settings(
        config=config, scenarios=scenarios, sets=_args.overrides_to_sets(o.get("overrides")),
        episode_duration=episode_duration, layout=layout, randomize=randomize,
        population_seed=_args.seed("population_seed", o.get("population_seed")),
        subject_pool=_args.seed("subject_pool", o.get("subject_pool")),
        ce_weight=weights.get("ce_weight"), chattering_weight=weights.get("chattering_weight"),
        failure_penalty=weights.get("failure_penalty"), period=period)


def _spaces(kind, core):
    obs = spaces.Box(-np.inf, np.inf, (core.observation_dim,), np.float64)
    if kind == "gain":
        act = spaces.Box(-GAIN_ACTION_BOUND, GAIN_ACTION_BOUND, (core.action_dim,), np.float64)
    else:
        lo, hi = core.bounds()
        act = spaces.Box(lo, hi, (core.action_dim,), np.float64)
    return obs, act


class ExozeroEnv(_Seeding, spaces.EnvBase):
    """One world. Made by exozero.make(kind, scenario=..., **options)."""

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, kind, scenario=None, **options):
        self.kind = kind
        self.spec = _spec(kind, scenario, options)
        self._np_random = None
        self._core = _core.Env(kind, _settings(kind, scenario, options))
        self.observation_space, self.action_space = _spaces(kind, self._core)
        lo, hi = self._core.bounds()
        #: gain env: bounds of the gains after the action map ([K1.., K2.., K3..]); torque env: the torque limits
        self.action_map_bounds = (lo, hi)
        self._seeded = False

    def reset(self, *, seed=None, options=None):
        """seed: reseeds the environment's stream (stream 1000 of `seed`: the first episode is
        that of PPO worker 0 of `exozero train` with `seed: S`); options={"episode_seed": N}
        starts episode N directly (TrainingEnv::resetWithSeed)."""
        seed = _args.seed("seed", seed)
        self._seed_np_random(seed)
        episode_seed = None
        if options:
            unknown = [k for k in options if k != "episode_seed"]
            if unknown:
                raise ValueError(f"reset: unknown option '{unknown[0]}'; expected: episode_seed")
            episode_seed = _args.seed("episode_seed", options.get("episode_seed"))
        if seed is not None:
            self._core.reseed(seed)
        obs = self._core.reset(episode_seed)
        return obs, {"episode_seed": self._core.episode_seed}

    def step(self, action):
        obs, reward, terminated, truncated = self._core.step(np.asarray(action, dtype=np.float64))
        info = {}
        if self.kind == "gain":
            info["gains"] = self._core.step_detail()
        if terminated or truncated:
            info["episode"] = self._core.last_episode()
        return obs, float(reward), bool(terminated), bool(truncated), info

    def episode_scenario(self):
        """The current episode's scenario (after randomisation) as a scenario document (a dict,
        scenarios::toJson): saved as a file, `exozero run` runs the same world."""
        import json
        return json.loads(self._core.scenario_json())

    def render(self):
        return None

    def close(self):
        pass


class VecEnv(_Seeding):
    """n worlds stepped together in C++ worker threads (the GIL released), numpy batch arrays.
    Made by exozero.make_vec(kind, n, scenario=..., threads=..., **options).

    reset(seed) gives environment i stream 1000 + i of the seed (PPO worker i of `exozero train`
    with that seed). An environment whose episode ends is reset in the same step (auto-reset):
    the returned observation is its next episode's first; infos["final_observation"][i] holds the
    last one and infos["_final_observation"][i] is True; infos["episode"][i] its summary."""

    metadata = {"render_modes": []}

    def __init__(self, kind, n, scenario=None, threads=None, **options):
        n = _args.count_from("n", n, 1)
        if threads is None:
            threads = min(n, os.cpu_count() or 1)
        threads = _args.count_from("threads", threads, 1)
        self.kind = kind
        self.num_envs = n
        self.spec = _spec(kind, scenario, options, vector=n)
        self._np_random = None
        self._core = _core.VecEnv(kind, n, _settings(kind, scenario, options), threads)
        self.single_observation_space, self.single_action_space = self._single_spaces(kind, scenario, options)
        d_o, d_a = self._core.observation_dim, self._core.action_dim
        self.observation_space = spaces.Box(-np.inf, np.inf, (n, d_o), np.float64)
        lo = np.broadcast_to(self.single_action_space.low, (n, d_a))
        hi = np.broadcast_to(self.single_action_space.high, (n, d_a))
        self.action_space = spaces.Box(lo, hi, (n, d_a), np.float64)

    def _single_spaces(self, kind, scenario, options):
        d_o, d_a = self._core.observation_dim, self._core.action_dim
        obs = spaces.Box(-np.inf, np.inf, (d_o,), np.float64)
        if kind == "gain":
            return obs, spaces.Box(-GAIN_ACTION_BOUND, GAIN_ACTION_BOUND, (d_a,), np.float64)
        one = ExozeroEnv(kind, scenario, **options)
        return obs, one.action_space

    @property
    def threads(self):
        return self._core.threads

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError("reset: the vectorised environment takes no options")
        seed = _args.seed("seed", seed)
        self._seed_np_random(seed)
        obs = self._core.reset(seed)
        return obs, {"episode_seed": np.array([self._core.episode_seed(i) for i in range(self.num_envs)],
                                               dtype=np.uint64)}

    def step(self, actions):
        obs, rewards, terminated, truncated, final = self._core.step(np.asarray(actions, dtype=np.float64))
        done = terminated | truncated
        infos = {}
        if done.any():
            infos["final_observation"] = final
            infos["_final_observation"] = done.copy()
            infos["episode"] = [self._core.last_episode(i) if done[i] else None for i in range(self.num_envs)]
            infos["_episode"] = done.copy()
        return obs, rewards, terminated, truncated, infos

    def time_native_loop(self, steps, actions):
        """Wall seconds of `steps` calls of the same C++ step from C++ (no Python in the loop)."""
        return self._core.time_native_loop(int(steps), np.asarray(actions, dtype=np.float64))

    def close(self):
        pass
