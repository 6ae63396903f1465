"""Ctrl-C during a long C++ call (learning, servoing) raises KeyboardInterrupt promptly."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import DATASETS

LONG_CALLS = {
    # The default cascade learns in under a second now: three stages of 100000 draws each take
    # tens of seconds, so Ctrl-C arrives during learning.
    "servo": textwrap.dedent("""
        import json, os, tempfile
        path = os.path.join(tempfile.mkdtemp(), "long.json")
        stages = [{"samples": 100000, "grid": 16}] * 3
        with open(path, "w") as f:
            json.dump({"learning": {"intensity": {"stages": stages}}}, f)
        invjac.run_servo(invjac.load_scenario(path), "jplus-intensity", cache=None)"""),
    # 16 levels of 400 points x 30000 samples on one thread: about 7 s of learning (4 default levels
    # took under the 1.5 s below once the sampler got faster).
    "tracker": textwrap.dedent(f"""
        frames = invjac.FrameSource("{DATASETS / 'slow'}")
        gt = invjac.read_track("{DATASETS / 'slow' / 'groundtruth.csv'}")[1]
        invjac.Tracker(next(frames), gt[0], points=400, samples=30000, threads=1,
                       ranges=[0.25 - 0.012 * k for k in range(16)])"""),
}


@pytest.mark.parametrize("what", sorted(LONG_CALLS))
def test_ctrl_c_raises_keyboard_interrupt(what):
    script = "import sys, invjac\nprint('started', flush=True)\n" + LONG_CALLS[what] + \
        "\nprint('finished', flush=True)\n"
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)  # inside the C++ call
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert "KeyboardInterrupt" in err, err
    assert "finished" not in out
    assert p.returncode != 0
    assert time.time() - t0 < 30  # at the library's next step, not at the end of the work
