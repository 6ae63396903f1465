#!/usr/bin/env python3
"""Track a planar target through a video, an image pattern or a sequence folder.

    PYTHONPATH=build/python /usr/bin/python3 examples/track_video.py datasets/very-fast
    PYTHONPATH=build/python /usr/bin/python3 examples/track_video.py clip.mp4 --init 10,20,300,25,290,240,15,230

Prints one line per 20 frames; with OpenCV's Python module (python3-opencv)
it also writes the frames with the tracked quadrilateral to --draw DIR.
"""
import argparse
import os
import sys

import numpy as np

import invjac

try:
    import cv2
except ImportError:
    cv2 = None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("source", help="video, image pattern (frames/%%04d.png) or sequence folder")
    ap.add_argument("--init", help="x0,y0,...,x3,y3 (TL, TR, BR, BL); default: a sequence folder's ground truth")
    ap.add_argument("--points", type=int, default=400)
    ap.add_argument("--draw", help="directory for the frames with the quadrilateral (needs cv2)")
    args = ap.parse_args()

    frames = invjac.FrameSource(args.source)
    first = next(frames)
    if args.init:
        corners = np.array([float(v) for v in args.init.replace(";", ",").split(",")]).reshape(4, 2)
    elif frames.sequence_folder:
        corners = invjac.read_track(os.path.join(frames.sequence_folder, "groundtruth.csv"))[1][0]
    else:
        sys.exit("track_video.py: --init is required for this source")
    tracker = invjac.Tracker(first, corners, points=args.points)
    print(f"learned {tracker.points} points, template {tracker.template_size}, {tracker.learn_ms:.0f} ms")
    if args.draw and cv2 is None:
        print("track_video.py: OpenCV's Python module is not installed: nothing drawn", file=sys.stderr)
    if args.draw and cv2 is not None:
        os.makedirs(args.draw, exist_ok=True)

    lost, ms = 0, []
    for frame in frames:
        r = tracker.track(frame)
        lost += not r.ok
        ms.append(r.ms)
        if frames.index % 20 == 0:
            print(f"frame {frames.index:4d} {r.status:4s} ncc {r.correlation:.3f} "
                  f"TL ({r.corners[0, 0]:.1f}, {r.corners[0, 1]:.1f}) {r.ms:.3f} ms")
        if args.draw and cv2 is not None:
            img = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
            colour = (0, 220, 0) if r.ok else (0, 0, 255)
            cv2.polylines(img, [np.round(r.corners).astype(np.int32)], True, colour, 2, cv2.LINE_AA)
            cv2.imwrite(os.path.join(args.draw, f"{frames.index:04d}.png"), img)
    print(f"{frames.index + 1} frames, {lost} lost, {np.mean(ms):.3f} ms/frame (mean, C++ time)")


if __name__ == "__main__":
    main()
