"""pmps.analysis.steady_balance on gauges and frames made by hand: a window that balances
on average while straddling the start-up's overshoot is not steady."""
import numpy as np

from pmps import analysis
from pmps.particles import FLUID

Q = 0.025          # the inlet's discharge [m^2/s]
L0 = 0.005


def fake_run(monkeypatch, q_out, head=lambda t: np.full(len(t), 0.05)):
    t = np.round(np.arange(0.0, 3.0 + 1e-9, 0.01), 9)
    removed = np.concatenate([[0.0], np.cumsum(q_out(t[1:]) * 0.01)]) / L0 ** 2
    probes = {"time": t, "q_in": np.full(len(t), Q), "q_out": q_out(t),
              "created": Q * t / L0 ** 2, "removed": removed, "head": head(t)}
    frames = [{"time": float(f), "kind": np.full(100, FLUID, np.int8)}
              for f in np.arange(0.0, 3.01, 0.1)]
    monkeypatch.setattr(analysis, "read_probes", lambda run: probes)
    monkeypatch.setattr(analysis, "read_frames", lambda path: frames)


def test_a_window_balancing_only_on_average_is_not_steady(monkeypatch):
    # q_out: nothing until 0.3 s, 0.6 Q then 1.4 Q for half a second each (the mean over
    # [0.3, 1.3] is Q), then Q from 1.3 s
    def q_out(t):
        return np.select([t < 0.3, t < 0.8, t < 1.3], [0.0, 0.6 * Q, 1.4 * Q], Q)
    fake_run(monkeypatch, q_out)
    t, mb = analysis.steady_balance("run", L0, Q)
    assert t == 1.3 and abs(mb["q_out"] / Q - 1) < 0.02
    # without the overshoot the same gauges are steady from 0.3 s
    fake_run(monkeypatch, lambda t: np.where(t < 0.3, 0.0, Q))
    assert analysis.steady_balance("run", L0, Q)[0] == 0.3


def test_a_head_still_falling_is_not_steady(monkeypatch):
    # the fluxes balance from 0.3 s, but the head falls from 0.054 to 0.051 m until 1.5 s
    def head(t):
        return 0.051 + 0.003 * np.clip((1.5 - t) / 1.2, 0.0, 1.0)
    fake_run(monkeypatch, lambda t: np.where(t < 0.3, 0.0, Q), head)
    assert analysis.steady_balance("run", L0, Q)[0] == 0.3
    # the halves' mean heads within 1 % of each other from [1.1, 2.1] (0.8 %; 1.2 % at 1.0)
    t, _ = analysis.steady_balance("run", L0, Q, level="head")
    assert t == 1.1
