"""TyreWearEnv: drive a car with four wearing tyres along a road.

## Description

A compact front-wheel-drive car (1529 kg, 205/55 R16 tyres) drives a route with grades. Each
tyre is a brush model with combined slip and Savkoor friction, a two-node (tread and carcass)
thermal model, ideal-gas pressure and wear proportional to the contact's frictional energy,
calibrated and validated on real-world drives (``docs/MODEL.md``; ``TyreParams.thesis()`` is
the thesis' lumped, Archard-wear tyre), so every slip the driver causes heats and wears the
tread. The
task: reach the end of the route soon, with little wear, without overheating the tyres,
speeding or leaving the road.

## Action Space

``Box(-1, 1, (2,), float32)``; actions outside are clipped, NaN or inf raise ValueError, and so
does any shape other than ``(2,)``.

| Num | action_mode="torque" (default) | action_mode="slip" |
|---|---|---|
| 0 | drive torque (> 0) or brake torque (< 0), fraction of the maximum | target slip ratio / ``slip_ratio_range`` (0.2): driven wheels when > 0, all wheels braking when < 0 |
| 1 | front road-wheel angle / ``max_steer`` (0.6 rad), rate limited | target front slip angle / ``slip_angle_range`` (0.15 rad) |

In ``TyreWear-v1`` the torque mode's steering angle is further scaled by ``v0^2 / (v^2 + v0^2)``
(``steering_full_range_speed`` ``v0`` = 6 m/s) and offset by ``atan(L kappa)`` of the road
under the car (``steering_follows_road``; :mod:`tyrewear_gym.envs.steering`). In
``TyreWear-v2`` (``steering_keeps_lane``) the torque mode's action 1 is the lateral offset to
keep, as a share of the road's half width (+1: the left edge), and the angle is what the
Stanley lane-keeping law asks to reach it (``lane_keeping_angle``). In ``TyreWear-v3`` the
offset the law steers to moves toward the action's at most at ``lane_change_speed`` (0.56 m/s,
a naturalistic lane change's; ``Cars.lane_target`` holds it).

The maximum drive torque is 2800 N m at the wheels, limited further to 90 kW; braking is 7000 N m
shared 60/40 front/rear, with ABS on by default (``VehicleParams.abs_enabled``).

## Observation Space

``Box(-10, 10, (47,), float32)``: physical quantities scaled to order 1 and clipped to +-10;
``tyrewear_gym.envs.observation.LAYOUT`` maps names to indices (``LAYOUT.index("speed")``).
Per-tyre entries are front-left, front-right, rear-left, rear-right.

OBSERVATION_TABLE

## Rewards

Each step's reward is the sum of its terms, each reported in ``info["reward_terms"]``, with
weights in :class:`~tyrewear_gym.envs.config.RewardWeights`:
``progress * metres along the route - time * seconds - wear * mm^3 worn (4 tyres)
- temperature * kelvin-seconds above 343 K - speeding * metres over the limit
- verge * metre-seconds beyond the road's edge``, minus ``off_road`` once when the car goes
beyond the verge, minus ``stall`` once when it stalls, plus ``success`` once when it finishes,
plus the lane shaping ``lane * ((offset_before / w)^2 - (offset_after / w)^2)`` (``w`` the
road's half width; 0 by default, 100 in ``TyreWear-v1`` and ``-v2``), plus the braking shaping
``braking * (outside_before - outside_after)``, ``outside`` the speed outside the band from
``braking_floor`` times the braking envelope of the limits ahead up to the envelope
(:mod:`tyrewear_gym.envs.shaping`; 0 by default, 20 with a floor of 0.5 in ``TyreWear-v2``).
Both shapings take the potential of a terminal state as 0.
``python benchmarks/reward_balance.py`` drives the default cruise
(``tyrewear_gym.drivers.CruiseController`` on the default route) and prints the terms per km:
at the default weights (progress 0.4/m, time 1/s, wear 0.03/mm^3, speeding 2/m) it earns a
return of about +1727 (seed 0) and its wear term is 1.3 % of its progress term, at
175 mm^3/km; ``--agent eco`` (the careful driver) wears 88 mm^3/km and returns +1715. The
weights price a second of trip time at 33 mm^3 of tread.

Two rules keep ordinary RL from learning to park (``docs/MODEL.md`` section 13 has the
experiments that chose them). Standing still never pays: a car slower than ``stall_speed``
(1 m/s) after ``stall_grace`` (10 s), for ``stall_time`` (0 s; v2: 3 s) without a break, has
stalled, and the episode ends with the ``stall``
penalty (400, like leaving the road), where a discounted -1/s would have been worth -10. And
the road's edge teaches: beyond it the car drives on over a verge of ``verge_width`` (3 m),
paying ``verge`` (2) per second and metre of depth, so the penalty's slope points back to the
road; only beyond the verge does the episode end.

## Starting State

At the start of the route on the centreline, heading along the road, at ``initial_speed``
(default at rest; ``Randomisation.initial_speed`` draws it from a range instead), tyres at the
cold-inflation temperature (295 K, 2.2 bar) unless randomised. The default episode varies with
the seed: the air temperature is drawn from 278-303 K (5-30 C) and the payload from 0-300 kg
(``Randomisation()`` and a fixed ``air_temperature`` give one car on one day); the route is
the same.

## Episode End

Termination: the car reaches the end of the route (``info["is_success"]``), goes beyond the
verge (``|lateral offset| > half_width + verge_width``) or stalls. Truncation: the time limit
(by default the route at 5 m/s on average plus 30 s). ``step()`` before ``reset()``, or after
the episode ended, raises ``gymnasium.error.ResetNeeded``.

## Information

``info`` holds, per tyre (arrays of 4: FL, FR, RL, RR): ``temperature`` (tread, K),
``carcass_temperature`` (carcass and inflation air, K), ``pressure`` (gauge, Pa), ``slip_ratio``,
``slip_angle`` (rad), ``fx``, ``fy``, ``fz`` (N), ``wear_mm3`` (this episode), ``wear_rate_mm3_per_km``
(over the last step), ``tyre_life_km`` (the distance to the tread limit projected from this
episode's wear per km so far) and ``tyre_life_now_km`` (the same at the last step's rate);
per car: ``distance``, ``speed``, ``time``, ``lateral_offset``, ``grade`` (the road's, rise over
run), ``energy_J``, ``air_temperature``, ``reward_terms`` and ``is_success``.

## Arguments

| Argument | Default | Meaning |
|---|---|---|
| route | "country" | built-in name, ``Route`` or JSON file path; or a route family, a road drawn at every reset: ``"random"``, a ``RouteFamily`` or a list of routes |
| vehicle, tyre | ``VehicleParams()``, its tyre | car and tyre parameters (dataclass or mapping) |
| reward | ``RewardWeights()`` | reward weights (dataclass or mapping) |
| action_mode | "torque" | "torque" or "slip" |
| control_period | 0.1 | seconds per step |
| n_substeps | None | vehicle substeps per step; None: substeps of at most 0.02 s (5 at 0.1 s); at most 0.05 s each |
| time_limit | None | seconds; None derives it from the route |
| air_temperature | (278.15, 303.15) | K, a value or a (low, high) range sampled at each reset |
| initial_speed | 0.0 | m/s |
| randomisation | payload 0-300 kg | payload, initial tyre temperature, road friction, initial speed ranges |
| verge_width | 3.0 | m beyond the road's edge before the episode ends |
| stall_speed, stall_grace, stall_time | 1.0, 10.0, 0.0 | m/s and s of the stall rule (0 m/s: off); a stall is ``stall_time`` s below ``stall_speed`` without a break |
| steering_full_range_speed, steering_follows_road, steering_keeps_lane | None, False, False | the steering action's meaning (v1: 6.0, True, False; v2, v3: None, False, True) |
| lane_change_speed | 0.0 | m/s the kept offset may move at, with ``steering_keeps_lane`` (0: at once; v3: 0.56) |
| laps | 1 | laps of a closed route |
| render_mode | None | "rgb_array" or "human" |

``reset(options={"route": ..., "air_temperature": ...})`` changes the route or the air
temperature from that episode on. On a route family (``route="random"``: a seeded random road
every episode; a list of routes: one of them every episode) each reset draws the episode's
road from the env's generator, one integer draw before the randomisation's;
``env.unwrapped.batch.route(0)`` is the road.

    >>> import gymnasium as gym, tyrewear_gym
    >>> env = gym.make("TyreWear-v0", route="straight")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape
    (47,)

## Version History

* v0: initial version. Since its first release (the package is not yet 1.0): the verge and
  the stall rule, ``episode_wear_rate`` in place of ``cumulative_wear`` in the observation, a
  default episode that varies with the seed (air, payload), traction control on by default.
* v1 (``TyreWear-v1``, :mod:`tyrewear_gym.envs.versions`): the same dynamics, spaces and
  weights, for RL code as it comes. The torque mode's steering action is a share of the
  steering usable at the car's speed (``steering_full_range_speed=6``), relative to the road's
  bend under the car (``steering_follows_road=True``); the stall rule applies from 3 s; the
  reward's ``lane`` term (100) shapes it for keeping to the centreline (docs/MODEL.md section
  13.4). This class's own defaults stay v0's.
* v2 (``TyreWear-v2``): the same dynamics, spaces and weights. The env keeps the
  lane: the steering action is the offset to keep (``steering_keeps_lane=True``). The
  ``braking`` shaping (20, floor 0.5) prices heading too fast into a lower limit, and
  crawling; a stall is 3 s below 1 m/s (``stall_time=3``), from 3 s on; the lane shaping as
  v1's (docs/MODEL.md section 13.5).
* v3 (``TyreWear-v3``, the newest): v2, with the offset the lane keeping holds moving toward
  the action's no faster than a driver changes lanes (``lane_change_speed=0.56`` m/s): a
  steering action that jumps from step to step no longer swings the car across the road
  (docs/MODEL.md section 13.6).
"""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from . import observation as ob
from .config import EnvConfig, make_config
from .core import MM3_PER_M3, OBS_CLIP, CarBatch, bad_action_error
from .info import INFO_BLOCK_SIZE, info_from_block, single_info, single_step_kernel

#: Positions of the car's recent path drawn behind it (30 s at the default control period).
TRAIL_LENGTH = 300
#: Keys ``reset(options=...)`` understands.
RESET_OPTIONS: tuple[str, ...] = ("route", "air_temperature")


def observation_space() -> gym.spaces.Box:
    return gym.spaces.Box(-OBS_CLIP, OBS_CLIP, (ob.OBS_SIZE,), np.float32)


def action_space() -> gym.spaces.Box:
    return gym.spaces.Box(-1.0, 1.0, (2,), np.float32)


def apply_reset_options(config: EnvConfig, options: dict[str, Any] | None) -> EnvConfig:
    """The configuration after ``reset(options=...)``; unknown keys raise ValueError."""
    if not options:
        return config
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: {list(RESET_OPTIONS)}")
    return config.replace(**{k: options[k] for k in RESET_OPTIONS if k in options})


class TyreWearEnv(gym.Env):
    __doc__ = __doc__.replace("OBSERVATION_TABLE", ob.LAYOUT.markdown_table())

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, route: Any = "country", render_mode: str | None = None,
                 **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected one of "
                             f"{self.metadata['render_modes']} or None")
        self.render_mode = render_mode
        self.config = make_config(route=route, **kwargs)
        self.metadata = {**self.metadata, "render_fps": max(round(1 / self.config.control_period), 1)}
        self.observation_space = observation_space()
        self.action_space = action_space()
        self._batch = CarBatch(1, self.config)
        #: Where the compiled step writes the car's info block (:data:`.info.INFO_BLOCK`).
        self._info_block = np.zeros(INFO_BLOCK_SIZE)
        self._episode_over: bool | None = None  # None: never reset
        self._renderer = None
        self._trail: deque[tuple[float, float]] = deque(maxlen=TRAIL_LENGTH)

    def __getstate__(self) -> dict:
        # A renderer holds a window and fonts; a copy makes its own on its first render().
        return {**self.__dict__, "_renderer": None}

    @property
    def batch(self) -> CarBatch:
        """The simulation (a batch of one car), for analysis and controllers."""
        return self._batch

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if isinstance(seed, np.integer):
            seed = int(seed)  # Gymnasium's seeding takes Python ints only
        super().reset(seed=seed)
        new = apply_reset_options(self.config, options)
        if new is not self.config:
            self.config = new
            self._batch = CarBatch(1, new)
            self.close()  # the renderer drew the old route
        self._batch.reset(np.zeros(1, dtype=np.int64), [self.np_random])
        if self._renderer is not None and self._renderer.route != self._batch.route(0):
            self.close()  # a route family drew another road
        self._episode_over = False
        self._trail.clear()
        if self.render_mode == "human":
            self.render()
        return self._batch.obs[0].copy(), single_info(self._batch)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._episode_over is not False:
            raise ResetNeeded("TyreWearEnv.step() called before reset()"
                              if self._episode_over is None else
                              "TyreWearEnv.step() called after the episode ended (terminated or "
                              "truncated): call reset() first")
        a = action if isinstance(action, np.ndarray) and action.dtype == np.float64 \
            else np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action of shape {a.shape}: expected (2,), (pedal, steering)")
        b = self._batch
        # The batch's step and this car's info block in one compiled call (CarBatch.step and
        # single_info would cost a third of the step more).
        bad = single_step_kernel(a, *b.buffers, self._info_block)
        if bad >= 0:
            raise bad_action_error(a.reshape(1, 2), bad)
        reward, terminated, truncated, info = info_from_block(self._info_block)
        self._episode_over = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return b.obs[0].copy(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'rgb_array' or 'human' to gymnasium.make")
            return None
        from .rendering import CarView, Renderer  # lazy: pygame is an optional extra

        if self._renderer is None:
            self._renderer = Renderer(self._batch.route(0), self.config.vehicle)
        st = self._batch.state
        self._trail.append((float(st.x[0]), float(st.y[0])))
        view = CarView(
            x=float(st.x[0]), y=float(st.y[0]), yaw=float(st.yaw[0]), steer=float(st.steer[0]),
            speed=float(st.vx[0]), tyre_temperature=tuple(st.temperature[0]),
            wear_mm3=tuple(st.wear[0] * MM3_PER_M3), time_s=float(self._batch.time[0]),
            distance_m=float(self._batch.progress[0]), trail=np.array(self._trail),
        )
        frame = self._renderer.rgb_array(view)
        if self.render_mode == "human":
            self._renderer.show(frame)
            return None
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
