"""sb.ipc, the passive grasp controller of section 3.3.4, from Python: a Panda's tool settles at
the supervisor's frame, the energy never rises, per-item gains spread over a batch, a moving
supervisor's work keeps the balance, and bad arguments are named."""

import numpy as np
import pytest

import screwbatch as sb

Q = [0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8]


def balance(run):
    """H(t) − H(0) + dissipated(t) − work(t), by records and items."""
    return run["energy"] - run["energy"][0] + run["dissipated"] - run["supervisor_work"]


def test_a_panda_settles_at_the_supervisor_and_never_gains_energy():
    arm = sb.Robot("panda")
    q0 = np.tile(Q, (4, 1))
    goal = arm.fk(q0[0])
    goal[:3, 3] += [0.05, -0.05, 0.0]
    run = sb.ipc(arm, q0, x_v=goal, damping=[40.0, 60.0, 80.0, 100.0], steps=3000, record_every=10)
    assert run["energy"].shape == (301, 4) and run["time"].shape == (301,)
    assert run["passive"].all() and run["settled"].all()
    assert np.abs(run["tips"][:, 0, :3, 3] - goal[:3, 3]).max() < 1e-3
    # The energy only falls, into the dampers; the balance is the integrator's error.
    assert (np.diff(run["energy"], axis=0) <= 1e-6 * run["energy"][0]).all()
    # The splitting's error, second order in the dampers' rate c/m times dt too: measured 1.2e-3
    # of the energy at damping 100 on a 1 kg object at 1 ms.
    assert np.abs(balance(run)).max() < 3e-3 * run["energy"][0].max()
    assert run["q"].shape == (4, 7)
    np.testing.assert_allclose(arm.fk(run["q"])[:, :3, 3], run["tips"][:, 0, :3, 3], atol=1e-12)


def test_a_moving_supervisor_does_the_work_the_balance_needs():
    arm = sb.Robot("panda")
    q0 = np.array([Q])
    run = sb.ipc(arm, q0, x_v=arm.fk(q0[0]), x_v_twist=[0, 0, 0.3, 0.05, 0, 0], damping=5.0, steps=500)
    work = run["supervisor_work"][-1, 0]
    assert abs(work) > 1e-3
    assert np.abs(balance(run)).max() < 1e-2 * abs(work)


def test_bad_arguments_are_named():
    arm = sb.Robot("panda")
    q0 = np.tile(Q, (2, 1))
    with pytest.raises(ValueError, match="damping: shape"):
        sb.ipc(arm, q0, damping=[1.0, 2.0, 3.0], steps=5)
    with pytest.raises(ValueError, match="item 1: mass"):
        sb.ipc(arm, q0, mass=[1.0, 0.0], steps=5)
    with pytest.raises(ValueError, match="q0: shape"):
        sb.ipc(arm, np.zeros((2, 6)), steps=5)
    with pytest.raises(ValueError, match="x_v"):
        sb.ipc(arm, q0, x_v=np.zeros((4, 4)), steps=5)
    with pytest.raises(ValueError, match="x_v_twist: give x_v"):
        sb.ipc(arm, q0, x_v_twist=np.zeros(6), steps=5)
    with pytest.raises(ValueError, match="no_link"):
        sb.ipc(arm, q0, tips=["no_link"], steps=5)
    with pytest.raises(ValueError, match="robot="):
        sb.ipc("panda", q0)
