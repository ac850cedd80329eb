"""An interrupted parallel sweep or study stops its workers at once.

Only the main process is interrupted here, as a Jupyter kernel's "interrupt" or ``kill
-INT`` does; the workers run a law that sleeps for ten minutes. Before the pool stopped its
workers, the sweep waited for them (ten minutes), and a study ran every remaining task.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

SCRIPT = textwrap.dedent(
    """
    import os, pathlib, signal, sys, time
    import numpy as np
    import fricdamp as fd


    class Sleeper(fd.laws.Law):
        "A law that sleeps in the workers (not in the main process)."

        def step(self, observation, state):
            if os.getpid() != int(os.environ["MAIN_PROCESS"]):
                (pathlib.Path(os.environ["MARKS"]) / str(os.getpid())).touch()
                time.sleep(600)
            return 1.0, state


    if __name__ == "__main__":  # (a spawned or forkserver worker imports this file)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        os.environ["MAIN_PROCESS"], os.environ["MARKS"] = str(os.getpid()), sys.argv[1]
        plant, contact, law = fd.Oscillator(1.0, 100.0, 0.1), fd.Coulomb(0.2), Sleeper()
        omegas = np.array([5.0, 8.0, 11.0, 14.0])
        grid = {"contact.friction_coefficient": [0.1, 0.2, 0.3, 0.4]}
        options = dict(jobs=2, progress=False)
        if sys.argv[2] == "sweep":
            fd.frequency_sweep(plant, contact, law, omegas, force_amplitude=1.0, **options)
        elif sys.argv[2] == "study":
            fd.parameter_study(
                plant, contact, law, omegas, force_amplitude=1.0, grid=grid, **options
            )
        else:
            fd.time_history_study(
                plant, contact, law, fd.Harmonic(1.0, 10.0), dt=0.01, duration=1.0,
                grid=grid, **options,
            )
    """
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("kind", ["sweep", "study", "time-history"])
def test_an_interrupt_stops_the_workers(tmp_path, kind):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT)
    marks = tmp_path / "marks"
    marks.mkdir()
    process = subprocess.Popen(
        [sys.executable, str(script), str(marks), kind],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        deadline = time.monotonic() + 300  # imports and compilation on a slow machine
        while not any(marks.iterdir()):
            assert process.poll() is None, process.communicate()[0]
            assert time.monotonic() < deadline, "no worker started"
            time.sleep(0.1)
        time.sleep(0.5)  # let the other worker start too
        process.send_signal(signal.SIGINT)
        output, _ = process.communicate(timeout=120)  # the workers sleep for 600 s
    finally:
        process.kill()
    assert "KeyboardInterrupt" in output
    workers = [int(path.name) for path in marks.iterdir()]
    time.sleep(0.5)
    assert workers and not any(_alive(pid) for pid in workers)
