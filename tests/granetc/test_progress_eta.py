"""The ETA of runs that stop at a criterion (granetc.scene.progress)."""
import io
import math

import pytest

from granetc.scene.progress import ConvergenceEta, format_seconds, printer


def test_exponential_decay_gives_the_exact_time_left():
    # value = 10 exp(-t / 2): reaches the tolerance 1e-3 at t = 2 ln(1e4)
    eta = ConvergenceEta({"r": 1e-3}, window=5, spacing=0.0)
    t_end = 2.0 * math.log(1e4)
    for t in (0.0, 1.0, 2.0, 3.0, 4.0):
        left = eta.update({"r": 10.0 * math.exp(-t / 2.0)}, now=t)
    assert left == pytest.approx(t_end - 4.0, rel=1e-12)


def test_the_slowest_criterion_governs_and_met_criteria_give_zero():
    eta = ConvergenceEta({"fast": 1.0, "slow": 1.0}, window=4, spacing=0.0)
    for t in range(4):  # fast: e^-2t from e^2, slow: e^-t/2 from e^3 -> slow meets at t = 6
        left = eta.update({"fast": math.exp(2 - 2 * t), "slow": math.exp(3 - t / 2)}, now=float(t))
    assert left == pytest.approx(6.0 - 3.0, rel=1e-12)
    assert eta.update({"fast": 0.5, "slow": 0.9}, now=4.0) == 0.0


def test_no_estimate_while_not_converging_or_unknown():
    eta = ConvergenceEta({"r": 1e-3}, window=4, spacing=0.0)
    assert eta.update({"r": 1.0}, now=0.0) is None  # one sample
    assert eta.update({"r": 2.0}, now=1.0) is None
    assert eta.update({"r": 4.0}, now=2.0) is None  # growing: no ETA rather than a negative one
    assert eta.update({"other": 1.0}, now=3.0) is None
    assert eta.update({"r": float("nan")}, now=4.0) is None


def test_samples_closer_than_the_spacing_do_not_shorten_the_window():
    eta = ConvergenceEta({"r": 1.0}, window=3, spacing=1.0)
    for k in range(100):  # 100 samples within 0.99 s keep one stored point
        eta.update({"r": math.exp(5 - 0.01 * k)}, now=0.01 * k)
    assert len(eta._hist) == 1


def test_window_validated():
    with pytest.raises(ValueError, match="window"):
        ConvergenceEta({"r": 1.0}, window=2)


@pytest.mark.parametrize("s, text", [(None, "?"), (float("inf"), "?"), (-1, "?"), (4.4, "4 s"), (125, "2 min 05 s"),
                                     (7500, "2 h 05 min")])
def test_format_seconds(s, text):
    assert format_seconds(s) == text


def test_printer_with_a_step_count_extrapolates_the_time_per_step(monkeypatch):
    clock = iter([0.0, 10.0])
    monkeypatch.setattr("granetc.scene.progress.time.monotonic", lambda: next(clock))
    buf = io.StringIO()
    show = printer("run", lambda st, info: f"step {st}", total_steps=300, every_s=0.0, stream=buf)
    show(100, {})
    show(200, {})  # 100 steps in 10 s, 100 left
    assert buf.getvalue().splitlines() == ["run: step 100, ETA ~?", "run: step 200, ETA ~10 s"]


def test_a_noisy_plateau_gives_no_estimate():
    eta = ConvergenceEta({"r": 1e-3}, window=6, spacing=0.0)
    for t, v in enumerate([1.0, 0.5, 1.2, 0.6, 1.1, 0.9]):  # wiggles around a level: slope < 0 but no trend
        left = eta.update({"r": v}, now=float(t))
    assert left is None
