"""invjac-track --select and --show under a virtual display (Xvfb), driven by xdotool.

Screenshots go to BUILD/test-output/gui/. Skipped only when Xvfb, xdotool or
Pillow are missing (scripts/install-deps.sh installs them, so CI runs it).
"""
import csv
import os
import pathlib
import re
import shutil
import subprocess
import time

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("INVJAC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY_DIR = pathlib.Path(os.environ.get("INVJAC_BINARY_DIR", SOURCE_DIR / "build"))
TRACK = BINARY_DIR / "apps" / "invjac-track"
SLOW = SOURCE_DIR / "datasets" / "slow"
SHOTS = BINARY_DIR / "test-output" / "gui"

try:
    from PIL import ImageGrab
except ImportError:  # pragma: no cover
    ImageGrab = None

pytestmark = pytest.mark.skipif(
    not (shutil.which("Xvfb") and shutil.which("xdotool") and ImageGrab and TRACK.exists()),
    reason="needs Xvfb, xdotool, Pillow and a built invjac-track")


@pytest.fixture(scope="module")
def display():
    r, w = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                              pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    number = b""
    while not number.endswith(b"\n"):
        chunk = os.read(r, 16)
        if not chunk:
            break
        number += chunk
    os.close(r)
    assert number.strip(), "Xvfb did not start"
    yield ":" + number.decode().strip()
    server.terminate()
    server.wait(timeout=10)


def env_for(display):
    e = dict(os.environ, DISPLAY=display)
    e.pop("WAYLAND_DISPLAY", None)
    return e


def xdotool(display, *args):
    return subprocess.run(["xdotool", *map(str, args)], env=env_for(display), capture_output=True, text=True,
                          timeout=60)


def drawn(display):
    """True once the screen shows an image (not the blank root window)."""
    return len(set(ImageGrab.grab(xdisplay=display).convert("L").getdata())) > 50


def wait_window(display, name, proc):
    """The window's id, once it is mapped and its first image is on the screen."""
    deadline = time.time() + 120  # a loaded machine
    while time.time() < deadline:
        found = xdotool(display, "search", "--onlyvisible", "--name", name).stdout.split()
        if found and drawn(display):
            time.sleep(0.2)
            return found[0]
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.2)
    raise AssertionError(f"no window named {name}")


@pytest.fixture
def apps():
    """Started apps, killed if a test fails before they end."""
    started = []
    yield started
    for p in started:
        if p.poll() is None:
            p.kill()
            p.communicate()


def screenshot(display, name):
    SHOTS.mkdir(parents=True, exist_ok=True)
    img = ImageGrab.grab(xdisplay=display)
    img.save(SHOTS / name)
    return img


def rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def first_gt():
    with open(SLOW / "groundtruth.csv") as fh:
        row = next(csv.DictReader(fh))
    return [float(row[k]) for k in ("x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3")]


def start(apps, display, *args):
    p = subprocess.Popen([str(TRACK), *map(str, args)], env=env_for(display), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    apps.append(p)
    return p


def test_select_by_clicking_four_corners(display, tmp_path, apps):
    out = tmp_path / "track.csv"
    p = start(apps, display, "--input", SLOW, "--select", "--output", out, "--max-frames", 5, "--points", 200, "--quiet")
    win = wait_window(display, "invjac-track --select", p)
    clicks = [(round(x), round(y)) for x, y in zip(first_gt()[0::2], first_gt()[1::2])]
    for x, y in clicks:
        xdotool(display, "mousemove", "--window", win, x, y)
        xdotool(display, "click", 1)
        time.sleep(0.15)
    time.sleep(0.3)
    shot = screenshot(display, "select_four_corners.png")
    assert len(set(shot.convert("L").getdata())) > 50  # the frame, not a blank screen
    xdotool(display, "key", "--window", win, "Return")
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    m = re.search(r"--init (\S+)", stdout)
    assert m, stdout
    chosen = [float(v) for v in m.group(1).split(",")]
    assert chosen == [float(v) for xy in clicks for v in xy]
    track = rows(out)
    assert len(track) == 5 and track[0]["status"] == "ok"
    assert [float(track[0][k]) for k in ("x0", "y0", "x3", "y3")] == chosen[0:2] + chosen[6:8]
    # The chosen corners are within a pixel of the target: the track follows it.
    assert all(r["status"] == "ok" for r in track)


def test_select_by_dragging_a_rectangle(display, tmp_path, apps):
    out = tmp_path / "track.csv"
    p = start(apps, display, "--input", SLOW, "--select", "--output", out, "--max-frames", 3, "--points", 200, "--quiet")
    win = wait_window(display, "invjac-track --select", p)
    # Dragged from the bottom-right to the top-left: still TL, TR, BR, BL.
    xdotool(display, "mousemove", "--window", win, 400, 300)
    xdotool(display, "mousedown", 1)
    for x, y in [(350, 250), (300, 200), (260, 170)]:
        xdotool(display, "mousemove", "--window", win, x, y)
        time.sleep(0.1)
    xdotool(display, "mouseup", 1)
    time.sleep(0.3)
    screenshot(display, "select_rectangle.png")
    xdotool(display, "key", "--window", win, "space")
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    m = re.search(r"--init (\S+)", stdout)
    assert m and [float(v) for v in m.group(1).split(",")] == [260, 170, 400, 170, 400, 300, 260, 300]


def test_select_escape_cancels(display, tmp_path, apps):
    out = tmp_path / "track.csv"
    p = start(apps, display, "--input", SLOW, "--select", "--output", out, "--quiet")
    win = wait_window(display, "invjac-track --select", p)
    xdotool(display, "key", "--window", win, "Escape")
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 1 and "cancelled" in stderr
    assert not out.exists()


def test_show_and_stop_with_q(display, tmp_path, apps):
    # A long image sequence (the slow frames back and forth, as links): the
    # run is still going when q arrives.
    frames = tmp_path / "frames"
    frames.mkdir()
    order = list(range(100)) + list(range(98, 0, -1))
    for k in range(3000):
        (frames / f"{k:04d}.png").symlink_to(SLOW / "frames" / f"{order[k % len(order)]:04d}.png")
    out, overlay = tmp_path / "track.csv", tmp_path / "overlay"
    init = ",".join(str(v) for v in first_gt())
    p = start(apps, display, "--input", frames / "%04d.png", "--init", init, "--show", "--output", out, "--overlay", overlay,
              "--points", 200, "--quiet", "--json")
    win = wait_window(display, "invjac-track --show", p)
    time.sleep(1.5)  # learning, then frames shown
    screenshot(display, "show.png")
    xdotool(display, "key", "--window", win, "q")
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    assert "stopped from the window" in stderr
    track = rows(out)
    assert 1 <= len(track) < 3000
    assert sum(r["status"] == "ok" for r in track) == len(track)
    assert len(list(overlay.glob("*.png"))) == len(track)  # outputs written up to the stop
    assert '"stopped_by_user": true' in stdout


def window_box(display, win):
    """(x, y, width, height) of a window on the screen."""
    g = dict(l.split("=") for l in xdotool(display, "getwindowgeometry", "--shell", win).stdout.split())
    return int(g["X"]), int(g["Y"]), int(g["WIDTH"]), int(g["HEIGHT"])


def linked_frames(folder, n):
    folder.mkdir()
    order = list(range(100)) + list(range(98, 0, -1))
    for k in range(n):
        (folder / f"{k:04d}.png").symlink_to(SLOW / "frames" / f"{order[k % len(order)]:04d}.png")
    return folder / "%04d.png"


def test_show_plays_at_the_frame_rate(display, tmp_path, apps):
    # 60 images, no rate of their own: 30 frames per second, so about 2 s
    # of playback (at full speed the tracker takes a fraction of that).
    pattern = linked_frames(tmp_path / "frames", 60)
    init = ",".join(str(v) for v in first_gt())
    p = start(apps, display, "--input", pattern, "--init", init, "--show", "--output", tmp_path / "t.csv",
              "--points", 200, "--quiet")
    wait_window(display, "invjac-track --show", p)
    t = time.time()
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    assert time.time() - t > 1.5
    assert len(rows(tmp_path / "t.csv")) == 60


def test_show_f_plays_at_full_speed_and_space_pauses(display, tmp_path, apps):
    pattern = linked_frames(tmp_path / "frames", 900)  # 30 s in real time
    init = ",".join(str(v) for v in first_gt())
    p = start(apps, display, "--input", pattern, "--init", init, "--show", "--output", tmp_path / "t.csv",
              "--points", 200, "--quiet", "--json")
    win = wait_window(display, "invjac-track --show", p)
    t = time.time()
    xdotool(display, "key", "--window", win, "f")
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 0, stderr
    # Well under the 30 s of real time, even on a loaded machine (~20 ms a
    # frame for tracking, drawing and showing it).
    assert time.time() - t < 20
    assert len(rows(tmp_path / "t.csv")) == 900
    # Paused: no frame goes by until space again (q stops from the pause).
    q = start(apps, display, "--input", pattern, "--init", init, "--show", "--output", tmp_path / "p.csv",
              "--points", 200, "--quiet", "--json")
    win = wait_window(display, "invjac-track --show", q)
    xdotool(display, "key", "--window", win, "space")
    time.sleep(0.5)
    a = screenshot(display, "show_paused_a.png")
    time.sleep(1.0)
    b = screenshot(display, "show_paused_b.png")
    assert list(a.getdata()) == list(b.getdata())  # the same frame on screen
    xdotool(display, "key", "--window", win, "q")
    stdout, stderr = q.communicate(timeout=60)
    assert q.returncode == 0, stderr
    assert len(rows(tmp_path / "p.csv")) < 100  # stopped within the first seconds


def test_select_text_fits_a_small_frame(display, tmp_path, apps):
    from PIL import Image
    small = tmp_path / "small"
    small.mkdir()
    for k in range(3):
        Image.open(SLOW / "frames" / f"{k:04d}.png").resize((384, 288)).save(small / f"{k:04d}.png")
    p = start(apps, display, "--input", small / "%04d.png", "--select", "--output", tmp_path / "t.csv", "--quiet")
    win = wait_window(display, "invjac-track --select", p)
    # Four clicks close together: a small template.
    for x, y in [(180, 130), (204, 130), (204, 154), (180, 154)]:
        xdotool(display, "mousemove", "--window", win, x, y)
        xdotool(display, "click", 1)
        time.sleep(0.15)
    time.sleep(0.3)
    shot = screenshot(display, "select_small_frame.png").convert("RGB")
    x0, y0, w, h = window_box(display, win)
    assert (w, h) == (384, 288)
    # The instructions (yellow: 255, 220, 0) end before the right border:
    # shrunk and wrapped, not cut off by it.
    def yellow(px):
        r, g, b = px
        return r > 200 and 170 < g < 240 and b < 80
    right = [shot.getpixel((x0 + x, y0 + y)) for x in range(w - 6, w) for y in range(0, 60)]
    assert not any(yellow(px) for px in right)
    assert any(yellow(shot.getpixel((x0 + x, y0 + y))) for x in range(8, 60) for y in range(0, 60))
    xdotool(display, "key", "--window", win, "Escape")
    p.communicate(timeout=60)
