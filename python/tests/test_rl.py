"""What reinforcement-learning users lean on: pickling and copying,
Gymnasium's registered ids and vector environments in other processes,
the normalised action space, finite observation bounds, the memory check
before a run, Ctrl-C during a run, and use from another thread."""

import copy
import pickle
import threading

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tacit_reach as tr
from tacit_reach.env import ReachEnv

SHORT = {"sim.duration": 2}


def rollout(env, actions, seed=0):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, _, _, _ = env.step(a)
        out.append(obs)
        rewards.append(r)
    return np.array(out), np.array(rewards)


def actions(n, space, seed=7):
    rng = np.random.default_rng(seed)
    return [rng.uniform(space.low, space.high).astype(space.dtype) for _ in range(n)]


def test_a_config_pickles_and_copies_equal_to_itself():
    c = tr.Config.preset(
        "paper-calibrated", {"controller.k": 123.456789012345, "arm.mass_scale": 0.7}
    )
    back = pickle.loads(pickle.dumps(c))
    assert back == c and back.to_toml() == c.to_toml()
    assert copy.copy(c) is c and copy.deepcopy(c) is c
    assert pickle.loads(pickle.dumps(c)) != tr.Config.preset("paper-calibrated")


@pytest.mark.parametrize("engine", ["ode", "rigid"])
def test_an_unpickled_environment_steps_as_the_original(engine):
    env = ReachEnv(tr.Config.preset("paper", SHORT), engine=engine)
    acts = actions(300, env.action_space)
    obs, rewards = rollout(env, acts)
    for other in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        with pytest.raises(RuntimeError, match="reset"):
            other.step(acts[0])
        o, r = rollout(other, acts)
        assert np.array_equal(o, obs) and np.array_equal(r, rewards)


def test_a_pickled_simulation_is_a_new_one_of_the_same_arm():
    s = tr.Simulation(tr.Config.preset("paper", SHORT), engine="rigid", record=True)
    first = s.reset()
    s.step([0.1, 0.2, 0.3])
    t = pickle.loads(pickle.dumps(s))
    assert (t.engine, t.record, t.config) == ("rigid", True, s.config)
    assert np.array_equal(t.reset(), first)


def test_the_registered_ids_fix_the_task_and_the_episode():
    assert set(tr.GYM_IDS) <= set(gym.registry)
    env = gym.make("TacitReachRigid-v0")
    assert env.spec.max_episode_steps == 10_000
    assert env.unwrapped.sim.engine == "rigid"
    env.reset(seed=0)
    zero = np.zeros(3)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, _ = env.step(zero)
        assert not terminated
        steps += 1
    assert steps == 10_000
    ode = gym.make("TacitReach-v0", normalize_actions=True)
    assert ode.unwrapped.sim.engine == "ode"
    assert ode.action_space.dtype == np.float32
    ode.reset(seed=0)
    ode.step(ode.action_space.sample())


def test_vector_environments_in_spawned_processes_match_in_process_ones():
    def make():
        # "module:id" imports the module first, in a fresh process too.
        return gym.make("tacit_reach:TacitReachRigid-v0", normalize_actions=True)

    fns = [make, make]
    local = gym.vector.SyncVectorEnv(fns)
    remote = gym.vector.AsyncVectorEnv(fns, context="spawn")
    try:
        a, _ = local.reset(seed=3)
        b, _ = remote.reset(seed=3)
        assert np.array_equal(a, b)
        for act in actions(50, local.action_space):
            a = local.step(act)
            b = remote.step(act)
            for x, y in zip(a[:4], b[:4]):
                assert np.array_equal(x, y)
    finally:
        remote.close()
        local.close()


@pytest.mark.parametrize("engine", ["ode", "rigid"])
def test_normalised_actions_are_the_torque_bound_times_the_action(engine):
    config = tr.Config.preset("paper", SHORT)
    norm = ReachEnv(config, engine=engine, normalize_actions=True, torque_bound=15.0)
    assert norm.action_space.dtype == np.float32
    assert np.all(norm.action_space.low == -1) and np.all(norm.action_space.high == 1)
    check_env(norm, skip_render_check=True)
    plain = ReachEnv(config, engine=engine, torque_bound=15.0)
    acts = actions(200, norm.action_space)
    scaled = [np.asarray(a, dtype=np.float64) * 15.0 for a in acts]
    assert np.array_equal(rollout(norm, acts)[0], rollout(plain, scaled)[0])
    # The default is the torque in N m, float64, as before.
    assert plain.action_space.dtype == np.float64 and plain.action_space.high[0] == 15.0


def test_the_fingertip_and_the_target_are_bounded_and_stay_within():
    config = tr.Config.preset("paper", {"sim.duration": 4})
    env = ReachEnv(config, engine="rigid")
    space = env.observation_space
    reach = sum(config.lengths)
    assert np.all(np.isfinite(space.high[6:])) and np.all(np.isinf(space.high[:6]))
    assert abs(space.high[6] - reach) < 1e-6 and abs(space.high[9] - (-0.3 + 0.2)) < 1e-6
    from tacit_reach import controllers

    ctrl = controllers.tacit(config.gains(), config.lengths)
    obs, info = env.reset(seed=0)
    done = False
    while not done:
        assert space.contains(obs), obs
        obs, _, _, done, info = env.step(ctrl.torque(obs, info["cos"], info["sin"]))


def test_a_run_too_large_for_memory_is_refused_before_it_allocates(monkeypatch):
    monkeypatch.setenv("REACH_MEMORY_LIMIT", "100M")
    long = tr.Config.preset("paper", {"sim.duration": 3000})
    for call in (
        lambda: tr.run(long, engine="rigid"),
        lambda: tr.replicate(long, engine="rigid"),
        lambda: tr.Simulation(long, record=True),
    ):
        with pytest.raises(MemoryError, match="sim.duration = 3000") as e:
            call()
        assert "REACH_MEMORY_LIMIT=100M" in str(e.value)
    # Without recording, a simulation holds the metrics only.
    tr.Simulation(long, record=False)
    # A year's run is refused under the machine's own limit, not aborted.
    monkeypatch.setenv("REACH_MEMORY_LIMIT", "8G")
    with pytest.raises(MemoryError, match="at most about"):
        tr.run(tr.Config.preset("paper", {"sim.duration": 1e6}))
    monkeypatch.setenv("REACH_MEMORY_LIMIT", "lots")
    with pytest.raises(ValueError, match="REACH_MEMORY_LIMIT"):
        tr.run(long)


def test_another_thread_gets_an_ordinary_exception():
    sim = tr.Simulation(tr.Config.preset("paper", SHORT), engine="rigid")
    caught = []

    def use():
        try:
            sim.reset()
        except Exception as e:  # noqa: BLE001 - the point: an Exception
            caught.append(e)

    t = threading.Thread(target=use)
    t.start()
    t.join()
    assert len(caught) == 1 and isinstance(caught[0], tr.SimulationError), caught
    assert "thread" in str(caught[0])
    assert sim.reset() is not None
    # Neither repr nor a thread that reuses an ended thread's id slips past.
    made, config = [], sim.config
    t = threading.Thread(target=lambda: made.append(tr.Simulation(config, engine="rigid")))
    t.start()
    t.join()
    for call in (lambda: made[0].reset(), lambda: repr(made[0]), lambda: repr(sim)):
        caught.clear()

        def use_it():
            try:
                call()
            except Exception as e:  # noqa: BLE001
                caught.append(e)

        t = threading.Thread(target=use_it)
        t.start()
        t.join()
        assert len(caught) == 1 and isinstance(caught[0], tr.SimulationError), caught
    assert repr(sim).startswith("Simulation(")


def test_a_shallow_copy_has_its_own_simulation():
    env = ReachEnv(tr.Config.preset("paper", SHORT), engine="rigid")
    env.reset(seed=0)
    c = copy.copy(env)
    assert c.sim is not env.sim
    c.reset(seed=0)
    env.step(np.zeros(3))
    assert env.sim.step_index == 1 and c.sim.step_index == 0


def test_a_diverging_arm_ends_its_episode_terminated():
    env = gym.make("TacitReachRigid-v0", normalize_actions=True)
    env.reset(seed=0)
    full = np.ones(3, dtype=np.float32)
    for step in range(10_000):
        obs, reward, terminated, truncated, info = env.step(full)
        if terminated:
            break
    assert terminated and not truncated, step
    assert "diverged" in info["error"] and np.isfinite(reward) and np.all(np.isfinite(obs))
    env.reset(seed=0)
    raising = ReachEnv(tr.Config.preset("paper", SHORT), engine="rigid",
                       normalize_actions=True, terminate_on_divergence=False)
    raising.reset()
    with pytest.raises(tr.SimulationError, match="diverged"):
        for _ in range(2000):
            raising.step(full)
    e = ReachEnv(tr.Config.preset("paper", SHORT), engine="rigid")
    e.reset()
    with pytest.raises(ValueError, match="finite"):
        e.step(np.array([np.nan, 0.0, 0.0]))


def test_ctrl_c_interrupts_a_run(interrupted):
    # 1000 s of 100 ODE steps per sample: minutes of stepping, unless
    # interrupted (the handlers run every 0.1 s); the series' 1e6 samples
    # are reserved, not touched.
    script = (
        "import sys, tacit_reach as tr\n"
        "c = tr.Config.preset('paper', {'sim.duration': 1000, 'sim.substeps': 100})\n"
        "print('go', flush=True)\n"
        "tr.run(c, engine='ode')\n"
        "print('finished', flush=True)\n"
    )
    out, err, _ = interrupted(script)
    assert "KeyboardInterrupt" in err, err
    assert "finished" not in out and "panicked" not in err, (out, err)


def test_ctrl_c_interrupts_a_replication_at_once(interrupted):
    # Two 600-s runs of 50 ODE sub-steps a control step: minutes each. The
    # replication runs on a thread of its own while the caller's thread
    # runs the signal handlers every 0.1 s, so KeyboardInterrupt comes at
    # once, not when the replication ends.
    script = (
        "import sys, tacit_reach as tr\n"
        "c = tr.Config.preset('paper', {'sim.duration': 600, 'sim.substeps': 50})\n"
        "print('go', flush=True)\n"
        "tr.replicate(c)\n"
        "print('finished', flush=True)\n"
    )
    out, err, took = interrupted(script, after=1.0, timeout=60)
    assert "KeyboardInterrupt" in err, err
    assert "finished" not in out and "panicked" not in err, (out, err)
    assert took < 5.0, took


@pytest.mark.parametrize("engine", ["ode", "rigid"])
def test_rgb_array_frames_are_the_animation_s_and_deterministic(engine):
    env = ReachEnv(tr.Config.preset("paper", SHORT), engine=engine, render_mode="rgb_array")
    check_env(env)
    acts = actions(100, env.action_space)
    rollout(env, acts)
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    assert (frame < 255).any() and (frame == 255).any()
    other = pickle.loads(pickle.dumps(env))
    rollout(other, acts)
    assert np.array_equal(other.render(), frame)
    other.step(acts[0] * 0)
    for _ in range(200):
        other.step(env.action_space.high)
    assert not np.array_equal(other.render(), frame)
    assert ReachEnv(tr.Config.preset("paper", SHORT)).render() is None
    with pytest.raises(ValueError, match="render_mode"):
        ReachEnv(render_mode="human")


def test_record_video_films_the_rendered_frames(tmp_path):
    # Gymnasium's RecordVideo (moviepy, installed by tests/python.rs) on the
    # registered id: one 60-step episode, a frame per step, into an mp4.
    from gymnasium.wrappers import RecordVideo

    env = gym.make("TacitReachRigid-v0", render_mode="rgb_array", max_episode_steps=60)
    env = RecordVideo(env, str(tmp_path), episode_trigger=lambda e: e == 0, fps=30)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.array([2.0, -1.0, 0.5]))
        done = terminated or truncated
    env.close()
    videos = sorted(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000, videos


def test_a_randomised_start_is_drawn_from_the_seed_within_its_spread():
    config = tr.Config.preset("paper", SHORT)
    base = np.deg2rad(config.get("arm.initial_angles_deg"))
    plain = ReachEnv(config, engine="rigid")
    env = ReachEnv(config, engine="rigid", start_spread_deg=10.0)
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=1)
    c, _ = env.reset(seed=2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    for o in (a, c):
        assert np.all(np.abs(o[:3] - base) <= np.deg2rad(10.0) + 1e-12), o
        assert not np.allclose(o[:3], base)
    # Spread 0 (the default, and one episode's option) is the plain start.
    p, _ = plain.reset(seed=1)
    assert np.array_equal(env.reset(seed=1, options={"start_spread_deg": 0})[0], p)
    assert np.array_equal(plain.reset(seed=5)[0], p)
    # An episode from a drawn start steps as a lone env of that posture.
    angles = np.rad2deg(a[:3]).tolist()
    env.reset(seed=1)
    lone = ReachEnv(config.with_overrides({"arm.initial_angles_deg": angles}), engine="rigid")
    lone_obs, _ = lone.reset()
    assert np.allclose(lone_obs, a, rtol=0, atol=1e-12)
    for bad in (-1.0, 31.0, float("nan")):
        with pytest.raises(ValueError, match="start_spread_deg"):
            ReachEnv(config, start_spread_deg=bad)
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"phase": 1})


def test_a_random_target_phase_is_drawn_from_the_seed_and_shifts_the_task():
    config = tr.Config.preset("paper", SHORT)
    cx, cy = config.get("target.center")
    amp = config.get("target.amplitude")
    plain = ReachEnv(config, engine="rigid")
    env = ReachEnv(config, engine="rigid", random_target_phase=True)
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=1)
    c, _ = env.reset(seed=2)
    assert np.array_equal(a, b) and not np.array_equal(a[8:10], c[8:10])
    # The arm starts as ever; the target is elsewhere on its segment.
    p, _ = plain.reset()
    assert np.array_equal(a[:8], p[:8]) and a[8] == cx and abs(a[9] - cy) <= amp
    assert p[8:10].tolist() == [cx, cy]
    # A quarter cycle in: the lowest point, then the paper's task 0.5 s on.
    q, _ = plain.reset(options={"target_phase_deg": 90})
    assert abs(q[9] - (cy - amp)) < 1e-12
    shifted = []
    for _ in range(20):
        shifted.append(plain.step(np.zeros(3))[0][9])
    later = ReachEnv(config, engine="rigid")
    later.reset()
    paper = [later.step(np.zeros(3))[0][9] for _ in range(520)]
    assert np.allclose(shifted, paper[500:], rtol=0, atol=1e-12)
    # Phase 0 is the paper's task bit for bit; 360 the same cycle.
    assert np.array_equal(plain.reset(options={"target_phase_deg": 0})[0], p)
    for bad in (-1.0, 361.0, float("nan")):
        with pytest.raises(ValueError, match="target_phase_deg"):
            plain.reset(options={"target_phase_deg": bad})
