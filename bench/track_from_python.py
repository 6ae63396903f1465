#!/usr/bin/env python3
"""Cost of Tracker.track() called from Python against the C++ call it wraps.

    PYTHONPATH=build/python /usr/bin/python3 bench/track_from_python.py [SEQUENCE] [--passes N]

Each frame is timed twice in the same call: the wall time of the Python call
(argument checks, the frame wrapped without copying, the GIL released, the
result converted to NumPy) and TrackResult.ms, the C++ HyperplaneTracker::track()
alone. It also runs invjac-track on the same frames for its ms_per_frame_mean.
The target: the Python call within 10 % of the C++ call.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

import invjac

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sequence", nargs="?", default=str(ROOT / "datasets" / "very-fast"))
    ap.add_argument("--passes", type=int, default=5)
    ap.add_argument("--app", default=str(ROOT / "build" / "apps" / "invjac-track"))
    args = ap.parse_args()

    frames = list(invjac.FrameSource(args.sequence))
    gt = invjac.read_track(os.path.join(args.sequence, "groundtruth.csv"))[1]
    tracker = invjac.Tracker(frames[0], gt[0])
    wall, cpp = [], []
    for _ in range(args.passes):
        tracker.initialize(frames[0], gt[0])
        for f in frames[1:]:
            t0 = time.perf_counter()
            r = tracker.track(f)
            wall.append(1000 * (time.perf_counter() - t0))
            cpp.append(r.ms)
    out = {"frames": len(frames) - 1, "passes": args.passes,
           "python_ms_mean": statistics.fmean(wall), "python_ms_median": statistics.median(wall),
           "cpp_ms_mean": statistics.fmean(cpp), "cpp_ms_median": statistics.median(cpp)}
    out["ratio_mean"] = out["python_ms_mean"] / out["cpp_ms_mean"]
    out["ratio_median"] = out["python_ms_median"] / out["cpp_ms_median"]
    out["overhead_us_median"] = 1000 * statistics.median(w - c for w, c in zip(wall, cpp))
    if os.path.exists(args.app):
        with tempfile.TemporaryDirectory() as tmp:
            p = subprocess.run([args.app, "--input", args.sequence, "--output", os.path.join(tmp, "t.csv"),
                                "--quiet", "--json"], capture_output=True, text=True, check=True)
        s = json.loads(p.stdout[p.stdout.index("{"):])
        out["invjac_track_ms_mean"] = s["ms_per_frame_mean"]
        out["invjac_track_ms_median"] = s["ms_per_frame_median"]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
