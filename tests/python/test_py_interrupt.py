"""Ctrl-C stops long work promptly (issue 15, item 6).

Each test starts a child Python that begins work lasting far longer than
the test (runs of simulated days), sends it SIGINT a moment after the work
has begun, and checks that the child ends with ``KeyboardInterrupt`` soon
after the signal, never with a ``PanicException`` (which is not an
``Exception``). The work runs in a child process so that a regression that
ignores the signal or kills the interpreter fails the test instead of
hanging or killing pytest.
"""

import signal
import subprocess
import sys
import textwrap
import time

import pytest

# The child announces READY <time> just before the work, and on
# KeyboardInterrupt prints KI <time> and exits 0.
PRELUDE = """
import signal, sys, time
# A launcher that ignores SIGINT (e.g. a background job of a non-interactive
# shell) passes that on to its children; the test is about tether's answer
# to the signal, so the child takes Python's own handler back.
signal.signal(signal.SIGINT, signal.default_int_handler)
import tether
s = tether.Scenario.from_toml({scenario!r})
# No ground, a day of flight with the explicit method (which the towed line
# holds to small steps): the work never ends by itself within the test
# (sampled rarely, so that a day's samples stay within the output bound).
s.update({{"environment.ground": False, "simulation.end_time": 86400, "tether.beads": 40,
           "simulation.output_rate": 0.01, "simulation.integrator": "dopri5"}})
"""

EPILOGUE = """
try:
    print("READY", time.time(), flush=True)
    work()
    print("FINISHED", flush=True)
except KeyboardInterrupt:
    print("KI", time.time(), flush=True)
    sys.exit(0)
except BaseException as e:
    print("OTHER", type(e).__module__, type(e).__name__, e, flush=True)
    sys.exit(3)
"""

#: How long after READY the signal is sent, s (the work is under way).
DELAY_S = 0.7
#: Longest accepted time from the signal to the KeyboardInterrupt, s. The
#: mechanism answers within milliseconds of work; the margin is for a
#: loaded test machine.
PROMPT_S = 2.0


def interrupt(body: str, repo_scenario: str = "scenarios/quickstart.toml") -> float:
    """Runs PRELUDE + body (defining ``work()``) + EPILOGUE in a child,
    SIGINTs it DELAY_S after READY, and returns the time from the signal
    to the child's KeyboardInterrupt, s (failing the test otherwise)."""
    from _helpers import REPO

    code = (
        PRELUDE.format(scenario=str(REPO / repo_scenario))
        + textwrap.dedent(body)
        + EPILOGUE
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("READY"), line + (proc.stderr.read() if proc.stderr else "")
        time.sleep(DELAY_S)
        sent = time.time()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=8)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"the child did not stop within 8 s of SIGINT; stdout {out!r}, stderr {err[-2000:]!r}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert "PanicException" not in err and "PanicException" not in out, err[-2000:]
    assert proc.returncode == 0, f"rc {proc.returncode}; stdout {out!r}; stderr {err[-2000:]!r}"
    ki = [l for l in out.splitlines() if l.startswith("KI")]
    assert ki, out
    return float(ki[0].split()[1]) - sent


def test_ctrl_c_stops_the_first_run_of_a_process():
    # The process's first run: numpy's API is loaded at import, so a
    # pending KeyboardInterrupt cannot turn its loading into a panic.
    dt = interrupt(
        """
        def work():
            tether.run(s)
        """
    )
    assert dt < PROMPT_S


def test_ctrl_c_stops_a_stepped_run_which_can_go_on():
    dt = interrupt(
        """
        r = tether.start(s)
        def work():
            try:
                r.step_to(80000.0)
            except KeyboardInterrupt:
                # The run stopped between two steps and goes on from there.
                t = r.time
                assert 0.0 < t < 80000.0, t
                r.step_to(t + 0.5)
                assert r.time == t + 0.5
                raise
        """
    )
    assert dt < PROMPT_S


def test_ctrl_c_stops_finish():
    dt = interrupt(
        """
        r = tether.start(s)
        def work():
            r.finish()
        """
    )
    assert dt < PROMPT_S


@pytest.mark.parametrize("jobs", [1, 2])
def test_ctrl_c_stops_a_sweep(jobs):
    dt = interrupt(
        f"""
        def work():
            tether.sweep(s, "stiffness", [1e4, 2e4, 3e4, 4e4], jobs={jobs})
        """
    )
    assert dt < PROMPT_S


def test_ctrl_c_stops_a_sweep_with_a_progress_callback():
    dt = interrupt(
        """
        seen = []
        def work():
            tether.sweep(s, "stiffness", [1e4, 2e4], jobs=1, progress=lambda d, t: seen.append(d))
        """
    )
    assert dt < PROMPT_S


def test_ctrl_c_stops_optimize():
    dt = interrupt(
        """
        def work():
            tether.optimize(s, "line-out", starts=2, jobs=2, max_iters=5)
        """
    )
    assert dt < PROMPT_S


def test_a_keyboard_interrupt_is_not_caught_as_an_exception():
    # What a user's `except Exception` sees: nothing; KeyboardInterrupt
    # passes through it (a PanicException would be caught by neither).
    dt = interrupt(
        """
        def work():
            try:
                tether.run(s)
            except Exception as e:
                print("CAUGHT", type(e).__name__, flush=True)
                raise SystemExit(4)
        """
    )
    assert dt < PROMPT_S

