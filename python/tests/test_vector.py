"""The vector environment (tacit_reach.vector.ReachVectorEnv, the registered
ids' vector_entry_point) against Gymnasium's SyncVectorEnv of lone
environments: every observation, reward, terminated, truncated and info the
same bits, on both engines, through autoresets, seeds, spread start
postures, normalised actions and an arm that diverges; then pickling,
copying, threads and refusals."""

import copy
import pickle
import threading

import gymnasium as gym
import numpy as np
import pytest

import tacit_reach as tr
from tacit_reach.vector import ReachVectorEnv

ENGINES = {"TacitReachRigid-v0": "rigid", "TacitReach-v0": "ode"}


def pair(name, num_envs, **kwargs):
    """The package's vector environment and Gymnasium's of lone ones."""
    own = gym.make_vec(name, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    sync = gym.make_vec(name, num_envs=num_envs, vectorization_mode="sync", **kwargs)
    return own, sync


def assert_same_step(a, b, k):
    for x, y, what in zip(a[:4], b[:4], ("observation", "reward", "terminated", "truncated")):
        assert x.shape == y.shape and x.dtype == y.dtype, (k, what, x.dtype, y.dtype)
        assert np.array_equal(x.view(np.uint8), y.view(np.uint8)), (k, what, x, y)
    ia, ib = a[4], b[4]
    for key in ("t", "step", "cos", "sin", "error"):
        if "_" + key in ib:
            assert np.array_equal(ia["_" + key], ib["_" + key]), (k, key)
    alive = ~np.isnan(ia["t"]) & ia["_cos"]
    assert np.array_equal(ia["t"][alive], ib["t"][alive]), k
    assert np.array_equal(ia["step"][alive], ib["step"][alive]), k
    for key in ("cos", "sin"):
        theirs = np.array([list(v) for v in ib[key][alive]], dtype=np.float64).reshape(-1, 3)
        assert np.array_equal(ia[key][alive], theirs), (k, key)
    assert ("error" in ia) == ("error" in ib), k
    if "error" in ia:
        assert np.array_equal(ia["_error"], ib["_error"]), k
        for j in np.flatnonzero(ia["_error"]):
            assert ia["error"][j] == ib["error"][j], k


@pytest.mark.parametrize("name", list(ENGINES))
def test_each_sub_environment_is_the_lone_environment(name):
    # 5 sub-environments: a lane group of four and one alone on the rigid
    # engine; 120-step episodes, so that the 400 steps autoreset three times.
    own, sync = pair(
        name, 5, max_episode_steps=120, start_spread_deg=8.0, random_target_phase=True
    )
    assert own.unwrapped.batched == (ENGINES[name] == "rigid")
    assert own.single_observation_space == sync.single_observation_space
    assert own.single_action_space == sync.single_action_space
    assert own.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    oa, ia = own.reset(seed=11)
    ob, ib = sync.reset(seed=11)
    assert np.array_equal(oa, ob) and np.array_equal(ia["t"], ib["t"])
    # The spread posture and the target's phase differ per sub-environment
    # (seed + j).
    assert len({tuple(row[:3]) for row in oa}) == 5
    assert len({tuple(row[8:10]) for row in oa}) == 5
    rng = np.random.default_rng(3)
    ends = 0
    for k in range(400):
        a = rng.uniform(-4.0, 4.0, (5, 3))
        out_a, out_b = own.step(a), sync.step(a)
        assert_same_step(out_a, out_b, k)
        ends += int(out_a[3].sum())
        assert own.observation_space.contains(out_a[0])
    assert ends == 15
    # Reset with the same seed: the same episode again.
    assert np.array_equal(own.reset(seed=11)[0], oa)
    sync.reset(seed=11)
    # Gymnasium's reset_mask: only those sub-environments start anew.
    for k in range(30):
        a = rng.uniform(-4.0, 4.0, (5, 3))
        assert_same_step(own.step(a), sync.step(a), k)
    mask = np.array([True, False, False, True, False])
    ra, rb = own.reset(seed=3, options={"reset_mask": mask}), sync.reset(
        seed=3, options={"reset_mask": mask.copy()}
    )
    assert np.array_equal(ra[0], rb[0])
    assert np.array_equal(ra[1]["_t"], mask) and np.array_equal(ra[1]["t"][mask], rb[1]["t"][mask])
    for k in range(150):
        a = rng.uniform(-4.0, 4.0, (5, 3))
        assert_same_step(own.step(a), sync.step(a), k)


@pytest.mark.parametrize("name", list(ENGINES))
def test_normalised_actions_and_the_sim_s_own_end(name):
    # A 0.3-s configuration: the episode ends at the simulation's final
    # state (truncated) without a time limit, and autoresets.
    config = tr.Config.preset("paper", {"sim.duration": 0.3})
    own, sync = pair(name, 3, config=config, normalize_actions=True, max_episode_steps=None)
    own.reset(seed=0)
    sync.reset(seed=0)
    rng = np.random.default_rng(5)
    truncations = 0
    for k in range(700):
        a = rng.uniform(-1.2, 1.2, (3, 3)).astype(np.float32)
        out_a, out_b = own.step(a), sync.step(a)
        assert_same_step(out_a, out_b, k)
        truncations += int(out_a[3].sum())
    assert truncations == 6


def test_a_diverging_arm_ends_terminated_as_the_lone_one():
    # A 300 N m bound: full wrist torque spins the wrist past the rigid
    # engine's 1e4 rad/s, in sub-environment 1 only; the others go on. (ODE
    # keeps integrating such an arm: its bits are compared above.)
    name = "TacitReachRigid-v0"
    own, sync = pair(name, 3, torque_bound=300.0, max_episode_steps=3000)
    own.reset(seed=0)
    sync.reset(seed=0)
    terminated_at = None
    for k in range(1500):
        a = np.zeros((3, 3))
        a[1, 2] = 300.0
        a[0] = [0.5, -0.2, 0.1]
        out_a, out_b = own.step(a), sync.step(a)
        assert_same_step(out_a, out_b, k)
        if out_a[2][1] and terminated_at is None:
            terminated_at = k
            assert "diverged" in out_a[4]["error"][1], out_a[4]["error"]
            assert not out_a[2][0] and not out_a[2][2]
    assert terminated_at is not None
    strict = gym.make_vec(name, num_envs=3, torque_bound=300.0, terminate_on_divergence=False)
    strict.reset(seed=0)
    with pytest.raises(tr.SimulationError, match="sub-environment 1"):
        for _ in range(1500):
            a = np.zeros((3, 3))
            a[1, 2] = 300.0
            strict.step(a)


def test_the_time_limit_reads_as_gymnasium_make_reads_it():
    for given, limit in ((None, 10_000), (-1, None), (50, 50)):
        env = gym.make_vec("TacitReachRigid-v0", num_envs=2, max_episode_steps=given)
        assert env.unwrapped.max_episode_steps == limit, given
    assert gym.make_vec("TacitReachRigid-v0", num_envs=2).unwrapped.max_episode_steps == 10_000
    assert ReachVectorEnv(num_envs=1, max_episode_steps=-1).max_episode_steps is None
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.zeros(2, dtype=bool)})


@pytest.mark.parametrize("name", list(ENGINES))
def test_pickled_and_copied_vector_environments_start_anew_and_step_the_same(name):
    env = gym.make_vec(name, num_envs=6, start_spread_deg=5.0, random_target_phase=True)
    base = env.unwrapped
    rng = np.random.default_rng(2)
    actions = rng.uniform(-3, 3, (50, 6, 3))
    for other in (pickle.loads(pickle.dumps(base)), copy.copy(base), copy.deepcopy(base)):
        assert isinstance(other, ReachVectorEnv) and other.num_envs == 6
        with pytest.raises(RuntimeError, match="reset"):
            other.step(actions[0])
        a0, _ = base.reset(seed=4)
        b0, _ = other.reset(seed=4)
        assert np.array_equal(a0, b0)
        for a in actions:
            assert np.array_equal(base.step(a)[0], other.step(a)[0])


def test_another_thread_and_bad_input_are_refused():
    env = ReachVectorEnv(num_envs=2, engine="rigid")
    env.reset(seed=0)
    caught = []

    def other():
        try:
            env.step(np.zeros((2, 3)))
        except tr.SimulationError as e:
            caught.append(str(e))

    t = threading.Thread(target=other)
    t.start()
    t.join()
    assert caught and "thread" in caught[0]
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([[0.0, np.nan, 0.0], [0.0, 0.0, 0.0]]))
    # Nothing moved: the next step is the first.
    _, _, _, _, info = env.step(np.zeros((2, 3)))
    assert list(info["step"]) == [1, 1]
    with pytest.raises(ValueError, match="num_envs"):
        ReachVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="max_episode_steps"):
        ReachVectorEnv(num_envs=1, max_episode_steps=0)
    with pytest.raises(ValueError, match="start_spread_deg"):
        ReachVectorEnv(num_envs=1, start_spread_deg=45)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"target_phase": 1.0})
    with pytest.raises(tr.ConfigError, match="load.mass"):
        ReachVectorEnv(num_envs=1, config=tr.Config.preset("paper", {"load.mass": 1.0}))


def test_ctrl_c_interrupts_a_loop_of_vector_steps(interrupted):
    # Python hears the signal between two native steps (each microseconds).
    script = (
        "import numpy as np, gymnasium as gym, tacit_reach\n"
        "env = gym.make_vec('TacitReach-v0', num_envs=8)\n"
        "env.reset(seed=0)\n"
        "a = np.zeros((8, 3))\n"
        "print('go', flush=True)\n"
        "while True:\n"
        "    env.step(a)\n"
    )
    _, err, took = interrupted(script)
    assert "KeyboardInterrupt" in err and "panicked" not in err, err
    assert took < 5.0, took
